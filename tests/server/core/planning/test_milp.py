"""The MILP yardstick: exactly the least distance + w * overlap, never above annealing."""

from __future__ import annotations

import math
from itertools import permutations

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.core.planning import MissionSlot, MunkresSAPlanner, VehicleSlot
from server.core.planning.lap import optimal_pairs
from server.core.planning.milp import objective, optimum
from server.core.planning.problem import AssignmentProblem, CostTable


def _brute_force(problem: AssignmentProblem, weight: float) -> float:
    """Least objective over every way to make as many pairs as Munkres does."""
    costs = CostTable(problem).matrix(problem.vehicles, problem.missions)
    count = len(optimal_pairs(costs))
    n_v, n_m = costs.shape
    best = math.inf
    for vehicles in permutations(range(n_v), count):
        for missions in permutations(range(n_m), count):
            pairs = list(zip(vehicles, missions, strict=True))
            if all(math.isfinite(costs[i, j]) for i, j in pairs):
                best = min(best, objective(problem, pairs, weight))
    return best


@st.composite
def graph_problems(draw: st.DrawFn) -> tuple[nx.Graph, list[VehicleSlot], list[MissionSlot]]:
    """Connected lane graphs (a chain plus extra lanes) with up to 3 vehicles, 4 missions."""
    n = draw(st.integers(min_value=2, max_value=6))
    nodes = [f"n{k}" for k in range(n)]
    length = st.integers(min_value=1, max_value=9)
    g = nx.Graph()
    for a, b in zip(nodes, nodes[1:], strict=False):
        g.add_edge(a, b, length=draw(length))
    for a, b in draw(st.lists(st.tuples(st.sampled_from(nodes), st.sampled_from(nodes)))):
        if a != b:
            g.add_edge(a, b, length=draw(length))
    node = st.sampled_from(nodes)
    vehicles = [
        VehicleSlot(f"v{k}", draw(node), draw(st.booleans()))
        for k in range(draw(st.integers(min_value=1, max_value=3)))
    ]
    missions = [
        MissionSlot(f"m{k}", draw(node), draw(node))
        for k in range(draw(st.integers(min_value=1, max_value=4)))
    ]
    return g, vehicles, missions


@settings(max_examples=40, deadline=None)
@given(graph_problems(), st.sampled_from([0.0, 0.3, 1.0]))
def test_milp_matches_brute_force_and_annealing_never_beats_it(
    make_graph_problem, case, weight
) -> None:
    problem = make_graph_problem(*case)
    exact = optimum(problem, weight)
    assert exact.proven
    assert exact.objective == pytest.approx(_brute_force(problem, weight))
    annealed = MunkresSAPlanner(seed=0, overlap_weight=weight, min_vehicles=0).pairs(problem)
    assert objective(problem, annealed, weight) >= exact.objective - 1e-9


def test_milp_finds_the_detour_that_avoids_a_shared_corridor(make_graph_problem) -> None:
    g = nx.Graph()
    for u, v, length in [
        ("a", "h", 1), ("b", "h", 1), ("h", "y", 8), ("y", "L1", 1), ("y", "L2", 1),
        ("L1", "T1", 1), ("L2", "T2", 1), ("h", "L3", 10.5), ("L3", "T3", 1),
    ]:  # fmt: skip
        g.add_edge(u, v, length=length)
    vehicles = [VehicleSlot("A", "a", True), VehicleSlot("B", "b", True)]
    missions = [MissionSlot(f"m{k}", f"L{k}", f"T{k}") for k in (1, 2, 3)]
    exact = optimum(make_graph_problem(g, vehicles, missions), overlap_weight=1.0)
    assert 2 in {j for _, j in exact.pairs}  # m3, the lane of its own
    assert exact.objective == pytest.approx(11 + 12.5)
