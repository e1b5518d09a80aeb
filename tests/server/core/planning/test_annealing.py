"""Munkres + simulated annealing: never worse than Munkres without overlap, less overlap with."""

from __future__ import annotations

import random

import networkx as nx
import pytest

from server.core.planning import MissionSlot, MunkresPlanner, MunkresSAPlanner, VehicleSlot
from server.core.planning.annealing import _NONE, _Annealing
from server.core.planning.overlap import RouteBook, overlap_length
from server.core.planning.problem import CostTable


def test_paper_example_without_overlap_stays_at_the_optimum(paper_problem, cost_of):
    for seed in range(10):
        assignment = MunkresSAPlanner(seed=seed, min_vehicles=0).assign(paper_problem)
        assert cost_of(paper_problem, assignment) == 23243
        assert set(assignment) == {"b", "r", "g", "y"}


def test_hot_long_search_without_overlap_still_returns_the_best_seen(paper_problem, cost_of):
    planner = MunkresSAPlanner(
        seed=3, T=1e9, alpha=0.99, I_max=50, moves_per_step=20, min_vehicles=0
    )
    assert cost_of(paper_problem, planner.assign(paper_problem)) == 23243


def _corridor_case(make_graph_problem):
    # Both vehicles wait at hub h. m1 and m2 are reached through one 8 m corridor h-y (11 m
    # each); m3 has its own lane from the hub (12.5 m). Munkres takes m1 and m2, so both
    # routes share the corridor; with overlap counted, one vehicle should take m3 instead.
    g = nx.Graph()
    for u, v, length in [
        ("a", "h", 1),
        ("b", "h", 1),
        ("h", "y", 8),
        ("y", "L1", 1),
        ("y", "L2", 1),
        ("L1", "T1", 1),
        ("L2", "T2", 1),
        ("h", "L3", 10.5),
        ("L3", "T3", 1),
    ]:
        g.add_edge(u, v, length=length)
    vehicles = [VehicleSlot("A", "a", True), VehicleSlot("B", "b", True)]
    missions = [MissionSlot("m1", "L1", "T1"), MissionSlot("m2", "L2", "T2")]
    missions.append(MissionSlot("m3", "L3", "T3"))
    return make_graph_problem(g, vehicles, missions)


def _shared_length(problem, assignment):
    book = RouteBook(CostTable(problem))
    vehicles = {v.id: v for v in problem.vehicles}
    missions = {m.id: m for m in problem.missions}
    routes = [book.route(vehicles[v], missions[m]) for v, m in assignment.items()]
    return overlap_length(routes[0], routes[1])


def test_annealing_trades_a_little_distance_for_no_shared_corridor(make_graph_problem):
    problem = _corridor_case(make_graph_problem)
    munkres = MunkresPlanner().assign(problem)
    assert sorted(munkres.values()) == ["m1", "m2"]
    assert _shared_length(problem, munkres) == 8
    annealed = MunkresSAPlanner(seed=0, min_vehicles=0).assign(problem)
    assert "m3" in annealed.values()
    assert _shared_length(problem, annealed) == 0


def test_fleets_smaller_than_min_vehicles_keep_the_munkres_answer(make_graph_problem):
    problem = _corridor_case(make_graph_problem)
    assert MunkresSAPlanner(seed=0, min_vehicles=3).assign(problem) == MunkresPlanner().assign(
        problem
    )


def test_same_seed_same_problem_same_answer(make_graph_problem):
    problem = _corridor_case(make_graph_problem)
    planner = MunkresSAPlanner(seed=7, T=100.0, min_vehicles=0)
    first = planner.assign(problem)
    assert planner.assign(problem) == first
    assert MunkresSAPlanner(seed=7, T=100.0, min_vehicles=0).assign(problem) == first


def test_only_idle_vehicles_get_missions(make_table_problem):
    problem = make_table_problem({"busy": [1, 50, 60], "idle": [2, 3, 4]}, busy=frozenset({"busy"}))
    assert MunkresSAPlanner().assign(problem) == {"idle": "m2"}


def test_single_vehicle_single_mission_has_no_neighbour_and_is_assigned(make_table_problem):
    assert MunkresSAPlanner().assign(make_table_problem({"a": [4]})) == {"a": "m1"}


def test_zero_iterations_return_munkres_with_the_same_station_charge(paper_problem):
    for queue_m in (0.0, 20.0):
        annealed = MunkresSAPlanner(I_max=0, station_queue_m=queue_m).assign(paper_problem)
        assert annealed == MunkresPlanner(station_queue_m=queue_m).assign(paper_problem)


@pytest.mark.parametrize(
    ("params", "word"),
    [
        ({"T": 0.0}, "T"),
        ({"T": float("inf")}, "T"),
        ({"alpha": 1.5}, "alpha"),
        ({"alpha": 0.0}, "alpha"),
        ({"I_max": -1}, "I_max"),
        ({"I_max": 2.5}, "I_max"),
        ({"seed": "x"}, "seed"),
        ({"moves_per_step": 0}, "moves_per_step"),
    ],
)
def test_out_of_range_parameters_are_rejected_by_name(params, word):
    with pytest.raises(ValueError, match=word):
        MunkresSAPlanner(**params)


def test_equally_good_answers_do_not_depend_on_the_seed(make_table_problem):
    # every full assignment costs 20: only the tie-break decides, never the random walk
    problem = make_table_problem({"a": [10, 10, 10], "b": [10, 10, 10]})
    answers = {
        tuple(sorted(MunkresSAPlanner(seed=seed, T=100.0, min_vehicles=0).assign(problem).items()))
        for seed in range(20)
    }
    assert answers == {(("a", "m1"), ("b", "m2"))}


@pytest.mark.parametrize("seed", range(5))
def test_kept_count_of_changed_vehicles_matches_a_fresh_count(make_table_problem, seed):
    # the tie-break's count is kept move by move; it must equal comparing with the start
    problem = make_table_problem({f"v{i}": [float(3 * i + j) for j in range(6)] for i in range(4)})
    table = CostTable(problem)
    costs = table.matrix(problem.vehicles, problem.missions)
    start = [(0, 2), (1, 0), (3, 5)]
    state = _Annealing(problem, RouteBook(table), costs, start, 0.3)
    rng = random.Random(seed)
    for _ in range(200):
        undo = state.propose(rng)
        if rng.random() < 0.3:
            undo()
        fresh = sum(a != b for a, b in zip(state.assigned, (2, 0, _NONE, 5), strict=True))
        assert state.tie_key() == (fresh, tuple(state.assigned))
