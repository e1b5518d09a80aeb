"""Routing proposes candidates shortest first; the lazy and the whole list agree."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from server.core.routing import Router
from warehouse.synthetic import GridSpec, grid_warehouse

WAREHOUSE = grid_warehouse(GridSpec(columns=5, rows=4, drop_fraction=0.2, seed=7))
ROUTER = Router(WAREHOUSE)
NODES = sorted(WAREHOUSE.nodes)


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
