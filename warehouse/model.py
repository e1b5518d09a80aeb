"""The lane graph the supervisor drives on: stations and intersections joined by lanes.

Built once (by `warehouse.lanegraph` from a floorplan) and then read-only. Node and lane ids are
strings: stations are named by their station name (`Loading-A`, `Truck-1`, `Dock-3`), other
nodes and lanes get generated ids. The graph is simple (at most one lane between two nodes), so
a route is just a sequence of node ids.

Invariants a builder must establish (checked by `Warehouse.__post_init__`):
- every station is a leaf, joined to the rest by exactly one access lane, so a vehicle standing
  at a station never blocks anyone else's through-route;
- every lane's geometry runs from its `a` node's position to its `b` node's position;
- capacity >= 1.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString

Point = tuple[float, float]


class NodeKind(StrEnum):
    INTERSECTION = "intersection"
    LOADING = "loading"
    UNLOADING = "unloading"
    DOCK = "dock"


STATION_KINDS = frozenset({NodeKind.LOADING, NodeKind.UNLOADING, NodeKind.DOCK})


@dataclass(frozen=True)
class Node:
    """A place a vehicle can stand on. `radius_m` is the zone kept clear around it: a vehicle
    waiting to enter the node stops with its front at this distance from the centre."""

    id: str
    kind: NodeKind
    x: float
    y: float
    name: str | None = None
    pallet: str | None = None
    radius_m: float = 0.6

    @property
    def position(self) -> Point:
        return (self.x, self.y)

    @property
    def is_station(self) -> bool:
        return self.kind in STATION_KINDS


@dataclass(frozen=True)
class Lane:
    """A lane a vehicle drives a->b or b->a, or only a->b when it is `oneway`. `capacity` AGVs
    fit in a row."""

    id: str
    a: str
    b: str
    geometry: tuple[Point, ...]
    capacity: int = 1
    oneway: bool = False

    def drivable_from(self, node_id: str) -> bool:
        return node_id == self.a or (node_id == self.b and not self.oneway)

    @property
    def length_m(self) -> float:
        return polyline_length(self.geometry)

    def other_end(self, node_id: str) -> str:
        if node_id == self.a:
            return self.b
        if node_id == self.b:
            return self.a
        raise ValueError(f"node {node_id} is not an end of lane {self.id}")

    def leave_distance(self, node_id: str, radius: float) -> float:
        """Along-lane distance from end `node_id` to where the lane is `radius` away from it."""
        return _leave_distance(self.path_from(node_id), radius)

    def path_from(self, node_id: str) -> tuple[Point, ...]:
        """The geometry in the direction of travel starting at `node_id`."""
        if node_id == self.a:
            return self.geometry
        if node_id == self.b:
            return tuple(reversed(self.geometry))
        raise ValueError(f"node {node_id} is not an end of lane {self.id}")


def _leave_distance(path: tuple[Point, ...], radius: float) -> float:
    """Distance along `path` to where it first gets `radius` away (straight line) from path[0].

    A lane may bend inside a node's clear zone, so measuring the zone along the lane would let
    a waiting vehicle stand inside it; this measures where the lane really leaves it.
    """
    centre = path[0]
    travelled = 0.0
    for p, q in zip(path, path[1:], strict=False):
        seg = math.dist(p, q)
        if math.dist(centre, q) >= radius:
            # solve |p + u (q - p) - centre| = radius for the first u in [0, 1]
            dx, dy = q[0] - p[0], q[1] - p[1]
            fx, fy = p[0] - centre[0], p[1] - centre[1]
            a = dx * dx + dy * dy
            b = 2 * (fx * dx + fy * dy)
            c = fx * fx + fy * fy - radius * radius
            u = (-b + math.sqrt(max(0.0, b * b - 4 * a * c))) / (2 * a) if a > 0 else 0.0
            return travelled + min(max(u, 0.0), 1.0) * seg
        travelled += seg
    return travelled


def polyline_length(points: Iterable[Point]) -> float:
    pts = list(points)
    return sum(math.dist(p, q) for p, q in zip(pts, pts[1:], strict=False))


@dataclass(frozen=True)
class Warehouse:
    """Nodes and lanes plus a networkx view for path queries (edge weight = lane length)."""

    nodes: Mapping[str, Node]
    lanes: Mapping[str, Lane]
    name: str = "warehouse"
    graph: nx.Graph = field(init=False, repr=False, compare=False)
    drive_graph: nx.DiGraph = field(init=False, repr=False, compare=False)
    """The directions vehicles may drive: both ways along a two-way lane, one along a one-way."""
    _lane_by_ends: dict[frozenset[str], str] = field(init=False, repr=False, compare=False)
    _path_cache: dict[tuple[str, ...], tuple[frozenset[str], frozenset[str]]] = field(
        init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        graph = nx.Graph()
        by_ends: dict[frozenset[str], str] = {}
        for node in self.nodes.values():
            graph.add_node(node.id)
        for lane in self.lanes.values():
            self._check_lane(lane)
            ends = frozenset((lane.a, lane.b))
            if ends in by_ends:
                raise ValueError(f"lanes {by_ends[ends]} and {lane.id} join the same two nodes")
            by_ends[ends] = lane.id
            graph.add_edge(lane.a, lane.b, lane=lane.id, weight=lane.length_m)
        for node in self.nodes.values():
            if node.is_station and graph.degree(node.id) != 1:
                raise ValueError(
                    f"station {node.id} must have exactly one access lane, "
                    f"has {graph.degree(node.id)}"
                )
        drive = nx.DiGraph()
        drive.add_nodes_from(graph.nodes)
        for lane in self.lanes.values():
            drive.add_edge(lane.a, lane.b, lane=lane.id, weight=lane.length_m)
            if not lane.oneway:
                drive.add_edge(lane.b, lane.a, lane=lane.id, weight=lane.length_m)
        object.__setattr__(self, "graph", graph)
        object.__setattr__(self, "drive_graph", drive)
        object.__setattr__(self, "_lane_by_ends", by_ends)
        object.__setattr__(self, "_path_cache", {})

    def _check_lane(self, lane: Lane) -> None:
        if lane.a not in self.nodes or lane.b not in self.nodes:
            raise ValueError(f"lane {lane.id} joins unknown nodes {lane.a}, {lane.b}")
        if lane.a == lane.b:
            raise ValueError(f"lane {lane.id} is a loop at {lane.a}")
        if lane.capacity < 1:
            raise ValueError(f"lane {lane.id} has capacity {lane.capacity} < 1")
        if len(lane.geometry) < 2:
            raise ValueError(f"lane {lane.id} has fewer than two points")

    # --- queries -------------------------------------------------------------------------
    def lane_between(self, u: str, v: str) -> Lane:
        try:
            return self.lanes[self._lane_by_ends[frozenset((u, v))]]
        except KeyError:
            raise KeyError(f"no lane between {u} and {v}") from None

    def path_resources(self, path: tuple[str, ...]) -> tuple[frozenset[str], frozenset[str]]:
        """The lanes and the stations a node path uses; cached, the scheduler asks often."""
        cached = self._path_cache.get(path)
        if cached is None:
            lanes = frozenset(
                self.lane_between(u, v).id for u, v in zip(path, path[1:], strict=False)
            )
            stations = frozenset(n for n in path if self.nodes[n].is_station)
            cached = self._path_cache[path] = (lanes, stations)
        return cached

    def stations(self, kind: NodeKind) -> list[Node]:
        return sorted((n for n in self.nodes.values() if n.kind == kind), key=lambda n: n.id)

    @property
    def docks(self) -> list[Node]:
        return self.stations(NodeKind.DOCK)

    @property
    def loading_stations(self) -> list[Node]:
        return self.stations(NodeKind.LOADING)

    @property
    def trucks(self) -> list[Node]:
        return self.stations(NodeKind.UNLOADING)

    def loading_station_for(self, pallet: str) -> Node | None:
        """The loading station producing `pallet` (case-insensitive), if any."""
        for node in self.loading_stations:
            if node.pallet is not None and node.pallet.casefold() == pallet.casefold():
                return node
        return None

    def stop_back_m(self, lane_id: str, to: str, vehicle_length_m: float) -> float:
        """Along-lane distance before node `to` where a vehicle waiting to enter it has its
        centre: its front is then at the node's clear zone, measured in a straight line."""
        return self.lanes[lane_id].leave_distance(
            to, self.nodes[to].radius_m + vehicle_length_m / 2
        )

    def clear_m(self, lane_id: str, via: str, vehicle_length_m: float) -> float:
        """Along-lane distance past node `via` at which a vehicle's rear has left its zone."""
        return self.lanes[lane_id].leave_distance(
            via, self.nodes[via].radius_m + vehicle_length_m / 2
        )

    def station_pose(self, station_id: str) -> tuple[float, float, float]:
        """(x, y, heading) of a vehicle parked at a station, facing out along its access lane,
        as vehicles start in their docks."""
        node = self.nodes[station_id]
        (x0, y0), (x1, y1) = self.access_lane(station_id).path_from(station_id)[:2]
        return (node.x, node.y, math.atan2(y1 - y0, x1 - x0))

    def access_lane(self, station_id: str) -> Lane:
        (neighbour,) = self.graph.neighbors(station_id)
        return self.lane_between(station_id, neighbour)

    def route_length(self, route: list[str]) -> float:
        return sum(self.lane_between(u, v).length_m for u, v in zip(route, route[1:], strict=False))

    @property
    def total_lane_length_m(self) -> float:
        return sum(lane.length_m for lane in self.lanes.values())

    # --- GeoJSON ---------------------------------------------------------------------------
    def to_geojson(self) -> dict[str, Any]:
        """A FeatureCollection in metres: nodes as Points, lanes as LineStrings."""
        features: list[dict[str, Any]] = []
        for node in sorted(self.nodes.values(), key=lambda n: n.id):
            features.append(
                {
                    "type": "Feature",
                    "geometry": {"type": "Point", "coordinates": [node.x, node.y]},
                    "properties": {
                        "id": node.id,
                        "kind": str(node.kind),
                        "name": node.name,
                        "pallet": node.pallet,
                        "radius_m": node.radius_m,
                    },
                }
            )
        for lane in sorted(self.lanes.values(), key=lambda lane: lane.id):
            features.append(
                {
                    "type": "Feature",
                    "geometry": {
                        "type": "LineString",
                        "coordinates": [list(p) for p in lane.geometry],
                    },
                    "properties": {
                        "id": lane.id,
                        "from": lane.a,
                        "to": lane.b,
                        "length_m": round(lane.length_m, 3),
                        "capacity": lane.capacity,
                        "oneway": lane.oneway,
                    },
                }
            )
        return {"type": "FeatureCollection", "name": self.name, "features": features}

    @classmethod
    def from_geojson(cls, data: Mapping[str, Any]) -> Warehouse:
        """Inverse of `to_geojson`, so a lane graph can be edited in QGIS and loaded back."""
        nodes: dict[str, Node] = {}
        lanes: dict[str, Lane] = {}
        for feature in data.get("features", []):
            props = feature["properties"]
            coords = feature["geometry"]["coordinates"]
            if feature["geometry"]["type"] == "Point":
                nodes[props["id"]] = Node(
                    id=props["id"],
                    kind=NodeKind(props["kind"]),
                    x=float(coords[0]),
                    y=float(coords[1]),
                    name=props.get("name"),
                    pallet=props.get("pallet"),
                    radius_m=float(props.get("radius_m", 0.6)),
                )
            else:
                lanes[props["id"]] = Lane(
                    id=props["id"],
                    a=props["from"],
                    b=props["to"],
                    geometry=tuple((float(x), float(y)) for x, y in coords),
                    capacity=int(props["capacity"]),
                    oneway=bool(props.get("oneway", False)),
                )
        return cls(nodes=nodes, lanes=lanes, name=str(data.get("name", "warehouse")))


ROOM_SLACK_M = 0.02
"""Spare length a lane keeps beyond one AGV between its clear point and its stop point."""


def lane_room_m(
    geometry: tuple[Point, ...], radius_a: float, radius_b: float, vehicle_length_m: float
) -> float:
    """Along-lane length left between the point where a vehicle has cleared one end's zone and
    the point where it stops in front of the other end's zone (the same both ways). A lane
    must leave `ROOM_SLACK_M` or more: the simulators report `Cleared(via)` before
    `InFront(to)`, so a vehicle clears the node behind it before it stops for the next one.
    One AGV length is enough; the follow gap is only needed between two vehicles on a lane."""
    half = vehicle_length_m / 2
    return (
        polyline_length(geometry)
        - _leave_distance(geometry, radius_a + half)
        - _leave_distance(tuple(reversed(geometry)), radius_b + half)
    )


FOLLOW_SAMPLE_M = 0.05
FOLLOW_MARGIN_M = 0.01
"""Sampling every `FOLLOW_SAMPLE_M` can miss the closest pair by a few millimetres."""


def followers_fit(geometry: tuple[Point, ...], slot_m: float, apart_m: float) -> bool:
    """Whether two vehicles one slot apart along the lane (a follower stops a slot behind the
    vehicle ahead, measured along the lane) are always at least `apart_m` apart in a straight
    line. Round a sharp bend they are not: the leader turning on the spot at the corner and the
    follower a slot behind it would touch, so such a lane holds one vehicle."""
    total = polyline_length(geometry)
    if total <= slot_m:
        return True
    line = LineString(geometry)
    along = np.arange(0.0, total - slot_m + 1e-9, FOLLOW_SAMPLE_M)
    first = shapely.get_coordinates(shapely.line_interpolate_point(line, along))
    second = shapely.get_coordinates(shapely.line_interpolate_point(line, along + slot_m))
    return bool(np.all(np.hypot(*(second - first).T) >= apart_m + FOLLOW_MARGIN_M))


def lane_capacity(length_m: float, radius_a: float, radius_b: float, slot_m: float) -> int:
    """How many AGVs fit in a row between the clear zones at both ends.

    Builders merge nodes until every lane fits at least one slot, so a vehicle granted a lane
    is always clear of both end nodes; the floor of 1 only guards rounding.
    """
    usable = length_m - radius_a - radius_b
    return max(1, int(usable // slot_m))
