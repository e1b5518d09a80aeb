"""Time per assignment decision for each strategy, on grid warehouses of growing size.

Run `python -m bench.planning`; prints JSON. Each case is a square grid of intersections
(2 m apart) with loading stations as leaves on its west side, trucks as leaves on its east side
and vehicles on random intersections, all idle. Shortest distances and paths are computed
beforehand, so the times are the planners' own. Alongside the times it reports each decision's
summed distance and summed pairwise route overlap (metres). Beside the registry's strategies
with their defaults (munkres_sa keeps the Munkres answer below 16 vehicles), `munkres_sa_always`
anneals every problem with the default T, alpha and weight, and `munkres_sa_paper` is the paper
preset (T = 5800, which in metres accepts almost every neighbour).
"""

from __future__ import annotations

import json
import math
import random
import statistics
import time
from collections.abc import Sequence
from typing import Any

import networkx as nx

from server.core.planning import (
    PLANNER_NAMES,
    AssignmentProblem,
    MissionSlot,
    VehicleSlot,
    make_planner,
    preset,
)
from server.core.planning.overlap import LaneLoad, RouteBook
from server.core.planning.problem import CostTable

CASES = ((4, 12), (16, 48), (64, 200))
VARIANTS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    *((name, name, {}) for name in PLANNER_NAMES),
    ("munkres_sa_always", "munkres_sa", {"min_vehicles": 0}),
    ("munkres_sa_paper", *preset("paper")),
)
REPEATS = 5
SPACING_M = 2.0


def grid_problem(vehicles: int, missions: int, seed: int = 0) -> AssignmentProblem:
    """An all-idle problem on a grid big enough for `vehicles` to stand on distinct nodes."""
    rng = random.Random(seed)
    side = max(4, math.ceil(math.sqrt(4 * vehicles)))
    g = nx.grid_2d_graph(side, side)
    graph = nx.Graph()
    for (ax, ay), (bx, by) in g.edges:
        graph.add_edge(f"x{ax}y{ay}", f"x{bx}y{by}", length=SPACING_M)
    loads = [f"load{k}" for k in range(side // 2)]
    trucks = [f"truck{k}" for k in range(max(1, side // 4))]
    for k, name in enumerate(loads):
        graph.add_edge(name, f"x0y{(2 * k) % side}", length=1.0)
    for k, name in enumerate(trucks):
        graph.add_edge(name, f"x{side - 1}y{(4 * k) % side}", length=1.0)
    starts = rng.sample([f"x{x}y{y}" for x in range(side) for y in range(side)], vehicles)
    jobs = [MissionSlot(f"m{k}", rng.choice(loads), rng.choice(trucks)) for k in range(missions)]
    distances, paths = _shortest(graph, set(starts) | set(loads))
    return AssignmentProblem(
        vehicles=tuple(VehicleSlot(f"v{k}", s, True) for k, s in enumerate(starts)),
        missions=tuple(jobs),
        distance=lambda u, v: (
            distances[u].get(v, math.inf) if u in distances else _adjacent(graph, u, v)
        ),
        path=lambda u, v: paths[u].get(v, ()),
    )


def _shortest(
    graph: nx.Graph, sources: set[str]
) -> tuple[dict[str, dict[str, float]], dict[str, dict[str, Sequence[str]]]]:
    distances: dict[str, dict[str, float]] = {}
    paths: dict[str, dict[str, Sequence[str]]] = {}
    for source in sources:
        distances[source], paths[source] = nx.single_source_dijkstra(graph, source, weight="length")
    return distances, paths


def _adjacent(graph: nx.Graph, u: str, v: str) -> float:
    """Lane length between neighbours, which is all the overlap measure asks of non-sources."""
    data = graph.get_edge_data(u, v)
    return float(data["length"]) if data else math.inf


def time_planner(
    name: str, params: dict[str, Any], problem: AssignmentProblem
) -> dict[str, float | int]:
    """Median and best wall time of one decision by a fresh planner, and what it decided."""
    times: list[float] = []
    assignment: dict[str, str] = {}
    for _ in range(REPEATS):
        planner = make_planner(name, seed=0, **params)
        begin = time.perf_counter()
        assignment = planner.assign(problem)
        times.append((time.perf_counter() - begin) * 1000.0)
    distance, overlap = _quality(problem, assignment)
    return {
        "median_ms": round(statistics.median(times), 3),
        "best_ms": round(min(times), 3),
        "pairs": len(assignment),
        "distance_m": round(distance, 3),
        "overlap_m": round(overlap, 3),
    }


def _quality(problem: AssignmentProblem, assignment: dict[str, str]) -> tuple[float, float]:
    """Summed mission distance and summed pairwise route overlap of a decision."""
    table = CostTable(problem)
    book = RouteBook(table)
    vehicles = {v.id: v for v in problem.vehicles}
    missions = {m.id: m for m in problem.missions}
    load = LaneLoad()
    distance = 0.0
    for vid, mid in assignment.items():
        distance += table.cost(vehicles[vid], missions[mid])
        load.add(book.route(vehicles[vid], missions[mid]))
    return distance, load.cost


def main() -> None:
    """Print one JSON document: per case, per strategy timings."""
    results = []
    for vehicles, missions in CASES:
        problem = grid_problem(vehicles, missions)
        results.append(
            {
                "vehicles": vehicles,
                "missions": missions,
                "planners": {
                    label: time_planner(name, params, problem) for label, name, params in VARIANTS
                },
            }
        )
    print(json.dumps({"benchmark": "planning", "repeats": REPEATS, "cases": results}, indent=2))


if __name__ == "__main__":
    main()
