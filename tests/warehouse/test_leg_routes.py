"""Leg routes: the very routes networkx's bidirectional Dijkstra picks, ties included, also
after lanes are made one-way and only some legs are searched again."""

from __future__ import annotations

from collections import Counter
from dataclasses import replace
from pathlib import Path

import networkx as nx
import pytest
from hypothesis import given
from hypothesis import strategies as st

from warehouse.leg_routes import Leg, LegRoutes, _adjacency, shortest_route
from warehouse.mapfile import load_map
from warehouse.model import Lane, Warehouse
from warehouse.oneway import LaneLayout, mission_legs

MAPS = Path(__file__).resolve().parents[2] / "maps"

edges = st.lists(
    st.tuples(st.integers(0, 7), st.integers(0, 7), st.integers(1, 3)), min_size=1, max_size=30
)


@given(edges, st.integers(0, 7), st.integers(0, 7))
def test_the_route_is_the_one_networkx_finds_among_equal_lengths(
    weighted: list[tuple[int, int, int]], source: int, target: int
) -> None:
    graph = nx.DiGraph()
    graph.add_nodes_from(str(n) for n in range(8))
    for u, v, weight in weighted:
        if u != v:
            graph.add_edge(str(u), str(v), weight=float(weight))
    succ, pred = _adjacency(graph.succ), _adjacency(graph.pred)
    try:
        expected = nx.bidirectional_dijkstra(graph, str(source), str(target))[1]
    except nx.NetworkXNoPath:
        with pytest.raises(nx.NetworkXNoPath):
            shortest_route(succ, pred, str(source), str(target))
        return
    assert list(shortest_route(succ, pred, str(source), str(target)).nodes) == expected


def _networkx_traffic(warehouse: Warehouse, legs: list[Leg]) -> Counter[tuple[str, str]]:
    """The traffic as counted before leg routes: every leg searched by networkx."""
    counts: Counter[tuple[str, str]] = Counter()
    graph = warehouse.drive_graph
    for source, target in legs:
        path = nx.shortest_path(graph, source, target, weight="weight")
        for u, v in zip(path, path[1:], strict=False):
            counts[(graph.edges[u, v]["lane"], u)] += 1
    return counts


def _one_way(lane: Lane, reverse: bool) -> Lane:
    if reverse:
        return replace(lane, a=lane.b, b=lane.a, geometry=lane.geometry[::-1], oneway=True)
    return replace(lane, oneway=True)


@pytest.mark.parametrize("name", ["narrow", "large"])
def test_updated_traffic_is_what_searching_every_leg_again_counts(name: str) -> None:
    warehouse = load_map(MAPS / f"{name}.mif", LaneLayout.TWO_WAY).warehouse
    legs = mission_legs(warehouse)
    routes = LegRoutes(warehouse, legs)
    changed = 0
    for number, lane in enumerate(warehouse.lanes.values()):
        if any(warehouse.nodes[end].is_station for end in (lane.a, lane.b)):
            continue
        lanes = {**warehouse.lanes, lane.id: _one_way(lane, reverse=number % 2 == 1)}
        trial = Warehouse(nodes=warehouse.nodes, lanes=lanes, name=warehouse.name)
        if not all(nx.has_path(trial.drive_graph, *leg) for leg in legs):
            continue
        routes.update(trial, lane)
        warehouse, changed = trial, changed + 1
        assert routes.traffic == _networkx_traffic(warehouse, legs), lane.id
    assert changed >= 5
