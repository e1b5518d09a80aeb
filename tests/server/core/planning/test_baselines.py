"""Baselines: greedy, cyclic and most-requested on small hand-made problems."""

from __future__ import annotations

import math

import networkx as nx

from server.core.planning import (
    CyclicPlanner,
    GreedyPlanner,
    MissionSlot,
    MostRequestedPlanner,
    MunkresPlanner,
    VehicleSlot,
)


def _star(make_graph_problem, starts, missions, busy=()):
    """Vehicles and stations on spokes of a hub; `starts` maps vehicle -> (node, spoke length)."""
    g = nx.Graph()
    for node, length in [("L1", 1), ("L2", 1), ("L3", 1), ("T", 1)]:
        g.add_edge("hub", node, length=length)
    for node, length in starts.values():
        g.add_edge("hub", node, length=length)
    vehicles = [VehicleSlot(v, node, v not in busy) for v, (node, _) in starts.items()]
    slots = [MissionSlot(m, station, "T") for m, station in missions]
    return make_graph_problem(g, vehicles, slots)


def test_greedy_takes_cheapest_pair_first_even_when_that_costs_more_overall(
    make_table_problem, cost_of
):
    problem = make_table_problem({"a": [1, 2], "b": [2, 100]})
    greedy = GreedyPlanner().assign(problem)
    assert greedy == {"a": "m1", "b": "m2"}
    assert cost_of(problem, greedy) == 101
    assert cost_of(problem, MunkresPlanner().assign(problem)) == 4


def test_greedy_ignores_busy_vehicles_and_unreachable_pairs(make_table_problem):
    problem = make_table_problem(
        {"busy": [1, 1], "a": [math.inf, 5], "b": [math.inf, 3]}, busy=frozenset({"busy"})
    )
    assert GreedyPlanner().assign(problem) == {"b": "m2"}


def test_cyclic_serves_stations_round_robin_across_calls(make_graph_problem):
    starts = {"v1": ("p1", 1), "v2": ("p2", 1)}
    missions = [("m1", "L1"), ("m2", "L1"), ("m3", "L2"), ("m4", "L3")]
    planner = CyclicPlanner()
    assert planner.assign(_star(make_graph_problem, starts, missions)) == {"v1": "m1", "v2": "m3"}
    rest = [("m2", "L1"), ("m4", "L3")]
    one = {"v1": ("p1", 1)}
    assert planner.assign(_star(make_graph_problem, one, rest)) == {"v1": "m4"}
    assert planner.assign(_star(make_graph_problem, one, [("m2", "L1")])) == {"v1": "m2"}


def test_fresh_cyclic_planners_do_not_share_their_pointer(make_graph_problem):
    problem = _star(make_graph_problem, {"v1": ("p1", 1)}, [("m1", "L1"), ("m2", "L2")])
    first = CyclicPlanner()
    first.assign(problem)
    assert CyclicPlanner().assign(problem) == {"v1": "m1"}
    assert first.assign(problem) == {"v1": "m2"}


def test_cyclic_skips_a_station_the_vehicle_cannot_reach(make_table_problem):
    problem = make_table_problem({"a": [math.inf, 4]})
    assert CyclicPlanner().assign(problem) == {"a": "m2"}


def test_most_requested_station_goes_first_even_for_a_farther_vehicle(make_graph_problem):
    missions = [("m1", "L1"), ("m2", "L2"), ("m3", "L2")]
    problem = _star(make_graph_problem, {"v1": ("p1", 1)}, missions)
    assert MostRequestedPlanner().assign(problem) == {"v1": "m2"}


def test_most_requested_station_is_served_by_its_nearest_idle_vehicle(make_graph_problem):
    starts = {"far": ("p1", 9), "busy": ("p2", 0.5), "near": ("p3", 2)}
    missions = [("m1", "L1"), ("m2", "L2"), ("m3", "L2"), ("m4", "L2")]
    problem = _star(make_graph_problem, starts, missions, busy={"busy"})
    assert MostRequestedPlanner().assign(problem) == {"near": "m2", "far": "m3"}


def test_most_requested_skips_a_mission_no_idle_vehicle_can_reach(make_table_problem):
    problem = make_table_problem({"a": [math.inf, 6]})
    assert MostRequestedPlanner().assign(problem) == {"a": "m2"}


def test_baselines_on_empty_problems_assign_nothing(make_table_problem):
    for planner in (GreedyPlanner(), CyclicPlanner(), MostRequestedPlanner()):
        assert planner.assign(make_table_problem({})) == {}
        assert planner.assign(make_table_problem({"a": []})) == {}
