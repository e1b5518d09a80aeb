"""Sliding a corridor junction to the foot of a station's bay.

Where a cross aisle meets the corridor in front of a row of docks, its junction sits between
two docks' feet, too close to either for a junction of its own. The dock then takes a slanted
bay to the junction, its neighbour one slanted further, and so on down the row (slanted lanes
need larger zones). Moving the junction along the corridor onto the dock's foot gives the dock
a square bay and keeps the row's spacing; the corridor's other side and the cross aisle's lane
run straight from the moved junction to where they rejoin their old course.
"""

from __future__ import annotations

import math

import shapely
import shapely.ops
from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry

from warehouse.clearance import lane_direction
from warehouse.draft import Draft, multi_lines
from warehouse.model import Point

THROUGH = math.radians(120)
"""Two lanes leaving a junction at least this far apart are one corridor running through."""
BEND_AT_M = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0)
"""Where along a moved lane its new straight first piece may rejoin it."""
CORRIDOR_PROBE_M = 3.0
"""The corridor's direction at the moved junction is taken this far along it."""
SQUARE_M = 1.2
"""A moved cross lane first leaves the corridor square for this long (beyond the 1 m where
lane directions are probed), so the junction's zone stays that of a right-angle crossing."""
KEEP_END_M = 0.5
"""A moved lane keeps at least this much of its old course before its far end."""


def slide_junction(draft: Draft, key: str, edge: int, along: float, clear: BaseGeometry) -> str:
    """Move junction `key` `along` metres along its lane `edge`; return the moved junction
    ("" if its lanes cannot follow: no corridor running through it, or a lane that would leave
    the clear floor or cross another). The draft is only changed on success."""
    path = draft.path_from(edge, key)
    line = LineString(path)
    heading = lane_direction(path)
    others = [e for e in draft.incident(key) if e != edge]
    if not others or not 0.0 < along < line.length:
        return ""
    through = max(others, key=lambda e: _apart(lane_direction(draft.path_from(e, key)), heading))
    if _apart(lane_direction(draft.path_from(through, key)), heading) < THROUGH:
        return ""
    foot = line.interpolate(along)
    at = (foot.x, foot.y)
    fixed = multi_lines(
        [ln for e, (_, _, ln) in draft.edges.items() if e not in others and e != edge]
    )
    ahead = line.interpolate(min(line.length, along + CORRIDOR_PROBE_M))
    across = math.atan2(ahead.y - foot.y, ahead.x - foot.x) + math.pi / 2
    bent = {
        e: _bent(draft.path_from(e, key), at, None if e == through else across, clear, fixed)
        for e in others
    }
    if any(not b for b in bent.values()):
        return ""
    ends = {e: _far(draft, e, key) for e in others}
    tail = shapely.ops.substring(line, along, line.length)
    far = _far(draft, edge, key)
    for e in [edge, *others]:
        del draft.edges[e]
    del draft.pos[key]
    node = draft.new_node(at)
    draft.add_edge(node, far, tail)
    for e, coords in bent.items():
        draft.add_edge(node, ends[e], LineString(coords))
    return node


def _bent(
    path: list[Point], at: Point, across: float | None, clear: BaseGeometry, fixed: BaseGeometry
) -> list[Point]:
    """`path` (from the old junction) starting at `at` instead. A cross lane (`across` its
    square heading) first leaves the corridor square for `SQUARE_M`, so the moved junction
    keeps a right-angle zone; then, like the corridor itself (`across` None), it runs straight
    to its point furthest `BEND_AT_M` along that keeps to the clear floor and crosses no fixed
    lane (the longer the straight piece, the less it leans). Empty if none does."""
    line = LineString(path)
    squares = (SQUARE_M, 0.0) if across is not None else (0.0,)
    for square in squares:
        for d in sorted(BEND_AT_M, reverse=True):
            if d > line.length - KEEP_END_M:
                continue
            point = line.interpolate(d)
            head = [at]
            if square:
                head.append(_square_corner(at, (point.x, point.y), across or 0.0, square))
            piece = LineString([*head, (point.x, point.y)])
            if clear.covers(piece) and not shapely.intersects(fixed, piece):
                rest = shapely.ops.substring(line, d, line.length)
                return [*head, *((float(x), float(y)) for x, y in rest.coords)]
    return []


def _square_corner(at: Point, toward: Point, across: float, length: float) -> Point:
    """The point `length` from `at` along `across` or its opposite, whichever faces `toward`."""
    ux, uy = math.cos(across), math.sin(across)
    side = math.copysign(1.0, ux * (toward[0] - at[0]) + uy * (toward[1] - at[1]))
    return (at[0] + side * length * ux, at[1] + side * length * uy)


def _far(draft: Draft, edge: int, key: str) -> str:
    a, b, _ = draft.edges[edge]
    return b if a == key else a


def _apart(one: float, two: float) -> float:
    d = abs(one - two) % (2 * math.pi)
    return min(d, 2 * math.pi - d)
