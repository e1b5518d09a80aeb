"""Problem builders shared by the planning tests: cost tables and small lane graphs."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import networkx as nx
import pytest

from server.core.planning import AssignmentProblem, MissionSlot, VehicleSlot

TableProblem = Callable[..., AssignmentProblem]
GraphProblem = Callable[..., AssignmentProblem]


def table_problem(
    costs: Mapping[str, Sequence[float]],
    missions: Sequence[str] | None = None,
    busy: frozenset[str] = frozenset(),
) -> AssignmentProblem:
    """A problem whose pair costs are exactly `costs[vehicle][mission index]`.

    Each vehicle starts at its own node and each mission has its own loading and truck nodes,
    with the truck at zero distance, so no two routes share a lane: overlap is always zero.
    Distances are symmetric, as on the undirected lane graph.
    """
    width = len(next(iter(costs.values()), []))
    names = list(missions) if missions is not None else [f"m{j + 1}" for j in range(width)]
    column = {f"load:{m}": j for j, m in enumerate(names)}

    def distance(u: str, v: str) -> float:
        u, v = sorted((u, v))
        if u == v or (u.startswith("load:") and v == "truck:" + u[5:]):
            return 0.0
        if v.startswith("start:") and u in column:
            return float(costs[v[6:]][column[u]])
        return math.inf

    return AssignmentProblem(
        vehicles=tuple(VehicleSlot(v, f"start:{v}", v not in busy) for v in costs),
        missions=tuple(MissionSlot(m, f"load:{m}", f"truck:{m}") for m in names),
        distance=distance,
        path=lambda u, v: [u, v],
    )


def graph_problem(
    graph: nx.Graph,
    vehicles: Sequence[VehicleSlot],
    missions: Sequence[MissionSlot],
) -> AssignmentProblem:
    """A problem over a weighted networkx graph (edge attribute `length`)."""

    def distance(u: str, v: str) -> float:
        try:
            return float(nx.shortest_path_length(graph, u, v, weight="length"))
        except nx.NetworkXNoPath:
            return math.inf

    def path(u: str, v: str) -> list[str]:
        try:
            return list(nx.shortest_path(graph, u, v, weight="length"))
        except nx.NetworkXNoPath:
            return []

    return AssignmentProblem(tuple(vehicles), tuple(missions), distance, path)


def total_cost(problem: AssignmentProblem, assignment: Mapping[str, str]) -> float:
    """Summed c(v, m) of an assignment."""
    vehicles = {v.id: v for v in problem.vehicles}
    missions = {m.id: m for m in problem.missions}
    total = 0.0
    for vid, mid in assignment.items():
        v, m = vehicles[vid], missions[mid]
        total += problem.distance(v.start, m.loading_station)
        total += problem.distance(m.loading_station, m.truck)
    return total


@pytest.fixture(scope="session")
def make_table_problem() -> TableProblem:
    return table_problem


@pytest.fixture(scope="session")
def make_graph_problem() -> GraphProblem:
    return graph_problem


@pytest.fixture(scope="session")
def cost_of() -> Callable[[AssignmentProblem, Mapping[str, str]], float]:
    return total_cost


# The paper's worked example (section V-B): vehicles b, r, g, y; missions m1..m5.
PAPER_C0 = {
    "b": [7806, 7663, 7663, 5796, 5796],
    "r": [7805, 7662, 7662, 5795, 5795],
    "g": [7407, 5825, 5825, 5797, 5797],
    "y": [7410, 5827, 5827, 5800, 5800],
}


@pytest.fixture(scope="session")
def paper_problem() -> AssignmentProblem:
    return table_problem(PAPER_C0)
