"""Routing proposes candidates shortest first; the lazy and the whole list agree."""

from __future__ import annotations

import itertools
from pathlib import Path

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.core.routing import Router
from warehouse.mapfile import load_map
from warehouse.oneway import LaneLayout
from warehouse.synthetic import GridSpec, grid_warehouse

WAREHOUSE = grid_warehouse(GridSpec(columns=5, rows=4, drop_fraction=0.2, seed=7))
ROUTER = Router(WAREHOUSE)
NODES = sorted(WAREHOUSE.nodes)
MAPS = Path(__file__).parents[3] / "maps"


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(NODES), st.sampled_from(NODES), st.sampled_from(NODES))
def test_each_candidate_yields_the_candidates_in_order(head, goal, dock):
    whole = Router(WAREHOUSE).candidates(head, goal, dock)
    assert list(ROUTER.each_candidate(head, goal, dock)) == whole
    assert len(whole) == len(set(whole)) <= ROUTER.k
    lengths = [ROUTER.warehouse.route_length(list(route)) for route in whole]
    assert lengths == sorted(lengths)


def test_the_first_candidate_needs_no_spur_search():
    router = Router(WAREHOUSE)
    head, goal, dock = NODES[0], NODES[-1], NODES[1]
    first = next(router.each_candidate(head, goal, dock))
    assert router._k_shortest.cache_info().currsize == 0
    assert first == router.candidates(head, goal, dock)[0]
    assert router._k_shortest.cache_info().currsize == 1
    assert list(itertools.islice(router.each_candidate(head, goal, dock), 1)) == [first]


@pytest.mark.parametrize("layout", list(LaneLayout))
@pytest.mark.parametrize("name", ["vmac2011", "narrow", "large", "grid"])
def test_the_distance_along_a_lane_is_that_of_the_whole_search(name, layout):
    # asked lane by lane, a router searches no farther than the lane: the same numbers
    warehouse = WAREHOUSE if name == "grid" else load_map(MAPS / f"{name}.mif", layout).warehouse
    graph = warehouse.drive_graph
    router = Router(warehouse)
    for u, v in sorted(graph.edges):
        assert router.distance(u, v) == nx.single_source_dijkstra_path_length(graph, u)[v]
    assert not router._lengths, "no lane needed a whole search"
