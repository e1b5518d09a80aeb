"""Steps from every cell to a goal, one breadth-first search per goal, run in scipy.

Why not `lanes.Routes`: its searches run in Python and keep every tree, which is fine for the
1,400 cells of warehouse_small but not for warehouse_large (38,586 cells, thousands of goals
open at once). Here each goal's table is one compiled breadth-first search over the reversed
moves (so one-way streets count), kept as float32 in a bounded cache.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache

import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

__all__ = ["DistanceTables"]


class DistanceTables:
    """`distance(cell, goal)`: the fewest moves from `cell` to `goal` (inf if none)."""

    def __init__(self, moves: Mapping[int, Sequence[int]], kept: int = 20_000) -> None:
        cells = sorted(moves)
        self.index = {c: i for i, c in enumerate(cells)}
        rows = [self.index[n] for c in cells for n in moves[c]]  # reversed: to -> from
        cols = [self.index[c] for c in cells for _ in moves[c]]
        self.moves = moves
        size = len(cells)
        self._reversed = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(size, size))
        self.table = lru_cache(maxsize=kept)(self._table)

    def _table(self, goal: int) -> npt.NDArray[np.float32]:
        found = shortest_path(
            self._reversed, directed=True, unweighted=True, indices=self.index[goal]
        )
        return np.asarray(found, dtype=np.float32)

    def distance(self, cell: int, goal: int) -> float:
        return float(self.table(goal)[self.index[cell]])

    def matrix(self, cells: Sequence[int], goals: Sequence[int]) -> npt.NDArray[np.float64]:
        """Distances from each of `cells` (rows) to each of `goals` (columns), by numpy."""
        rows = np.array([self.index[c] for c in cells], dtype=np.intp)
        out = np.empty((len(cells), len(goals)))
        for j, goal in enumerate(goals):
            out[:, j] = self.table(goal)[rows]
        return out

    def path(self, cell: int, goal: int) -> tuple[int, ...] | None:
        """A shortest way from `cell` to `goal`, both included (the first best move each time)."""
        table, index = self.table(goal), self.index
        if not np.isfinite(table[index[cell]]):
            return None
        path = [cell]
        while path[-1] != goal:
            here = table[index[path[-1]]]
            path.append(next(n for n in self.moves[path[-1]] if table[index[n]] == here - 1))
        return tuple(path)
