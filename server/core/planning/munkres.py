"""Rectangular Munkres (paper section V-A): the assignment of least total distance.

scipy's `linear_sum_assignment` solves the rectangular problem directly (each row or each column
is matched, whichever are fewer). It refuses infinite entries that leave no feasible matching,
so unreachable pairs get a finite cost larger than any feasible assignment could total; such
pairs are dropped from the answer afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment

from server.core.planning.problem import AssignmentProblem, CostTable, decision


def optimal_pairs(costs: npt.NDArray[np.float64]) -> list[tuple[int, int]]:
    """Least-total (row, column) pairs of a vehicles x missions matrix; `inf` means never.

    Pairs whose cost is infinite are left out, so a vehicle that can reach no mission gets none.
    """
    finite = np.isfinite(costs)
    if not finite.any():
        return []
    rows, cols = linear_sum_assignment(with_ceiling(costs))
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True) if finite[i, j]]


def with_ceiling(costs: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Replace `inf` by a cost above any feasible assignment's total, so solvers stay finite.

    Any assignment with fewer unreachable pairs is then cheaper, whatever its distances.
    """
    finite = np.isfinite(costs)
    largest = float(costs[finite].max()) if finite.any() else 0.0
    ceiling = (largest + 1.0) * (min(costs.shape) + 1)
    return np.where(finite, costs, ceiling)


@dataclass
class MunkresPlanner:
    """Minimises the summed distance over all vehicles; returns the idle vehicles' pairs."""

    name: str = field(default="munkres", init=False)

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        """Optimal pairs for idle and busy vehicles alike, then X_t (idle ones only)."""
        if not problem.idle_vehicles or not problem.missions:
            return {}
        table = CostTable(problem)
        costs = table.matrix(problem.vehicles, problem.missions)
        return decision(problem, optimal_pairs(costs), costs)
