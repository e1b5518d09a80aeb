"""The lane graph as VDA 5050 nodes: where a vehicle may be told to stop, and what reaching
each place means to the core.

VDA 5050 releases a vehicle node by node and it stops only at nodes, while our core grants a
lane and expects the vehicle to stop in front of the node at its end. So besides the graph's
own nodes (intersections and stations, crossed at their centre) each lane driven from `via`
to `to` gets waypoints at the distances `server.core.motion.legs.LaneGeometry` computes, as the GoTo
legs do:
- `<lane>><to>:clear` where the vehicle's body has left `via`: reaching it is `Cleared(via)`;
- `<lane>><to>:approach` where the front vehicle asks to go on: `InFront(to)`;
- `<lane>><to>:stop` in front of `to`, where it stops unless released further;
- `<lane>><to>:slot<k>` where a follower with k vehicles ahead of it stops;
- `<lane>><to>:behind<s>` at `s` m along the lane, a slot behind where the vehicle ahead of
  a follower was last seen: how far the follower may go until that vehicle is seen further on.
Waypoints at the same distance merge into the first one (its marks joined). Reaching a
station node at the end of an "enter" grant is `Arrived(station)`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from shapely.geometry import LineString, Point
from shapely.ops import substring

from server.core.motion.legs import EPS, LaneGeometry
from server.core.motion.marks import Mark, MarkKind
from warehouse.agv import AGV, AgvSpec
from warehouse.model import Warehouse


@dataclass(frozen=True)
class Waypoint:
    """A VDA node on the way: position, the lane of the edge that leads to it and its length,
    and the core events reaching it stands for (empty for nodes merely driven through)."""

    node_id: str
    x: float
    y: float
    theta: float  # heading of travel there (a station: as the vehicle stands in it)
    lane: str | None
    edge_length: float
    s: float = 0.0  # distance along `lane` from its start in the direction of travel
    marks: tuple[Mark, ...] = ()


@dataclass(frozen=True)
class Layout:
    """Waypoints of one warehouse for one kind of AGV (read-only, like the map; what it
    computes for a lane is kept, since every grant shows the rest of the route again)."""

    warehouse: Warehouse
    agv: AgvSpec = AGV
    _geometries: dict[tuple[str, str], LaneGeometry] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _legs: dict[tuple[str, str], tuple[Waypoint, ...]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def geometry(self, lane: str, via: str) -> LaneGeometry:
        key = (lane, via)
        if key not in self._geometries:
            self._geometries[key] = LaneGeometry.of(self.warehouse, self.agv, lane, via)
        return self._geometries[key]

    def node(self, node_id: str) -> Waypoint:
        """A graph node as a route's first waypoint, with no incoming edge: at a station the
        vehicle faces out along its access lane (as it starts in its dock), elsewhere east."""
        node = self.warehouse.nodes[node_id]
        theta = self.warehouse.station_pose(node_id)[2] if node.is_station else 0.0
        return Waypoint(node_id, node.x, node.y, theta, None, 0.0, 0.0)

    def lane_points(
        self,
        geometry: LaneGeometry,
        start: float,
        ahead: int,
        in_front: bool,
        limit_s: float = math.inf,
    ) -> list[Waypoint]:
        """Waypoints after distance `start` along the lane up to where a vehicle with `ahead`
        vehicles in front of it stops, but no further than `limit_s` (a slot behind where the
        vehicle ahead was last seen). `in_front` places the InFront mark (the vehicle is or
        becomes the front one and has not been given the mark yet); if the approach point is
        at or behind `start`, the mark goes to the first waypoint released."""
        slot = geometry.slot_s(ahead, self.agv.slot_m)
        end = min(slot, limit_s)
        to = geometry.to
        candidates: list[tuple[float, str, tuple[Mark, ...]]] = [
            (geometry.clear_s, "clear", ((MarkKind.CLEARED, geometry.via),))
        ]
        if in_front and ahead == 0:
            candidates.append((geometry.approach_s, "approach", ((MarkKind.IN_FRONT, to),)))
        if end < slot - EPS:
            candidates.append((end, f"behind{end:.2f}", ()))
        else:
            candidates.append((end, "stop" if ahead == 0 else f"slot{ahead}", ()))
        # the clear point is always in a lane's first release, so only InFront can be late
        late = tuple(
            m for s, n, marks in candidates if n == "approach" and s <= start + EPS for m in marks
        )
        points: list[Waypoint] = []
        previous = start
        for s, name, marks in sorted(candidates, key=lambda c: c[0]):
            if s <= start + EPS or s > end + EPS:
                continue
            if points and s - points[-1].s <= EPS:
                last = points[-1]
                points[-1] = _with_marks(last, last.marks + marks)
                continue
            x, y = geometry.point_at(s)
            node_id = f"{geometry.lane}>{to}:{name}"
            point = Waypoint(
                node_id, x, y, _heading(geometry, s), geometry.lane, s - previous, s, marks
            )
            points.append(point)
            previous = s
        if late and points:
            points[0] = _with_marks(points[0], late + points[0].marks)
        return points

    def lane_end(self, geometry: LaneGeometry, start: float, marks: tuple[Mark, ...]) -> Waypoint:
        """The node at the lane's end, reached from distance `start` along it."""
        node = self.warehouse.nodes[geometry.to]
        length = max(0.0, geometry.path.length - start)
        end = geometry.path.length
        theta = _heading(geometry, end)
        return Waypoint(node.id, node.x, node.y, theta, geometry.lane, length, end, marks)

    def route(self, path: tuple[str, ...]) -> list[Waypoint]:
        """Every waypoint after `path[0]` along a node path, as the front vehicle drives it
        (what a horizon shows; marks are only given to what is released)."""
        points: list[Waypoint] = []
        for u, w in zip(path, path[1:], strict=False):
            points += self._leg(self.warehouse.lane_between(u, w).id, u)
        return points

    def path_between(self, start: Waypoint, end: Waypoint) -> tuple[tuple[float, float], ...]:
        """The lane's own path from `start` to `end` (on `end.lane`), bends included: a VDA
        edge is a straight line unless it carries a trajectory, and lanes may curve."""
        if end.lane is None:
            return ((start.x, start.y), (end.x, end.y))
        line = LineString(self.warehouse.lanes[end.lane].geometry)
        part = substring(
            line, line.project(Point(start.x, start.y)), line.project(Point(end.x, end.y))
        )
        coords = tuple((float(x), float(y)) for x, y in part.coords)
        return coords if len(coords) >= 2 else ((start.x, start.y), (end.x, end.y))

    def _leg(self, lane: str, via: str) -> tuple[Waypoint, ...]:
        """A whole lane as the front vehicle drives it, up to and including its end node."""
        key = (lane, via)
        if key not in self._legs:
            geometry = self.geometry(lane, via)
            points = self.lane_points(geometry, 0.0, 0, in_front=True)
            start = points[-1].s if points else 0.0
            end = self.lane_end(geometry, start, ())
            self._legs[key] = (*(_with_marks(p, ()) for p in points), end)
        return self._legs[key]


def _with_marks(point: Waypoint, marks: tuple[Mark, ...]) -> Waypoint:
    return Waypoint(
        point.node_id, point.x, point.y, point.theta, point.lane, point.edge_length, point.s, marks
    )


def _heading(geometry: LaneGeometry, s: float) -> float:
    """Direction of travel at distance `s` along the lane, in (-pi, pi]."""
    step = min(0.05, geometry.path.length / 2)
    a = geometry.point_at(max(0.0, s - step))
    b = geometry.point_at(min(geometry.path.length, s + step))
    return math.atan2(b[1] - a[1], b[0] - a[0])
