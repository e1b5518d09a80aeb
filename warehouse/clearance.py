"""Clear zones around nodes, from the AGV's footprint and the angles between lanes.

A vehicle waiting to enter a node stops in front of its clear zone. The zone must hold a
vehicle turning on the spot, and two vehicles waiting on two different lanes must not touch:
with the smallest angle theta between lanes leaving the node and vehicles centred at
d = radius + length/2, that needs d * sin(theta / 2) >= half_diagonal + margin.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from warehouse.agv import AgvSpec
from warehouse.model import Point

MARGIN_M = 0.05
DIRECTION_PROBE_M = 1.0
"""A lane's direction at a node is measured this far along it."""


def minimum_radius(agv: AgvSpec) -> float:
    return agv.half_diagonal_m + MARGIN_M


def lane_direction(path: Sequence[Point]) -> float:
    """Heading (radians) of a path leaving its first point, probed `DIRECTION_PROBE_M` along."""
    x0, y0 = path[0]
    travelled = 0.0
    for (xa, ya), (xb, yb) in zip(path, path[1:], strict=False):
        step = math.hypot(xb - xa, yb - ya)
        if travelled + step >= DIRECTION_PROBE_M and step > 0:
            t = (DIRECTION_PROBE_M - travelled) / step
            return math.atan2(ya + t * (yb - ya) - y0, xa + t * (xb - xa) - x0)
        travelled += step
    xe, ye = path[-1]
    return math.atan2(ye - y0, xe - x0)


def smallest_angle(headings: Sequence[float]) -> float:
    """Smallest angle between any two headings (pi for fewer than two)."""
    ordered = sorted(h % (2 * math.pi) for h in headings)
    if len(ordered) < 2:
        return math.pi
    gaps = [b - a for a, b in zip(ordered, ordered[1:], strict=False)]
    gaps.append(ordered[0] + 2 * math.pi - ordered[-1])
    return min(min(gaps), math.pi)


def node_radius(headings: Sequence[float], agv: AgvSpec) -> float:
    """The smallest clear-zone radius that satisfies both rules of the module docstring."""
    base = minimum_radius(agv)
    theta = smallest_angle(headings)
    half = math.sin(theta / 2)
    if half <= 1e-6:
        return math.inf
    return max(base, base / half - agv.length_m / 2)
