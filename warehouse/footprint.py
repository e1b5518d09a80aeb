"""Whether two AGV bodies overlap: the one geometric test every safety checker shares.

WAREHOUSim's footprint checker, the live supervisor's safety monitor and the fault bench's
pose-log checker all ask the same question of oriented 0.762 m x 0.635 m rectangles, so the
answer is written once, here in the model layer that all of them may import.
"""

from __future__ import annotations

import math

from warehouse.agv import AgvSpec

Pose = tuple[float, float, float]
"""x, y in metres and heading in radians."""


def corners(pose: Pose, agv: AgvSpec) -> list[tuple[float, float]]:
    x, y, h = pose
    c, s = math.cos(h), math.sin(h)
    hl, hw = agv.length_m / 2, agv.width_m / 2
    return [
        (x + c * dx - s * dy, y + s * dx + c * dy)
        for dx, dy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))
    ]


def footprint_gap(a: Pose, b: Pose, agv: AgvSpec) -> float:
    """The largest separation of the two rectangles along any of their four axes: positive
    when they are apart (a lower bound on their distance, exact for two AGVs in a row on a
    lane), negative when they overlap (the overlap depth along the shallowest axis)."""
    apart = math.dist(a[:2], b[:2]) - 2 * agv.half_diagonal_m
    if apart >= agv.length_m:  # far apart: the cheap bound is good enough
        return apart
    ca, cb = corners(a, agv), corners(b, agv)
    best = -math.inf
    for heading in (a[2], a[2] + math.pi / 2, b[2], b[2] + math.pi / 2):
        ax, ay = math.cos(heading), math.sin(heading)
        pa = [px * ax + py * ay for px, py in ca]
        pb = [px * ax + py * ay for px, py in cb]
        best = max(best, min(pb) - max(pa), min(pa) - max(pb))
    return best


def footprints_overlap(a: Pose, b: Pose, agv: AgvSpec, tolerance: float = 1e-3) -> bool:
    """Separating axis test on two AGV rectangles; touching within `tolerance` is no overlap."""
    if math.dist(a[:2], b[:2]) >= 2 * agv.half_diagonal_m:
        return False
    return footprint_gap(a, b, agv) < -tolerance
