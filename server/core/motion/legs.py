"""A core grant as legs: where a released path is split so that finishing a leg is a core event.

A `Proceed` onto a lane becomes up to three legs along `lane.path_from(via)`: to the clear
point past `via` (DONE = `Cleared(via)`), to the approach point (DONE = `InFront(to)`), and to
the stop point in front of `to` (no event; the vehicle stops there unless released further).
The distances follow the simulator's rules: stop point = radius(to) + AGV length/2 before `to`,
clear point = radius(via) + AGV length/2 past `via`, approach point = v_max^2/(2a) + margin
before the stop point (never before the clear point). A follower on a shared lane stops one
slot (AGV length + gap) behind each vehicle ahead, and never further than one slot behind where
the vehicle just ahead was last seen; it asks for nothing until it is at the front.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from shapely.geometry import LineString
from shapely.geometry import Point as ShapelyPoint
from shapely.ops import substring

from server.core.motion.convoy import release_target
from server.core.motion.marks import Mark, MarkKind, PlacedMark
from warehouse.agv import AgvSpec
from warehouse.model import Point, Warehouse

EPS = 1e-6  # metres: positions closer than this along a lane are the same place


@dataclass(eq=False)
class Leg:
    """One leg (a GOTO on the wire): its waypoints and the marks its DONE reports (a
    follower's leg may gain an "in_front" mark later, when the vehicle ahead leaves; hence
    mutable)."""

    waypoints: tuple[Point, ...]
    marks: list[Mark] = field(default_factory=list)
    end_s: float = 0.0  # distance along the lane where the leg ends


@dataclass(frozen=True)
class LaneGeometry:
    """One lane in one direction of travel, with the distances that matter to the scheduler."""

    lane: str
    via: str
    to: str
    path: LineString
    clear_s: float
    approach_s: float
    stop_s: float

    @classmethod
    def of(cls, warehouse: Warehouse, agv: AgvSpec, lane_id: str, via: str) -> LaneGeometry:
        lane = warehouse.lanes[lane_id]
        to = lane.other_end(via)
        path = LineString(lane.path_from(via))
        stop = max(0.0, path.length - warehouse.stop_back_m(lane_id, to, agv.length_m))
        clear = min(warehouse.clear_m(lane_id, via, agv.length_m), stop)
        return cls(lane_id, via, to, path, clear, max(stop - agv.approach_m, clear), stop)

    def slot_s(self, ahead: int, slot_m: float) -> float:
        """Where a vehicle with `ahead` vehicles in front of it on this lane stops."""
        return max(self.clear_s, self.stop_s - ahead * slot_m)

    def point_at(self, s: float) -> Point:
        p = self.path.interpolate(s)
        return (p.x, p.y)

    def along(self, point: Point) -> float:
        """How far along the lane (from its start) a position is, e.g. a vehicle's POSE."""
        return float(self.path.project(ShapelyPoint(point)))


class LaneGeometries:
    """Every lane's geometry in both directions of travel, each built once (the map never
    changes)."""

    def __init__(self, warehouse: Warehouse, agv: AgvSpec) -> None:
        self.warehouse = warehouse
        self.agv = agv
        self._built: dict[tuple[str, str], LaneGeometry] = {}

    def __call__(self, lane: str, via: str) -> LaneGeometry:
        """The lane driven from `via`."""
        key = (lane, via)
        if key not in self._built:
            self._built[key] = LaneGeometry.of(self.warehouse, self.agv, lane, via)
        return self._built[key]


def split(
    geometry: LaneGeometry, start: float, end: float, marks: list[PlacedMark]
) -> tuple[list[Leg], list[Mark]]:
    """Legs from `start` to `end` along the lane, one ending at each mark in between.

    Marks at or before `start` are already passed and come back separately; marks at the same
    place share a leg. The first waypoint of each leg is its first point after `start`.
    """
    passed = [mark for s, mark in marks if s <= start + EPS]
    ahead = sorted((min(s, end), mark) for s, mark in marks if s > start + EPS)
    legs: list[Leg] = []
    cursor = start
    for s, mark in ahead:
        if legs and abs(legs[-1].end_s - s) <= EPS:
            legs[-1].marks.append(mark)
            continue
        legs.append(Leg(_points(geometry.path, cursor, s), [mark], s))
        cursor = s
    if end > cursor + EPS:
        legs.append(Leg(_points(geometry.path, cursor, end), [], end))
    return legs, passed


def lane_marks(geometry: LaneGeometry, ahead: int) -> list[PlacedMark]:
    """The marks of a lane grant and where they lie: `InFront` only for the front vehicle."""
    marks: list[PlacedMark] = [(geometry.clear_s, (MarkKind.CLEARED, geometry.via))]
    if ahead == 0:
        marks.append((geometry.approach_s, (MarkKind.IN_FRONT, geometry.to)))
    return marks


def lane_legs(
    geometry: LaneGeometry, ahead: int, slot_m: float, from_node: bool, limit: float = math.inf
) -> list[Leg]:
    """The legs of a "depart" or "cross" grant, released up to the vehicle's slot but no
    further than `limit`; marks beyond that wait for a later leg. `from_node` (crossing an
    intersection) starts the first leg at the node centre; a departing vehicle stands there."""
    end = release_target(0.0, geometry.slot_s(ahead, slot_m), limit)
    marks = [(s, mark) for s, mark in lane_marks(geometry, ahead) if s <= end + EPS]
    legs, _ = split(geometry, 0.0, end, marks)
    if from_node and legs:
        legs[0].waypoints = (geometry.point_at(0.0), *legs[0].waypoints)
    return legs


def enter_leg(geometry: LaneGeometry, start: float) -> Leg:
    """The leg of an "enter" grant: from where the vehicle stands on the access lane to the
    station's centre (the lane's end); its DONE is `Arrived`."""
    end = geometry.path.length
    points = _points(geometry.path, start, end) if end > start + EPS else (geometry.point_at(end),)
    return Leg(points, [(MarkKind.ARRIVED, geometry.to)], end)


def _points(path: LineString, start: float, end: float) -> tuple[Point, ...]:
    piece = substring(path, start, end)
    coords = [(float(x), float(y)) for x, y in piece.coords]
    return tuple(coords[1:]) if len(coords) > 1 else tuple(coords)
