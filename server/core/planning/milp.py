"""The exact optimum of the annealing objective, as a yardstick for the planners.

Annealing minimises distance + w * overlap, where overlap = sum over lanes of
length * n * (n - 1) for the n chosen routes on the lane. As a mixed-integer program
(scipy.optimize.milp, HiGHS): x[v, m] = 1 if vehicle v takes mission m, each vehicle and each
mission at most once, as many pairs as Munkres makes (annealing keeps that count). The lane
count n = sum of x over the candidate routes using the lane is integer, and n * (n - 1) is
convex, so it equals max over k of its secants 2 k n - k (k + 1) (k = 0 .. pairs - 1) at every
integer n: a variable z per lane above all secants, weighted by length, is exact at the optimum.

Small problems only (the paper's four vehicles and a dozen missions solve in milliseconds);
`time_limit_s` caps larger ones, and `Optimum.proven` says whether the answer is proven.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import lil_matrix

from server.core.planning.lap import optimal_pairs
from server.core.planning.overlap import LaneKey, LaneLoad, RouteBook
from server.core.planning.problem import AssignmentProblem, CostTable


@dataclass(frozen=True)
class Optimum:
    """Best pairs found (vehicle index, mission index), their objective, and if proven best."""

    pairs: tuple[tuple[int, int], ...]
    objective: float
    proven: bool


def objective(
    problem: AssignmentProblem, pairs: list[tuple[int, int]], overlap_weight: float
) -> float:
    """Distance + overlap_weight * overlap of index pairs, as annealing counts it."""
    table = CostTable(problem)
    book = RouteBook(table)
    load = LaneLoad()
    distance = 0.0
    for i, j in pairs:
        vehicle, mission = problem.vehicles[i], problem.missions[j]
        distance += table.cost(vehicle, mission)
        load.add(book.route(vehicle, mission))
    return distance + overlap_weight * load.cost


def optimum(
    problem: AssignmentProblem, overlap_weight: float, time_limit_s: float = 10.0
) -> Optimum:
    """Least distance + overlap_weight * overlap over all vehicles (idle and busy)."""
    table = CostTable(problem)
    costs = table.matrix(problem.vehicles, problem.missions)
    count = len(optimal_pairs(costs))
    pairs = [(int(i), int(j)) for i, j in zip(*np.nonzero(np.isfinite(costs)), strict=True)]
    if count == 0:
        return Optimum((), 0.0, True)
    book = RouteBook(table)
    lanes: dict[LaneKey, list[int]] = {}
    length: dict[LaneKey, float] = {}
    for k, (i, j) in enumerate(pairs):
        for lane, metres in book.route(problem.vehicles[i], problem.missions[j]):
            lanes.setdefault(lane, []).append(k)
            length[lane] = metres
    shared = [lane for lane, users in lanes.items() if len(users) >= 2]
    n_x, n_z = len(pairs), len(shared)
    c = np.concatenate(
        [[costs[i, j] for i, j in pairs], [overlap_weight * length[lane] for lane in shared]]
    )
    rows = _assignment_rows(pairs, count) + _secant_rows(lanes, shared, n_x, count)
    a = lil_matrix((len(rows), n_x + n_z))
    lower, upper = [], []
    for r, (coefficients, lo, hi) in enumerate(rows):
        for col, value in coefficients.items():
            a[r, col] = value
        lower.append(lo)
        upper.append(hi)
    integrality = np.concatenate([np.ones(n_x), np.zeros(n_z)])
    bounds = Bounds(np.zeros(n_x + n_z), np.concatenate([np.ones(n_x), np.full(n_z, np.inf)]))
    result = milp(
        c,
        constraints=LinearConstraint(a.tocsr(), lower, upper),
        integrality=integrality,
        bounds=bounds,
        options={"time_limit": time_limit_s},
    )
    if result.x is None:
        raise RuntimeError(f"milp found no assignment: {result.message}")
    chosen = tuple(pairs[k] for k in range(n_x) if result.x[k] > 0.5)
    return Optimum(chosen, objective(problem, list(chosen), overlap_weight), result.status == 0)


_Row = tuple[dict[int, float], float, float]


def _assignment_rows(pairs: list[tuple[int, int]], count: int) -> list[_Row]:
    """Each vehicle and each mission at most once; exactly as many pairs as Munkres makes."""
    by_vehicle: dict[int, dict[int, float]] = {}
    by_mission: dict[int, dict[int, float]] = {}
    for k, (i, j) in enumerate(pairs):
        by_vehicle.setdefault(i, {})[k] = 1.0
        by_mission.setdefault(j, {})[k] = 1.0
    rows: list[_Row] = [(r, -math.inf, 1.0) for r in (*by_vehicle.values(), *by_mission.values())]
    rows.append(({k: 1.0 for k in range(len(pairs))}, float(count), float(count)))
    return rows


def _secant_rows(
    lanes: dict[LaneKey, list[int]], shared: list[LaneKey], n_x: int, count: int
) -> list[_Row]:
    """z_lane >= 2 k n_lane - k (k + 1) for k = 1 .. count - 1 (k = 0 is z >= 0)."""
    rows: list[_Row] = []
    for z, lane in enumerate(shared):
        for k in range(1, count):
            coefficients = {x: -2.0 * k for x in lanes[lane]}
            coefficients[n_x + z] = 1.0
            rows.append((coefficients, -float(k * (k + 1)), math.inf))
    return rows
