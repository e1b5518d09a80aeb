"""Quality figures of a lane graph, as printed by `loadmaster map`.

Besides all station pairs, the figures that measure what vehicles drive: the detour on each
kind of mission leg (dock -> loading, loading -> truck, truck -> loading, truck -> dock), the
share of junctions on those legs where a vehicle turns sharply, and the least distance between
two lanes that share no node.

`normalised_mean_shortest_path` compares lane-graph distances between stations with the
shortest collision-free path of the AGV's centre in the free space (`_far`: only pairs at least
`FAR_M` apart). That geodesic is computed exactly on a visibility graph: the free space is
eroded by half the AGV's width (so the centre may go anywhere in it), and the shortest path in
a polygonal domain bends only at its vertices, so the vertices plus the stations, joined
wherever a straight segment stays inside, contain it. Rounded corners of the erosion are
approximated by few segments (`QUAD_SEGS`), which may make the geodesic a few millimetres
long, never short.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry
from shapely.geometry.polygon import orient

from warehouse.agv import AGV, AgvSpec
from warehouse.clearance import lane_direction
from warehouse.mapfile import MapBundle
from warehouse.model import Node, NodeKind, Point, Warehouse
from warehouse.oneway import one_way_share

QUAD_SEGS = 2
FAR_M = 15.0
"""Pairs at least this far apart (geodesic) make the `_far` figure: neighbouring stations on
one wall cost two access lanes however the roads run, which dominates the all-pairs mean."""


def quality_report(bundle: MapBundle, agv: AgvSpec = AGV) -> dict[str, Any]:
    """`loadmaster map`'s figures: the map file, what `lane_quality` measures, the build time."""
    figures = lane_quality(bundle.warehouse, bundle.floorplan.free_space, agv)
    return {"map": str(bundle.path), **figures, "build_s": round(bundle.build_s, 4)}


def lane_quality(
    warehouse: Warehouse, free: BaseGeometry | None, agv: AgvSpec = AGV
) -> dict[str, Any]:
    """The figures named in the module docstring plus counts; lengths in metres. Without the
    free space (a service run on a lane graph alone) the figures that compare with it or with
    the walls are None."""
    graph_only = {
        "nodes": len(warehouse.nodes),
        "lanes": len(warehouse.lanes),
        "total_lane_length_m": round(warehouse.total_lane_length_m, 3),
        "stations": {
            str(kind): len(warehouse.stations(kind))
            for kind in (NodeKind.LOADING, NodeKind.UNLOADING, NodeKind.DOCK)
        },
        "all_stations_reachable_from_every_dock": all_reachable(warehouse),
        "sharp_turn_share": round(sharp_turn_share(warehouse), 4),
        "one_way_share": round(one_way_share(warehouse), 4),
        "min_lane_separation_m": round(min_lane_separation(warehouse), 3),
    }
    if free is None:
        against_free_space: dict[str, Any] = dict.fromkeys(
            (
                "min_wall_clearance_m",
                "normalised_mean_shortest_path",
                "normalised_mean_shortest_path_far",
                "mission_leg_detour",
            )
        )
    else:
        pairs = path_ratios(warehouse, free, agv)
        detours = mission_leg_detours(warehouse, free, agv)
        against_free_space = {
            "min_wall_clearance_m": round(min_wall_clearance(warehouse, free), 3),
            "normalised_mean_shortest_path": round(_mean(pairs, 0.0), 4),
            "normalised_mean_shortest_path_far": round(_mean(pairs, FAR_M), 4),
            "mission_leg_detour": {leg: round(ratio, 4) for leg, ratio in detours.items()},
        }
    return {**graph_only, **against_free_space}


def _mean(pairs: list[tuple[float, float]], min_geodesic_m: float) -> float:
    ratios = [ratio for straight, ratio in pairs if straight >= min_geodesic_m]
    return float(np.mean(ratios)) if ratios else math.nan


def all_reachable(warehouse: Warehouse) -> bool:
    """Every station can be driven to from every dock and back (one-way lanes count)."""
    stations = [node.id for node in warehouse.nodes.values() if node.is_station]
    graph = warehouse.drive_graph
    return all(
        nx.has_path(graph, dock.id, station) and nx.has_path(graph, station, dock.id)
        for dock in warehouse.docks
        for station in stations
    )


def min_wall_clearance(warehouse: Warehouse, free: BaseGeometry) -> float:
    """Smallest distance from any lane to any wall, obstacle or the floor's edge."""
    lines = [LineString(lane.geometry) for lane in warehouse.lanes.values()]
    if not lines:
        return math.inf
    return float(np.min(shapely.distance(np.array(lines), free.boundary)))


def normalised_mean_shortest_path(
    warehouse: Warehouse, free: BaseGeometry, agv: AgvSpec = AGV, min_geodesic_m: float = 0.0
) -> float:
    """Mean over station pairs (at least `min_geodesic_m` apart) of lane-graph distance /
    free-space geodesic distance."""
    if sum(1 for n in warehouse.nodes.values() if n.is_station) < 2:
        return 1.0
    return _mean(path_ratios(warehouse, free, agv), min_geodesic_m)


MISSION_LEGS = {
    "dock_to_loading": (NodeKind.DOCK, NodeKind.LOADING),
    "loading_to_truck": (NodeKind.LOADING, NodeKind.UNLOADING),
    "truck_to_loading": (NodeKind.UNLOADING, NodeKind.LOADING),
    "truck_to_dock": (NodeKind.UNLOADING, NodeKind.DOCK),
}
"""The legs vehicles drive: out of the dock to a loading station, on to a truck, back to a
loading station for the next pallet, home to the dock."""
SHARP_TURN = math.radians(45)


def mission_leg_detours(
    warehouse: Warehouse, free: BaseGeometry, agv: AgvSpec = AGV
) -> dict[str, float]:
    """Mean lane-graph distance / free-space geodesic over every pair of each leg kind."""
    stations, geodesic = _station_geodesics(warehouse, free, agv)
    lengths = dict(nx.all_pairs_dijkstra_path_length(warehouse.drive_graph))
    index = {node.id: i for i, node in enumerate(stations)}
    result = {}
    for leg, (start, end) in MISSION_LEGS.items():
        ratios = [
            lengths[a.id][b.id] / geodesic[index[a.id]][index[b.id]]
            for a in warehouse.stations(start)
            for b in warehouse.stations(end)
            if b.id in lengths[a.id] and geodesic[index[a.id]].get(index[b.id], 0.0) > 1e-9
        ]
        result[leg] = float(np.mean(ratios)) if ratios else math.nan
    return result


def sharp_turn_share(warehouse: Warehouse) -> float:
    """Share of the junctions passed on the shortest mission legs where the vehicle turns by
    more than 45 degrees (a differential drive stops and turns on the spot there)."""
    turns = sharp = 0
    for start, end in MISSION_LEGS.values():
        for a in warehouse.stations(start):
            for b in warehouse.stations(end):
                if not nx.has_path(warehouse.drive_graph, a.id, b.id):
                    continue
                path = nx.shortest_path(warehouse.drive_graph, a.id, b.id, weight="weight")
                for before, node, after in zip(path, path[1:], path[2:], strict=False):
                    arriving = warehouse.lane_between(before, node).path_from(node)
                    leaving = warehouse.lane_between(node, after).path_from(node)
                    turn = math.pi - _angle(lane_direction(arriving), lane_direction(leaving))
                    turns += 1
                    sharp += turn > SHARP_TURN
    return sharp / turns if turns else 0.0


def min_lane_separation(warehouse: Warehouse) -> float:
    """Smallest distance between two lanes that share no node (the separation rules keep it
    at two corridor half-widths, 1.09 m, or more)."""
    lanes = sorted(warehouse.lanes.values(), key=lambda lane: lane.id)
    lines = [LineString(lane.geometry) for lane in lanes]
    found = math.inf
    for i, one in enumerate(lanes):
        for j in range(i + 1, len(lanes)):
            if not {one.a, one.b} & {lanes[j].a, lanes[j].b}:
                found = min(found, float(lines[i].distance(lines[j])))
    return found


def _angle(one: float, two: float) -> float:
    d = abs(one - two) % (2 * math.pi)
    return min(d, 2 * math.pi - d)


def _station_geodesics(
    warehouse: Warehouse, free: BaseGeometry, agv: AgvSpec
) -> tuple[list[Node], dict[int, dict[int, float]]]:
    stations = sorted((n for n in warehouse.nodes.values() if n.is_station), key=lambda n: n.id)
    space = free.buffer(-agv.width_m / 2, quad_segs=QUAD_SEGS)
    return stations, _visibility_distances(space, [n.position for n in stations])


def path_ratios(
    warehouse: Warehouse, free: BaseGeometry, agv: AgvSpec = AGV
) -> list[tuple[float, float]]:
    """(geodesic distance, lane-graph distance / geodesic) for every connected station pair."""
    if sum(1 for n in warehouse.nodes.values() if n.is_station) < 2:
        return []
    stations, geodesic = _station_geodesics(warehouse, free, agv)
    lengths = dict(nx.all_pairs_dijkstra_path_length(warehouse.drive_graph))
    pairs = []
    for i, j in itertools.combinations(range(len(stations)), 2):
        straight = geodesic[i].get(j)
        through_lanes = lengths[stations[i].id].get(stations[j].id)
        if straight and through_lanes is not None and straight > 1e-9:
            pairs.append((straight, through_lanes / straight))
    return pairs


def _visibility_distances(space: BaseGeometry, points: list[Point]) -> dict[int, dict[int, float]]:
    corners, before, after = _reflex_vertices(space)
    count = len(points)
    coords = np.vstack([np.asarray(points, dtype=float).reshape(-1, 2), corners])
    # stations have no neighbours: give them their own position, which every test passes
    prev = np.vstack([coords[:count], before])
    nxt = np.vstack([coords[:count], after])
    i, j = np.triu_indices(len(coords), k=1)
    keep = _tangent(coords, prev, nxt, i, j) & _tangent(coords, prev, nxt, j, i)
    i, j = i[keep], j[keep]
    segments = shapely.linestrings(np.stack([coords[i], coords[j]], axis=1))
    shapely.prepare(space)
    visible = shapely.covers(space, segments)
    graph = nx.Graph()
    graph.add_nodes_from(range(len(coords)))
    lengths = np.hypot(*(coords[i] - coords[j]).T)
    for a, b, length in zip(i[visible], j[visible], lengths[visible], strict=True):
        graph.add_edge(int(a), int(b), weight=float(length))
    return {
        a: {b: d for b, d in nx.single_source_dijkstra_path_length(graph, a).items() if b < count}
        for a in range(count)
    }


def _tangent(
    coords: np.ndarray, prev: np.ndarray, nxt: np.ndarray, i: np.ndarray, j: np.ndarray
) -> np.ndarray:
    """A shortest path only leaves a corner along a line with both neighbours on one side."""
    d = coords[j] - coords[i]
    p, n = prev[i] - coords[i], nxt[i] - coords[i]
    side_p = d[:, 0] * p[:, 1] - d[:, 1] * p[:, 0]
    side_n = d[:, 0] * n[:, 1] - d[:, 1] * n[:, 0]
    return side_p * side_n >= -1e-12


def _reflex_vertices(space: BaseGeometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices where the free space turns inward (the only places a shortest path bends),
    with their ring neighbours before and after."""
    found: list[np.ndarray] = [np.empty((0, 2))] * 3
    parts: list[list[np.ndarray]] = [[], [], []]
    for polygon in shapely.get_parts(space):
        if polygon.geom_type != "Polygon":
            continue
        polygon = orient(polygon, 1.0)  # interior on the left of every ring
        for ring in (polygon.exterior, *polygon.interiors):
            coords = np.asarray(ring.coords)[:-1]
            before, after = np.roll(coords, 1, axis=0), np.roll(coords, -1, axis=0)
            ab, bc = coords - before, after - coords
            reflex = ab[:, 0] * bc[:, 1] - ab[:, 1] * bc[:, 0] < -1e-12
            for store, values in zip(parts, (coords, before, after), strict=True):
                store.append(values[reflex])
    for k, store in enumerate(parts):
        if store:
            found[k] = np.vstack(store)
    return found[0], found[1], found[2]
