"""A LoRR shell with the core's assignment and one-step claims with priority inheritance.

Each timestep:
1. assignment (`_assign`): the core's planner (`make_planner`) over the revealed tasks no
   agent has opened (for `munkres`, the core's `optimal_pairs` on a cost matrix built by
   numpy: the same pairs, `_munkres`). With `reassign` every agent whose task is not opened
   takes part as if idle, so tasks move to whoever is now nearest (the kit lets a task change
   agent until its first errand is done); without it only agents without a task do, against
   the tasks nobody holds (what the kit's default scheduler does, greedily);
2. motion (`bench.lorr.pibt`): every agent claims its next cell, longest on its way first,
   with priority inheritance; claims not ahead of their agent become turns. Distances guide
   the claims: shortest ways on the grid, or on the one-way street plan with `one_way`
   (`bench.lorr.traffic`; only a guide: an agent may still step against the street to make
   room for another, which is what keeps the plan free of gridlock);
3. the referee (`bench.lorr.rules`) checks the joint action and counts finished tasks.
"""

from __future__ import annotations

import random
import sys
import time
from collections.abc import Sequence

import numpy as np

from bench.lorr.distances import DistanceTables
from bench.lorr.lanes import cell_id, cell_of
from bench.lorr.pibt import actions, next_cells
from bench.lorr.problem import LorrProblem
from bench.lorr.rules import Action, Pose, Referee, step
from bench.lorr.shell import StepStats
from bench.lorr.traffic import one_way_moves
from server.core.planning import AssignmentProblem, MissionSlot, VehicleSlot, make_planner
from server.core.planning.lap import optimal_pairs
from server.core.planning.problem import decision

__all__ = ["PibtShell"]


class PibtShell:
    """One LoRR run: agents' poses and tasks, the core's planner, the motion rule, the referee."""

    def __init__(
        self,
        problem: LorrProblem,
        planner: str = "munkres",
        seed: int = 0,
        reassign: bool = True,
        one_way: bool = False,
    ) -> None:
        self.problem = problem
        self.reassign = reassign
        grid = problem.grid
        self.moves = {c: tuple(grid.neighbours(c)) for c in grid.free}
        self.distances = DistanceTables(one_way_moves(grid) if one_way else self.moves)
        self.planner = make_planner(planner, seed=seed)
        self.rng = random.Random(seed)
        self.referee = Referee(problem)
        self.poses = [Pose(s, 0) for s in problem.starts]
        self.tasks: list[int | None] = [None] * len(self.poses)
        self.errands: list[tuple[int, ...]] = [()] * len(self.poses)
        self.opened = [False] * len(self.poses)  # first errand of its task done
        self.priorities = [0.0] * len(self.poses)
        self.stats = StepStats()
        self.timestep = 0
        self.finished = 0
        # a chain of agents asking each other to make room can be as long as the fleet
        sys.setrecursionlimit(max(sys.getrecursionlimit(), 4 * len(self.poses) + 1000))

    def step(self) -> None:
        """One timestep: assignment, claims, actions, the referee's check."""
        started = time.perf_counter()
        self._assign()
        assigned = time.perf_counter()
        goals = [e[0] if e else -1 for e in self.errands]
        cells = next_cells(
            self.problem.grid,
            self.moves,
            self.poses,
            goals,
            self.priorities,
            self.distances.distance,
            self.rng,
        )
        acts = actions(self.problem.grid, self.poses, cells)
        self.stats.planned(started, assigned)
        self.referee.play(acts, [t if t is not None else -1 for t in self.tasks])
        self.timestep += 1
        self._after_moves(acts, goals)

    def _assign(self) -> None:
        held = {t for t, opened in zip(self.tasks, self.opened, strict=True) if opened}
        taking_part = [
            a
            for a, task in enumerate(self.tasks)
            if task is None or (self.reassign and not self.opened[a])
        ]
        if not self.reassign:
            held |= {t for t in self.tasks if t is not None}
        revealed = self.referee.revealed()
        open_tasks = {t: locs for t, locs in revealed.items() if t not in held}
        if not taking_part or not open_tasks:
            return
        vehicles = tuple(
            VehicleSlot(f"a{a}", cell_id(self.poses[a].location), True) for a in taking_part
        )
        missions = tuple(
            MissionSlot(str(t), cell_id(locs[0]), cell_id(locs[-1]))
            for t, locs in sorted(open_tasks.items())
        )
        problem = AssignmentProblem(vehicles, missions, self._distance, self._path)
        if self.planner.name == "munkres":
            decided = self._munkres(problem)
        else:
            decided = self.planner.assign(problem)
        for a in taking_part:
            mission = decided.get(f"a{a}")
            task = int(mission) if mission is not None else None
            if task != self.tasks[a]:
                self.tasks[a] = task
                self.errands[a] = open_tasks[task] if task is not None else ()

    def _munkres(self, problem: AssignmentProblem) -> dict[str, str]:
        """What the core's `MunkresPlanner` decides, from the same costs (distance to the first
        errand plus first to last errand, as `CostTable`) built by numpy instead of one Python
        call per pair: 37.5 million calls in warehouse_large's first step (5,000 x 7,500)."""
        starts = [cell_of(v.start) for v in problem.vehicles]
        firsts = [cell_of(m.loading_station) for m in problem.missions]
        legs = [self._distance(m.loading_station, m.truck) for m in problem.missions]
        costs = self.distances.matrix(starts, firsts) + np.array(legs)
        return decision(problem, optimal_pairs(costs), costs)

    def _distance(self, u: str, v: str) -> float:
        return self.distances.distance(cell_of(u), cell_of(v))

    def _path(self, u: str, v: str) -> tuple[str, ...]:
        path = self.distances.path(cell_of(u), cell_of(v))
        assert path is not None
        return tuple(cell_id(c) for c in path)

    def _after_moves(self, acts: Sequence[Action], goals: Sequence[int]) -> None:
        grid = self.problem.grid
        for a, act in enumerate(acts):
            self.poses[a] = step(grid, self.poses[a], act)
            if act is Action.FW:
                self.stats.moves += 1
            elif act is not Action.W:
                self.stats.turns += 1
            elif goals[a] >= 0:
                self.stats.holds += 1
            errands = self.errands[a]
            if errands and self.poses[a].location == errands[0]:
                self.errands[a] = errands[1:]
                self.opened[a] = True
                self.priorities[a] = 0.0
                if not self.errands[a]:
                    self.tasks[a], self.opened[a] = None, False
                    self.finished += 1
                    self.stats.finished_at.append(self.timestep)
                    # given it where it stood: it finishes without moving
                    self.stats.finished_in_place += act is not Action.FW
            elif errands:
                self.priorities[a] += 1.0
        if self.poses != self.referee.poses:
            self.referee.errors.append(f"t={self.timestep}: shell and referee disagree on poses")
