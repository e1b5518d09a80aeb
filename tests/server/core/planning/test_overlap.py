"""Route overlap bookkeeping: lanes are undirected, counted once per route, costed pairwise."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.core.planning import AssignmentProblem, MissionSlot, VehicleSlot
from server.core.planning.overlap import LaneLoad, Route, RouteBook, lanes_of, overlap_length
from server.core.planning.problem import CostTable

NODES = "abcde"
RANK = {n: i + 1.0 for i, n in enumerate(NODES)}


def _route(path: list[str]) -> Route:
    return tuple((lane, RANK[lane[0]] + RANK[lane[1]]) for lane in sorted(lanes_of(path)))


def _pairwise(routes: list[Route]) -> float:
    return sum(
        overlap_length(a, b) for i, a in enumerate(routes) for j, b in enumerate(routes) if i != j
    )


def test_lanes_are_undirected_and_a_lane_driven_twice_counts_once():
    assert lanes_of(["a", "b", "a", "c"]) == {("a", "b"), ("a", "c")}


def test_standing_still_uses_no_lane():
    assert lanes_of(["a", "a"]) == set()
    assert lanes_of(["a"]) == set()


def test_route_runs_via_the_loading_station_with_its_access_lane_once():
    # The loading station L is a leaf: the route enters and leaves it by the lane h-L.
    paths = {("s", "L"): ["s", "h", "L"], ("L", "T"): ["L", "h", "T"]}
    lengths = {("h", "s"): 2.0, ("L", "h"): 1.0, ("T", "h"): 3.0, ("L", "s"): 3.0, ("L", "T"): 4.0}
    problem = AssignmentProblem(
        vehicles=(VehicleSlot("v", "s", True),),
        missions=(MissionSlot("m", "L", "T"),),
        distance=lambda u, v: lengths[(min(u, v), max(u, v))],
        path=lambda u, v: paths[(u, v)],
    )
    book = RouteBook(CostTable(problem))
    route = book.route(problem.vehicles[0], problem.missions[0])
    assert len(route) == 3
    assert dict(route) == {("L", "h"): 1.0, ("T", "h"): 3.0, ("h", "s"): 2.0}


@settings(max_examples=100, deadline=None)
@given(st.lists(st.lists(st.sampled_from(NODES), max_size=6), max_size=5), st.data())
def test_lane_load_cost_is_every_routes_overlap_with_every_other(paths, data):
    routes = [_route(p) for p in paths]
    load = LaneLoad()
    for route in routes:
        load.add(route)
    assert abs(load.cost - _pairwise(routes)) < 1e-9
    if routes:
        gone = data.draw(st.integers(min_value=0, max_value=len(routes) - 1))
        load.remove(routes[gone])
        assert abs(load.cost - _pairwise(routes[:gone] + routes[gone + 1 :])) < 1e-9


def test_unreachable_pair_has_an_empty_route_and_its_path_is_never_asked():
    def path(u: str, v: str) -> list[str]:
        raise AssertionError(f"path({u}, {v}) asked for an unreachable pair")

    problem = AssignmentProblem(
        vehicles=(VehicleSlot("v", "s", True),),
        missions=(MissionSlot("m", "L", "T"),),
        distance=lambda u, v: math.inf,
        path=path,
    )
    assert RouteBook(CostTable(problem)).route(problem.vehicles[0], problem.missions[0]) == ()


def test_path_over_a_lane_the_distance_calls_unreachable_is_a_clear_error():
    problem = AssignmentProblem(
        vehicles=(VehicleSlot("v", "s", True),),
        missions=(MissionSlot("m", "L", "T"),),
        distance=lambda u, v: math.inf if {u, v} == {"x", "L"} else 1.0,
        path=lambda u, v: [u, "x", v],
    )
    with pytest.raises(ValueError, match="lane L-x"):
        RouteBook(CostTable(problem)).route(problem.vehicles[0], problem.missions[0])
