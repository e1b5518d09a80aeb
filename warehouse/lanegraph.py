"""Floorplan -> lane graph (`Warehouse`), with the geometry the supervisor's safety model needs.

Steps: a roadmap of chains (corridor centres of the free space eroded by half the AGV's width
plus `MARGIN_M`, or the file's explicit lanes); every station joined by one straight access lane
to a junction on the roadmap (splitting a roadmap lane there); then the graph is made simple,
node clear zones are sized from the lane angles (`warehouse.clearance`) and lanes too short to
hold one AGV clear of both end zones are contracted (junction-junction) or their station is
re-attached further away. Ids are deterministic: stations keep their names, junctions become
`n1..` and lanes `l1..` in coordinate order.
"""

from __future__ import annotations

import networkx as nx
import shapely
import shapely.ops
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from warehouse.access import attach_stations
from warehouse.agv import AGV, AgvSpec
from warehouse.clearance import lane_direction, minimum_radius, node_radius
from warehouse.draft import Draft
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan, StationMark
from warehouse.model import Lane, Node, NodeKind, Warehouse, lane_capacity
from warehouse.roadmap import explicit_chains, skeleton_chains

MARGIN_M = 0.15
"""Extra clearance between a roadmap lane and any wall, beyond half the AGV's width."""
SIMPLIFY_M = 0.1
"""Lane simplification tolerance; smaller than MARGIN_M, so lanes stay clear of walls."""
ATTEMPTS = 6


def build_warehouse(floorplan: Floorplan, agv: AgvSpec = AGV) -> Warehouse:
    """The lane graph of `floorplan`; `MapError` names the station or object that prevents it."""
    where = floorplan.source
    _check_station_kinds(floorplan)
    free = floorplan.free_space
    for mark in floorplan.stations:
        _check_station_place(mark, floorplan, free, agv)
    if floorplan.lanes:
        chains = explicit_chains(floorplan.lanes)
    else:
        eroded = free.buffer(-(agv.width_m / 2 + MARGIN_M))
        chains = [c.simplify(SIMPLIFY_M) for c in skeleton_chains(eroded)]
    if not chains:
        raise MapError(where, "the free floor has no corridor wide enough for the AGV")
    reach = {mark.name: 2 * minimum_radius(agv) + agv.slot_m + 0.05 for mark in floorplan.stations}
    for _attempt in range(ATTEMPTS):
        draft = Draft.from_chains(chains)
        clear = free.buffer(-agv.width_m / 2)
        shapely.prepare(clear)
        attach_stations(draft, floorplan, clear, reach, agv)
        short = _settle(draft, clear, agv, where)
        if not short:
            warehouse = _freeze(draft, floorplan, agv)
            _check_reachable(warehouse, floorplan)
            return warehouse
        for name, needed in short.items():
            reach[name] = max(reach[name] + 0.5, min(needed, reach[name] + 3.0) + 0.1)
    name, needed = next(iter(short.items()))
    mark = draft.stations[name]
    raise MapError(
        f"{where}, object {mark.object_no}",
        f"station {name} is too close to the corridor: its access lane needs {needed:.2f} m",
    )


# --- stations ----------------------------------------------------------------------------
def _check_station_kinds(floorplan: Floorplan) -> None:
    for kind, label in (
        (NodeKind.LOADING, "loading station"),
        (NodeKind.UNLOADING, "unloading station (truck)"),
        (NodeKind.DOCK, "dock"),
    ):
        if not any(mark.kind == kind for mark in floorplan.stations):
            raise MapError(floorplan.source, f"no {label}: a warehouse needs at least one")


def _check_station_place(
    mark: StationMark, floorplan: Floorplan, free: BaseGeometry, agv: AgvSpec
) -> None:
    where = f"{floorplan.source}, object {mark.object_no}"
    point = Point(mark.x, mark.y)
    if not floorplan.floor.covers(point):
        raise MapError(
            where, f"station {mark.name} at ({mark.x:g}, {mark.y:g}) is outside the floor"
        )
    if floorplan.obstacles.intersects(point):
        raise MapError(
            where, f"station {mark.name} at ({mark.x:g}, {mark.y:g}) is inside a wall or obstacle"
        )
    gap = free.boundary.distance(point)
    if gap < agv.width_m / 2:
        raise MapError(
            where,
            f"station {mark.name} is {gap:.2f} m from a wall; a parked AGV needs "
            f"{agv.width_m / 2:.2f} m",
        )


# --- making the graph simple and every lane long enough ---------------------------------
def _settle(draft: Draft, clear: BaseGeometry, agv: AgvSpec, where: str) -> dict[str, float]:
    """Contract short junction lanes; return stations whose access lane is still too short."""
    for _ in range(4 * len(draft.edges) + 10):
        _make_simple(draft, agv)
        radius = _radii(draft, agv)
        short = sorted(
            (line.length - (radius[a] + radius[b] + agv.slot_m), edge)
            for edge, (a, b, line) in draft.edges.items()
            if line.length < radius[a] + radius[b] + agv.slot_m
        )
        junction_lanes = [
            edge
            for _, edge in short
            if not ({draft.edges[edge][0], draft.edges[edge][1]} & draft.stations.keys())
        ]
        if junction_lanes:
            edge = junction_lanes[0]
            a, b, _ = draft.edges[edge]
            keep = a if len(draft.incident(a)) >= len(draft.incident(b)) else b
            draft.contract(edge, keep, clear)
            continue
        result: dict[str, float] = {}
        for _, edge in short:
            a, b, _ = draft.edges[edge]
            station = a if a in draft.stations else b
            result[station] = radius[a] + radius[b] + agv.slot_m
        return result
    raise MapError(where, "the lane graph does not settle: lanes keep getting too short")


def _make_simple(draft: Draft, agv: AgvSpec) -> None:
    """Split loops and parallel lanes with intermediate nodes so two nodes share one lane;
    where the pieces would be too short to hold an AGV, drop the longer duplicate instead."""
    radius = _radii(draft, agv)
    seen: set[frozenset[str]] = set()
    for edge in sorted(draft.edges, key=lambda e: (draft.edges[e][2].length, e)):
        a, b, line = draft.edges[edge]
        ends = frozenset((a, b))
        if a != b and ends not in seen:
            seen.add(ends)
            continue
        pieces = 3 if a == b else 2
        piece = max(radius[a], radius[b]) + minimum_radius(agv) + agv.slot_m + 0.3
        if line.length < pieces * piece:
            del draft.edges[edge]
            continue
        first = draft.split(edge, line.length / pieces)
        if pieces == 3:
            tail = max(draft.incident(first))
            draft.split(tail, draft.edges[tail][2].length / 2)


def _radii(draft: Draft, agv: AgvSpec) -> dict[str, float]:
    result: dict[str, float] = {}
    for key in draft.pos:
        headings = [lane_direction(draft.path_from(e, key)) for e in draft.incident(key)]
        result[key] = node_radius(headings, agv)
    return result


# --- freezing -------------------------------------------------------------------------------
def _freeze(draft: Draft, floorplan: Floorplan, agv: AgvSpec) -> Warehouse:
    radius = _radii(draft, agv)
    used = {k for a, b, _ in draft.edges.values() for k in (a, b)}
    junctions = sorted(
        (k for k in draft.pos if k not in draft.stations and k in used),
        key=lambda k: (round(draft.pos[k][0], 6), round(draft.pos[k][1], 6)),
    )
    ids = {key: f"n{i}" for i, key in enumerate(junctions, start=1)}
    ids.update({name: name for name in draft.stations})
    nodes: dict[str, Node] = {}
    for key, node_id in ids.items():
        mark = draft.stations.get(key)
        x, y = draft.pos[key]
        nodes[node_id] = Node(
            id=node_id,
            kind=mark.kind if mark else NodeKind.INTERSECTION,
            x=x,
            y=y,
            name=mark.name if mark else None,
            pallet=mark.pallet if mark else None,
            radius_m=round(radius[key], 3),
        )
    lanes: dict[str, Lane] = {}
    ordered = sorted(
        draft.edges.values(),
        key=lambda e: (round(e[2].centroid.x, 6), round(e[2].centroid.y, 6), e[2].length),
    )
    for i, (a, b, line) in enumerate(ordered, start=1):
        geometry = tuple((float(x), float(y)) for x, y in line.coords)
        lanes[f"l{i}"] = Lane(
            id=f"l{i}",
            a=ids[a],
            b=ids[b],
            geometry=geometry,
            capacity=lane_capacity(line.length, radius[a], radius[b], agv.slot_m),
        )
    return Warehouse(nodes=nodes, lanes=lanes, name=_name(floorplan.source))


def _name(source: str) -> str:
    return source.replace("\\", "/").rsplit("/", 1)[-1].rsplit(".", 1)[0] or "warehouse"


def _check_reachable(warehouse: Warehouse, floorplan: Floorplan) -> None:
    component = {
        node: index
        for index, nodes in enumerate(nx.connected_components(warehouse.graph))
        for node in nodes
    }
    objects = {mark.name: mark.object_no for mark in floorplan.stations}
    for dock in warehouse.docks:
        for mark in sorted(floorplan.stations, key=lambda m: m.name):
            if component[mark.name] != component[dock.id]:
                raise MapError(
                    f"{floorplan.source}, object {mark.object_no}",
                    f"station {mark.name} is not reachable from dock {dock.id} "
                    f"(object {objects[dock.id]})",
                )
