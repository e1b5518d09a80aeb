"""Least-total linear assignment over a cost matrix in which `inf` means never.

scipy's `linear_sum_assignment` solves the rectangular problem directly (each row or each column
is matched, whichever are fewer). It refuses infinite entries that leave no feasible matching,
so unreachable pairs get a finite cost larger than any feasible assignment could total; such
pairs are dropped from the answer afterwards.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment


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
