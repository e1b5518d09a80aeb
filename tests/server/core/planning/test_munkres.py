"""Munkres: least total distance, rectangular both ways, only idle vehicles decided."""

from __future__ import annotations

import math

import numpy as np

from server.core.planning import MunkresPlanner
from server.core.planning.lap import optimal_pairs


def test_paper_example_is_solved_optimally_at_23243(paper_problem, cost_of):
    assignment = MunkresPlanner().assign(paper_problem)
    assert cost_of(paper_problem, assignment) == 23243
    assert {assignment["b"], assignment["r"]} == {"m4", "m5"}
    assert {assignment["g"], assignment["y"]} == {"m2", "m3"}


def test_mapping_printed_in_paper_is_not_optimal_for_its_matrix(paper_problem, cost_of):
    # The paper prints Munkres' output as b-m3, r-m4, g-m1, y-m2, which costs 26692 under the
    # C0 it prints; the optimum is 23243. We reproduce the optimum, not the printed mapping.
    printed = {"b": "m3", "r": "m4", "g": "m1", "y": "m2"}
    assert cost_of(paper_problem, printed) == 26692
    assert cost_of(paper_problem, MunkresPlanner().assign(paper_problem)) < 26692


def test_more_vehicles_than_missions_gives_each_mission_its_cheapest_fit(make_table_problem):
    problem = make_table_problem({"a": [5, 9], "b": [1, 8], "c": [7, 2]})
    assert MunkresPlanner().assign(problem) == {"b": "m1", "c": "m2"}


def test_more_missions_than_vehicles_gives_each_vehicle_one(make_table_problem):
    problem = make_table_problem({"a": [5, 1, 9, 4], "b": [1, 2, 8, 7]})
    assert MunkresPlanner().assign(problem) == {"a": "m2", "b": "m1"}


def test_empty_problems_assign_nothing(make_table_problem):
    assert MunkresPlanner().assign(make_table_problem({})) == {}
    assert MunkresPlanner().assign(make_table_problem({"a": []})) == {}


def test_vehicle_that_reaches_no_mission_gets_none_and_nothing_raises(make_table_problem):
    problem = make_table_problem({"a": [math.inf, math.inf], "b": [3, 4]})
    assert MunkresPlanner().assign(problem) == {"b": "m1"}


def test_unreachable_pair_is_never_assigned_even_when_it_would_cover_more(make_table_problem):
    problem = make_table_problem({"a": [1, math.inf], "b": [math.inf, math.inf]})
    assert MunkresPlanner().assign(problem) == {"a": "m1"}


def test_busy_vehicle_keeps_the_mission_it_is_best_placed_for(make_table_problem):
    problem = make_table_problem({"busy": [1, 50], "idle": [2, 3]}, busy=frozenset({"busy"}))
    assert MunkresPlanner().assign(problem) == {"idle": "m2"}


def test_no_idle_vehicle_means_no_decision(make_table_problem):
    problem = make_table_problem({"a": [1, 2]}, busy=frozenset({"a"}))
    assert MunkresPlanner().assign(problem) == {}


def test_optimal_pairs_prefers_more_reachable_pairs_over_shorter_distance():
    costs = np.array([[1.0, 1000.0], [2.0, math.inf]])
    assert sorted(optimal_pairs(costs)) == [(0, 1), (1, 0)]
