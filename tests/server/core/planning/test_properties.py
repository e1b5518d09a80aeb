"""Properties on random rectangular problems: Munkres is optimal, the others are valid."""

from __future__ import annotations

import math
from itertools import permutations

import networkx as nx
from hypothesis import given, settings
from hypothesis import strategies as st

from server.core.planning import (
    PLANNER_NAMES,
    GreedyPlanner,
    MissionSlot,
    MunkresPlanner,
    VehicleSlot,
    make_planner,
)
from server.core.planning.overlap import LaneLoad, RouteBook
from server.core.planning.problem import CostTable

COST = st.integers(min_value=0, max_value=100)
COST_OR_UNREACHABLE = st.one_of(COST, COST, COST, st.just(math.inf))


@st.composite
def matrices(draw, cell=COST, max_side=4):
    rows = draw(st.integers(min_value=0, max_value=max_side))
    cols = draw(st.integers(min_value=0, max_value=max_side))
    return {f"v{i}": draw(st.lists(cell, min_size=cols, max_size=cols)) for i in range(rows)}


def _brute_force(costs):
    """(most reachable pairs, least total among those) over all maximal matchings."""
    rows = list(costs.values())
    n_v, n_m = len(rows), len(rows[0]) if rows else 0
    best = (0, 0.0)
    if n_v <= n_m:
        matchings = (list(enumerate(p)) for p in permutations(range(n_m), n_v))
    else:
        matchings = ([(i, j) for j, i in enumerate(p)] for p in permutations(range(n_v), n_m))
    first = True
    for pairs in matchings:
        picked = [rows[i][j] for i, j in pairs if math.isfinite(rows[i][j])]
        key = (-len(picked), sum(picked))
        if first or key < best:
            best, first = key, False
    return -best[0], best[1]


@settings(max_examples=150, deadline=None)
@given(matrices(cell=COST_OR_UNREACHABLE))
def test_munkres_matches_brute_force_on_small_problems(make_table_problem, cost_of, costs):
    problem = make_table_problem(costs)
    assignment = MunkresPlanner().assign(problem)
    assert (len(assignment), cost_of(problem, assignment)) == _brute_force(costs)


@settings(max_examples=100, deadline=None)
@given(matrices(max_side=6))
def test_munkres_total_is_never_above_greedy(make_table_problem, cost_of, costs):
    problem = make_table_problem(costs)
    munkres = MunkresPlanner().assign(problem)
    greedy = GreedyPlanner().assign(problem)
    assert len(munkres) == len(greedy)
    assert cost_of(problem, munkres) <= cost_of(problem, greedy)


@settings(max_examples=100, deadline=None)
@given(matrices(max_side=6), st.integers(min_value=0, max_value=2**32))
def test_annealing_without_overlap_is_never_worse_than_munkres(
    make_table_problem, cost_of, costs, seed
):
    problem = make_table_problem(costs)
    annealed = make_planner("munkres_sa", seed=seed, moves_per_step=10, min_vehicles=0).assign(
        problem
    )
    munkres = MunkresPlanner().assign(problem)
    assert len(annealed) == len(munkres)
    assert cost_of(problem, annealed) == cost_of(problem, munkres)


@settings(max_examples=100, deadline=None)
@given(
    matrices(cell=COST_OR_UNREACHABLE, max_side=5),
    st.sets(st.sampled_from([f"v{i}" for i in range(5)])),
    st.sampled_from(PLANNER_NAMES),
)
def test_every_planner_gives_distinct_reachable_missions_to_idle_vehicles_only(
    make_table_problem, costs, busy, name
):
    problem = make_table_problem(costs, busy=frozenset(busy))
    assignment = make_planner(name).assign(problem)
    assert set(assignment) <= {v.id for v in problem.idle_vehicles}
    assert len(set(assignment.values())) == len(assignment)
    for vehicle, mission in assignment.items():
        assert math.isfinite(costs[vehicle][int(mission[1:]) - 1])


@st.composite
def graph_problems(draw):
    """Connected random lane graphs (a chain plus extra lanes) with vehicles and missions."""
    n = draw(st.integers(min_value=2, max_value=7))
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
        for k in range(draw(st.integers(min_value=1, max_value=4)))
    ]
    missions = [
        MissionSlot(f"m{k}", draw(node), draw(node))
        for k in range(draw(st.integers(min_value=1, max_value=5)))
    ]
    return g, vehicles, missions


def _distance_plus_overlap(problem, assignment):
    table = CostTable(problem)
    book = RouteBook(table)
    vehicles = {v.id: v for v in problem.vehicles}
    missions = {m.id: m for m in problem.missions}
    load = LaneLoad()
    distance = 0.0
    for vid, mid in assignment.items():
        load.add(book.route(vehicles[vid], missions[mid]))
        distance += table.cost(vehicles[vid], missions[mid])
    return distance + load.cost


@settings(max_examples=60, deadline=None)
@given(graph_problems(), st.integers(min_value=0, max_value=1000))
def test_annealing_never_ends_worse_than_its_munkres_start(make_graph_problem, case, seed):
    g, vehicles, missions = case
    all_idle = [VehicleSlot(v.id, v.start, True) for v in vehicles]
    problem = make_graph_problem(g, all_idle, missions)
    planner = make_planner(
        "munkres_sa", seed=seed, T=50.0, moves_per_step=10, overlap_weight=1.0, min_vehicles=0
    )
    annealed = planner.assign(problem)
    munkres = MunkresPlanner().assign(problem)
    assert _distance_plus_overlap(problem, annealed) <= _distance_plus_overlap(problem, munkres)


@settings(max_examples=60, deadline=None)
@given(graph_problems(), st.sampled_from(PLANNER_NAMES))
def test_every_planner_is_deterministic_and_decides_for_idle_vehicles_only(
    make_graph_problem, case, name
):
    g, vehicles, missions = case
    problem = make_graph_problem(g, vehicles, missions)
    first = make_planner(name, seed=11).assign(problem)
    assert make_planner(name, seed=11).assign(problem) == first
    assert set(first) <= {v.id for v in problem.idle_vehicles}
    assert len(set(first.values())) == len(first)
