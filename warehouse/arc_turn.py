"""Drive-through turns: the circular arc a vehicle drives through a junction bend instead of
stopping there for a spot turn (`Turns.ARC`).

The arc is tangent to the incoming and the outgoing lane, `tangent_m = r tan(phi / 2)` from the
corner (phi the bend). Its radius is the largest for which
- the arc starts and ends within `room_in` / `room_out` of the corner: callers pass the
  straight lane pieces next to it, cut at the stop point before the junction and the clear point
  after it, so a vehicle waiting for the next lane, or just cleared of the junction, stands on
  a straight, and marks keep their places along the lanes;
- the swept footprint stays in the corridor, `clearance.minimum_radius` either side of the
  lanes (the separation rules keep other lanes' corridors out of it). The body's inner side
  comes nearest the inner corridor edges at mid-arc, so (r - w/2) cos(phi/2) >= r - H there;
  on the outside the corridor's round cap at the corner covers the body (the property test in
  tests/warehouse checks the real rectangles against the corridor polygon).

A differential drive can start an arc from rest, so a vehicle stopped at the stop point drives
the arc once released; it is driven at most at sqrt(a_lat r) (`speed_m_s`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from warehouse.agv import AgvSpec, Turns, VehicleTiming
from warehouse.clearance import minimum_radius
from warehouse.model import Point

MIN_BEND_RAD = math.radians(45)
"""Bends up to this are driven through as corners, as without arcs (WAREHOUSim at full speed,
the agents slowing by the bend): only a bend that would stop the vehicle is rounded."""
MIN_RADIUS_M = 0.1  # an arc tighter than this is not worth it: the vehicle turns on the spot


def turn_between(a: float, b: float) -> float:
    """Signed smallest rotation from heading a to heading b, in (-pi, pi]."""
    d = (b - a + math.pi) % (2 * math.pi) - math.pi
    return math.pi if d == -math.pi else d


@dataclass(frozen=True)
class Arc:
    """A circular arc through `corner`, entered with `heading_in`, turning by `bend` (signed)."""

    corner: Point
    heading_in: float
    bend: float
    radius: float

    @property
    def tangent_m(self) -> float:
        """Distance from the corner, along each lane, where the arc starts and ends."""
        return self.radius * math.tan(abs(self.bend) / 2)

    @property
    def length(self) -> float:
        return self.radius * abs(self.bend)

    @property
    def shortening_m(self) -> float:
        """How much shorter the arc is than the two lane pieces it replaces."""
        return 2 * self.tangent_m - self.length

    @property
    def start(self) -> Point:
        d = self.tangent_m
        return (
            self.corner[0] - d * math.cos(self.heading_in),
            self.corner[1] - d * math.sin(self.heading_in),
        )

    @property
    def end(self) -> Point:
        d, out = self.tangent_m, self.heading_in + self.bend
        return (self.corner[0] + d * math.cos(out), self.corner[1] + d * math.sin(out))

    def pose(self, along: float) -> tuple[float, float, float]:
        """(x, y, heading) `along` metres into the arc."""
        side = math.copysign(1.0, self.bend)
        x0, y0 = self.start
        normal = self.heading_in + side * math.pi / 2
        cx, cy = x0 + self.radius * math.cos(normal), y0 + self.radius * math.sin(normal)
        heading = self.heading_in + side * min(max(along, 0.0), self.length) / self.radius
        back = heading - side * math.pi / 2
        return (cx + self.radius * math.cos(back), cy + self.radius * math.sin(back), heading)

    def speed_m_s(self, lateral_accel_m_s2: float, max_speed_m_s: float) -> float:
        return min(max_speed_m_s, math.sqrt(lateral_accel_m_s2 * self.radius))


def fit_arc(
    corner: Point,
    heading_in: float,
    heading_out: float,
    room_in: float,
    room_out: float,
    agv: AgvSpec,
    timing: VehicleTiming,
) -> Arc | None:
    """The widest arc through the bend at `corner`, or None where the vehicle does not drive
    one (spot turns chosen, a bend of at most 45 degrees or sharper than `arc_max_bend_deg`,
    or no room for a useful radius)."""
    if timing.turns != Turns.ARC:
        return None
    bend = turn_between(heading_in, heading_out)
    phi = abs(bend)
    # the limit itself is inside, whatever the rounding of the headings that make the bend
    if phi <= MIN_BEND_RAD or phi > math.radians(timing.arc_max_bend_deg) + 1e-9:
        return None
    half = phi / 2
    corridor = minimum_radius(agv)
    room = min(room_in, room_out) / math.tan(half)
    inside = (corridor - agv.width_m / 2 * math.cos(half)) / (1 - math.cos(half))
    radius = min(room, inside)
    return Arc(corner, heading_in, bend, radius) if radius >= MIN_RADIUS_M else None
