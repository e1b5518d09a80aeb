"""Munkres then simulated annealing against route overlap (paper section V-B).

Munkres minimises distance only, but vehicles on shared lanes wait for each other. Starting from
the Munkres assignment (its idle vehicles spread over the loading stations, see
station_queue_m below), annealing minimises distance + overlap_weight * overlap, where each route
pays the length it shares with every other route. A neighbour gives one vehicle an unassigned
mission, or swaps two vehicles' missions (a vehicle without a mission swapping with one that
has one hands it over). Worse neighbours are accepted with probability exp(-increase / T); T is
multiplied by `alpha` after each of the `I_max` steps, and each step tries `moves_per_step`
neighbours. The paper gives T, alpha and I_max but not how many neighbours a step tries; that
is our parameter.

Units are metres. The paper's T = 5800 is of the size of one route cost in its matrix C0, whose
entries look like centimetres; in metres it accepts nearly every neighbour, a random walk. Our
defaults come from `bench.anneal_sweep` (makespan against plain Munkres over S1-S3 and seeded
orders on maps/vmac2011, maps/narrow and maps/large):
- T = 1 m, alpha = 0.6, I_max = 10: worse by about a metre is accepted at first, then the
  search only descends. The best assignment seen is then polished by a deterministic descent
  over the whole neighbourhood (every give, every swap; at most as many neighbours as the
  annealing tried, so a decision costs at most about twice the annealing). On the questions
  the supervisor asks it then ends at the exact optimum of its objective
  (`bench.assignment_gap`, against the MILP in `milp.py`): always with four AGVs, in about
  98 % of the questions with sixteen (worst gap under 1 %); a hotter or longer search buys
  nothing.
- overlap_weight = 0.3, min_vehicles = 16: with 16 AGVs on maps/large every setting tried
  beat Munkres on average over five order sets and two seeds (weights 0.1, 0.3, 1 at T = 1:
  makespan ratios 0.976, 0.979, 0.968; the paper's T and alpha 0.941); with 8 AGVs half of
  them were worse (0.3: 1.017) and with four (maps/vmac2011, maps/narrow, 40 order sets) no
  weight beat Munkres (0 to 3 % worse). So smaller fleets keep the Munkres answer, at no
  cost, and there the plan no longer depends on the seed at all. Which weight is best is
  within the noise: one run of a plan is chaotic, the ratios spread by +-10 % per order set.
- station_queue_m = 20: the idle vehicles' missions are then chosen once more with each
  vehicle charged 20 m (one 10 s lift or drop at 2 m/s) per vehicle ahead of it at its
  loading station and again at its truck (`stations`). Over the 68 instances of
  `bench.anneal_sweep --grid station --order-sets 30 --seeds 1`, against 0: mean makespan
  ratio 0.951 (54 better, 14 worse; vmac2011 0.979, narrow 0.926, large 0.888); 40 and 80 m
  gave 0.951 and 0.950.
`PAPER_PARAMETERS` (the `paper` preset of the registry) keeps the paper's values, and no
station charge.

The best assignment seen is returned, so the answer is never costlier than its start on the
annealing objective. Among equally good assignments it keeps the start, else the one
closest to it: the seed picks which neighbours are tried, never between equal answers.
Randomness comes only from `seed`, afresh on each call: the same problem always gets the same
answer.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import chain, islice

import numpy as np
import numpy.typing as npt

from server.core.planning.lap import optimal_pairs, with_ceiling
from server.core.planning.munkres import check_station_queue
from server.core.planning.overlap import LaneLoad, RouteBook
from server.core.planning.problem import AssignmentProblem, CostTable, decision
from server.core.planning.stations import spread_over_stations

PAPER_PARAMETERS: dict[str, float | int] = {
    "T": 5800.0,
    "alpha": 0.6,
    "I_max": 10,
    "moves_per_step": 50,
    "overlap_weight": 1.0,
    "min_vehicles": 0,
    "station_queue_m": 0.0,
}
"""The paper's T, alpha and I_max (section V-B) with full overlap, as `--preset paper` runs it."""

_NONE = -1
_Undo = Callable[[], None]
_RELATIVE_TOLERANCE = 1e-9


@dataclass
class MunkresSAPlanner:
    """The paper's strategy, with defaults measured in metres (module docstring)."""

    seed: int = 0
    T: float = 1.0
    alpha: float = 0.6
    I_max: int = 10
    moves_per_step: int = 50
    overlap_weight: float = 0.3
    min_vehicles: int = 16
    station_queue_m: float = 20.0
    name: str = field(default="munkres_sa", init=False)

    def __post_init__(self) -> None:
        if not (self.T > 0.0 and math.isfinite(self.T)):
            raise ValueError(f"munkres_sa: T must be a positive number, got {self.T!r}")
        if not 0.0 < self.alpha <= 1.0:
            raise ValueError(f"munkres_sa: alpha must be in (0, 1], got {self.alpha!r}")
        if not _is_count(self.I_max) or self.I_max < 0:
            raise ValueError(f"munkres_sa: I_max must be a whole number >= 0, got {self.I_max!r}")
        if not _is_count(self.seed):
            raise ValueError(f"munkres_sa: seed must be a whole number, got {self.seed!r}")
        if not (self.overlap_weight >= 0.0 and math.isfinite(self.overlap_weight)):
            raise ValueError(
                f"munkres_sa: overlap_weight must be a number >= 0, got {self.overlap_weight!r}"
            )
        if not _is_count(self.min_vehicles) or self.min_vehicles < 0:
            raise ValueError(
                f"munkres_sa: min_vehicles must be a whole number >= 0, got {self.min_vehicles!r}"
            )
        check_station_queue(self.name, self.station_queue_m)
        if not _is_count(self.moves_per_step) or self.moves_per_step < 1:
            raise ValueError(
                f"munkres_sa: moves_per_step must be a whole number >= 1, "
                f"got {self.moves_per_step!r}"
            )

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        """Anneal from the (spread) Munkres assignment over all vehicles, then X_t (idle ones
        only)."""
        if not problem.idle_vehicles or not problem.missions:
            return {}
        costs = CostTable(problem).matrix(problem.vehicles, problem.missions)
        return decision(problem, self.pairs(problem), costs)

    def pairs(self, problem: AssignmentProblem) -> list[tuple[int, int]]:
        """The annealed (vehicle index, mission index) pairs of idle and busy vehicles alike."""
        if not problem.vehicles or not problem.missions:
            return []
        table = CostTable(problem)
        costs = table.matrix(problem.vehicles, problem.missions)
        start = spread_over_stations(problem, table, optimal_pairs(costs), self.station_queue_m)
        if len(problem.vehicles) < self.min_vehicles:
            return start
        state = _Annealing(problem, RouteBook(table), costs, start, self.overlap_weight)
        return [(i, j) for i, j in enumerate(self._anneal(state)) if j != _NONE]

    def _anneal(self, state: _Annealing) -> list[int]:
        rng = random.Random(self.seed)
        best, best_total, best_key = list(state.assigned), state.total, state.tie_key()
        temperature = self.T
        for _ in range(self.I_max):
            for _ in range(self.moves_per_step):
                before = state.total
                undo = state.propose(rng)
                increase = state.total - before
                if increase > 0.0 and rng.random() >= math.exp(-increase / temperature):
                    undo()
                    continue
                tolerance = _RELATIVE_TOLERANCE * max(1.0, abs(best_total))
                if state.total < best_total - tolerance or (
                    state.total <= best_total + tolerance and state.tie_key() < best_key
                ):
                    best, best_total, best_key = list(state.assigned), state.total, state.tie_key()
            temperature *= self.alpha
        state.become(best)
        state.descend(budget=self.I_max * self.moves_per_step)
        return list(state.assigned)


class _Annealing:
    """A current assignment with its cost kept up to date move by move."""

    def __init__(
        self,
        problem: AssignmentProblem,
        book: RouteBook,
        costs: npt.NDArray[np.float64],
        start: list[tuple[int, int]],
        overlap_weight: float,
    ) -> None:
        self._problem = problem
        self._weight = overlap_weight
        self._book = book
        self._costs: list[list[float]] = with_ceiling(costs).tolist()
        self._load = LaneLoad()
        self._distance = 0.0
        self.assigned = [_NONE] * len(problem.vehicles)
        starting = list(self.assigned)
        for i, j in start:
            starting[i] = j
        self._start = tuple(starting)
        # how many vehicles' missions differ from the start, kept by `_set` so that `tie_key`,
        # asked at every step, need not compare whole assignments
        self._changed = sum(j != _NONE for j in self._start)
        for i, j in start:
            self._set(i, j)
        taken = set(self.assigned)
        self._free = [j for j in range(len(problem.missions)) if j not in taken]

    @property
    def total(self) -> float:
        """Distance plus weighted overlap of the current assignment."""
        return self._distance + self._weight * self._load.cost

    def tie_key(self) -> tuple[int, tuple[int, ...]]:
        """Order among equally good assignments, so the answer does not depend on the seed.

        The fewest vehicles whose mission differs from the Munkres start first (an answer
        as good as Munkres' is Munkres'), then the lowest mission indices, which also picks
        one of several identical missions.
        """
        return self._changed, tuple(self.assigned)

    def propose(self, rng: random.Random) -> _Undo:
        """Move to a random neighbour; the returned callable moves back."""
        can_swap = len(self.assigned) >= 2
        if self._free and (not can_swap or rng.random() < 0.5):
            return self._give_free_mission(rng)
        if can_swap:
            return self._swap(rng)
        return _nothing

    def _give_free_mission(self, rng: random.Random) -> _Undo:
        return self.give(rng.randrange(len(self.assigned)), rng.randrange(len(self._free)))

    def _swap(self, rng: random.Random) -> _Undo:
        return self.swap(*rng.sample(range(len(self.assigned)), 2))

    def give(self, i: int, k: int) -> _Undo:
        """Vehicle i takes the k-th free mission; its own, if any, becomes free in its place."""
        old, new = self.assigned[i], self._free[k]
        self._set(i, new)
        if old == _NONE:
            self._free.pop(k)
        else:
            self._free[k] = old

        def undo() -> None:
            self._set(i, old)
            if old == _NONE:
                self._free.insert(k, new)
            else:
                self._free[k] = new

        return undo

    def swap(self, i: int, j: int) -> _Undo:
        """Vehicles i and j exchange their missions (or the one with a mission hands it over)."""
        mi, mj = self.assigned[i], self.assigned[j]
        self._set(i, mj)
        self._set(j, mi)

        def undo() -> None:
            self._set(i, mi)
            self._set(j, mj)

        return undo

    def become(self, assigned: list[int]) -> None:
        """Take over an assignment seen before (a list like `assigned`)."""
        for i, j in enumerate(assigned):
            self._set(i, j)
        taken = set(assigned)
        self._free = [j for j in range(len(self._problem.missions)) if j not in taken]

    def descend(self, budget: int) -> None:
        """Take every improving neighbour, in a fixed order, until none improves (a local
        optimum of the whole neighbourhood) or `budget` neighbours have been tried. A
        neighbour as good as the current assignment improves if `tie_key` prefers it, so ties
        settle the same way whatever the seed was."""
        improved = True
        while improved and budget > 0:
            improved = False
            n, free = len(self.assigned), len(self._free)
            gives = ((True, i, k) for i in range(n) for k in range(free))
            swaps = ((False, i, j) for i in range(n) for j in range(i + 1, n))
            # lazily: a round stops at the budget, far short of the n^2 / 2 swaps of a big fleet
            for is_give, a, b in islice(chain(gives, swaps), budget):
                budget -= 1
                if is_give and b >= len(self._free):
                    continue  # a vehicle without a mission took one: fewer are free now
                before, key = self.total, self.tie_key()
                tolerance = _RELATIVE_TOLERANCE * max(1.0, abs(before))
                undo = self.give(a, b) if is_give else self.swap(a, b)
                if abs(self.total - before) <= tolerance:
                    better = self.tie_key() < key
                else:
                    better = self.total < before
                if better:
                    improved = True
                else:
                    undo()

    def _set(self, i: int, j: int) -> None:
        old = self.assigned[i]
        if old == j:
            return
        vehicle = self._problem.vehicles[i]
        self._changed += (j != self._start[i]) - (old != self._start[i])
        if old != _NONE:
            self._distance -= self._costs[i][old]
            self._load.remove(self._book.route(vehicle, self._problem.missions[old]))
        self.assigned[i] = j
        if j != _NONE:
            self._distance += self._costs[i][j]
            self._load.add(self._book.route(vehicle, self._problem.missions[j]))


def _is_count(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _nothing() -> None:
    """Undo for a problem with no neighbour (one vehicle, no spare mission)."""
