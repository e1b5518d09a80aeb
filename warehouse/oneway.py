"""One-way lanes where two-way single lanes make vehicles wait for each other.

On a two-way lane, vehicles that want it in opposite directions take turns (a lane holds
vehicles driving one way at a time), and the scheduler must keep a whole corridor free for
one of them. Where the floorplan offers
another way round, making such a lane one-way in its busier direction turns the pair of routes
into a loop: nobody meets head-on, at the price of some detour for the other direction.

The layout is chosen from the traffic the missions cause: every leg a vehicle drives (dock to
loading station, loading station to truck, truck to loading station, truck to dock) is routed
over the shortest way, and each lane counts the legs that drive it each way. Lanes driven both
ways are tried, the most contested first; one stays one-way if every station can still reach
every other and the legs' total length grows by at most `max_detour` over the two-way layout.
Lanes that join a station (its bay), and lanes on the only way between two parts of the map
(bridges), stay two-way.
"""

from __future__ import annotations

from dataclasses import replace
from enum import StrEnum
from itertools import product

import networkx as nx
from scipy.sparse import csr_array
from scipy.sparse.csgraph import dijkstra

from warehouse.leg_routes import Leg, LegRoutes
from warehouse.model import Lane, Warehouse


class LaneLayout(StrEnum):
    """How a map's lanes are driven: as built (every lane both ways) or with contested lanes
    made one-way (the default)."""

    TWO_WAY = "two-way"
    ONE_WAY = "one-way"


def lay_out(
    warehouse: Warehouse, lanes: LaneLayout, two_way: frozenset[str] = frozenset()
) -> Warehouse:
    """The lanes as `lanes` says; lanes in `two_way` (drawn `oneway` no) stay two-way."""
    if lanes is LaneLayout.ONE_WAY:
        return one_way_layout(warehouse, two_way=two_way)
    return warehouse


def mission_legs(warehouse: Warehouse) -> list[Leg]:
    """The legs missions drive: dock -> loading, loading -> truck, truck -> loading, truck ->
    dock, for every dock, loading station and truck."""
    docks = [n.id for n in warehouse.docks]
    loading = [n.id for n in warehouse.loading_stations]
    trucks = [n.id for n in warehouse.trucks]
    legs = [*product(docks, loading), *product(loading, trucks), *product(trucks, loading)]
    legs += list(product(trucks, docks))
    return legs


def total_length(warehouse: Warehouse, legs: list[Leg]) -> float:
    """The legs' summed shortest lengths (inf if one cannot be driven). Computed by scipy's
    Dijkstra from every leg's source at once: the same sums as networkx's, a layout tries
    this once per candidate lane."""
    graph = warehouse.drive_graph
    index = {node: i for i, node in enumerate(graph)}
    ends = [(index[u], index[v], weight) for u, v, weight in graph.edges(data="weight")]
    rows, cols, weights = zip(*ends, strict=True) if ends else ((), (), ())
    matrix = csr_array((weights, (rows, cols)), shape=(len(index), len(index)))
    sources = {source: row for row, source in enumerate(dict.fromkeys(s for s, _ in legs))}
    lengths = dijkstra(matrix, indices=[index[source] for source in sources])
    total = 0.0
    for source, target in legs:
        total += float(lengths[sources[source], index[target]])
    return total


def one_way_layout(
    warehouse: Warehouse,
    legs: list[Leg] | None = None,
    max_detour: float = 0.10,
    two_way: frozenset[str] = frozenset(),
) -> Warehouse:
    """The warehouse with contested two-way lanes (other than those in `two_way`) made one-way
    where that fits."""
    legs = legs if legs is not None else mission_legs(warehouse)
    if not legs:
        return warehouse
    budget = total_length(warehouse, legs) * (1.0 + max_detour)
    bridges = {frozenset(edge) for edge in nx.bridges(warehouse.graph)}
    tried: set[str] = set(two_way)
    routes = LegRoutes(warehouse, legs)
    while True:
        counts = routes.traffic
        candidates = sorted(
            (
                (min(counts[(lane.id, lane.a)], counts[(lane.id, lane.b)]), lane.id)
                for lane in warehouse.lanes.values()
                if _may_be_one_way(warehouse, lane, bridges) and lane.id not in tried
            ),
            reverse=True,
        )
        contested = [(score, lane_id) for score, lane_id in candidates if score > 0]
        if not contested:
            return warehouse
        changed = False
        for _score, lane_id in contested:
            tried.add(lane_id)
            lane = warehouse.lanes[lane_id]
            forward = counts[(lane.id, lane.a)] >= counts[(lane.id, lane.b)]
            trial = _with_lane(warehouse, _one_way(lane, forward))
            if _stations_connected(trial) and total_length(trial, legs) <= budget:
                warehouse, changed = trial, True
                routes.update(trial, lane)
                break  # the traffic changed: count again
        if not changed:
            return warehouse


def one_way_share(warehouse: Warehouse) -> float:
    """The share of lane length that is one-way."""
    total = sum(lane.length_m for lane in warehouse.lanes.values())
    one_way = sum(lane.length_m for lane in warehouse.lanes.values() if lane.oneway)
    return one_way / total if total else 0.0


def _may_be_one_way(warehouse: Warehouse, lane: Lane, bridges: set[frozenset[str]]) -> bool:
    ends = (warehouse.nodes[lane.a], warehouse.nodes[lane.b])
    return (
        not lane.oneway
        and not any(node.is_station for node in ends)
        and frozenset((lane.a, lane.b)) not in bridges
    )


def _one_way(lane: Lane, forward: bool) -> Lane:
    """The lane driven only in its busier direction (a -> b after the swap)."""
    if forward:
        return replace(lane, oneway=True)
    return replace(lane, a=lane.b, b=lane.a, geometry=lane.geometry[::-1], oneway=True)


def _with_lane(warehouse: Warehouse, lane: Lane) -> Warehouse:
    lanes = {**warehouse.lanes, lane.id: lane}
    return Warehouse(nodes=warehouse.nodes, lanes=lanes, name=warehouse.name)


def _stations_connected(warehouse: Warehouse) -> bool:
    """Every station can reach every other one along the lanes' directions."""
    stations = {n.id for n in warehouse.nodes.values() if n.is_station}
    for component in nx.strongly_connected_components(warehouse.drive_graph):
        if stations <= component:
            return True
    return False
