"""LoRR v2.1.2's rules and an independent referee that checks every timestep against them.

Rules (start kit v2.1.2, `ActionModelWithRotate` and `TaskManager`): each timestep every agent
moves forward one cell (F), turns 90 degrees clockwise (R) or counter-clockwise (C), or waits
(W). Orientation 0 faces east, 1 south, 2 west, 3 north. A joint action is invalid if an agent
leaves the map, enters an obstacle, two agents end in one cell (vertex conflict) or two swap
cells (edge conflict); following into a cell vacated in the same step is allowed. The kit
keeps `numTasksReveal * teamSize` tasks open, revealing task k from line k mod m of the task
file; an agent finishes an errand by standing on its location after a step, and a task when
its last errand is done. A task may only go to one agent at a time and may not change agent
once its first errand is done.

The referee keeps its own positions and task book, built from nothing but the problem and the
actions and assignments the shell hands it; it never looks at the shell's state. Shell and
referee must agree on every position; the referee's count of finished tasks is the result.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from bench.lorr.problem import Grid, LorrProblem

__all__ = ["Action", "Pose", "Referee", "joint_action_errors", "step"]


class Action(StrEnum):
    FW = "F"
    CR = "R"
    CCR = "C"
    W = "W"


@dataclass(frozen=True)
class Pose:
    location: int
    orientation: int = 0  # 0 east, 1 south, 2 west, 3 north


def step(grid: Grid, pose: Pose, action: Action) -> Pose:
    """Where `action` takes an agent (unchecked, as the kit's `result_state`)."""
    if action is Action.FW:
        delta = (1, grid.cols, -1, -grid.cols)[pose.orientation]
        return Pose(pose.location + delta, pose.orientation)
    if action is Action.CR:
        return Pose(pose.location, (pose.orientation + 1) % 4)
    if action is Action.CCR:
        return Pose(pose.location, (pose.orientation + 3) % 4)
    return pose


def joint_action_errors(grid: Grid, before: Sequence[Pose], actions: Sequence[Action]) -> list[str]:
    """Every way the joint action breaks the rules (empty: valid)."""
    if len(before) != len(actions):
        return [f"{len(actions)} actions for {len(before)} agents"]
    errors: list[str] = []
    after = [step(grid, p, a) for p, a in zip(before, actions, strict=True)]
    cell_of: dict[int, int] = {}
    moves: dict[tuple[int, int], int] = {}
    for agent, (p, q) in enumerate(zip(before, after, strict=True)):
        pr, pc = divmod(p.location, grid.cols)
        qr, qc = divmod(q.location, grid.cols)
        if q.location not in grid.free or abs(pr - qr) + abs(pc - qc) > 1:
            errors.append(f"agent {agent}: unallowed move {p.location} -> {q.location}")
        if q.location in cell_of:
            errors.append(
                f"vertex conflict: agents {cell_of[q.location]} and {agent} at {q.location}"
            )
        cell_of[q.location] = agent
        if p.location != q.location:
            if (q.location, p.location) in moves:
                other = moves[(q.location, p.location)]
                errors.append(
                    f"edge conflict: agents {other} and {agent} swap {p.location}, {q.location}"
                )
            moves[(p.location, q.location)] = agent
    return errors


@dataclass
class _Task:
    id: int
    locations: tuple[int, ...]
    revealed_at: int
    next_index: int = 0
    agent: int = -1


@dataclass
class Referee:
    """Positions and the task book of a LoRR run, checked step by step."""

    problem: LorrProblem
    poses: list[Pose] = field(init=False)
    open_tasks: dict[int, _Task] = field(default_factory=dict, init=False)
    assignment: list[int] = field(init=False)  # agent -> task id or -1
    errors: list[str] = field(default_factory=list, init=False)
    finished: int = field(default=0, init=False)
    timestep: int = field(default=0, init=False)
    _next_task: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        self.poses = [Pose(s, 0) for s in self.problem.starts]
        self.assignment = [-1] * len(self.poses)
        self._reveal()

    @property
    def valid(self) -> bool:
        return not self.errors

    def revealed(self) -> Mapping[int, tuple[int, ...]]:
        """Open tasks: id -> remaining errand locations (what the kit shows a scheduler)."""
        return {t.id: t.locations[t.next_index :] for t in self.open_tasks.values()}

    def play(self, actions: Sequence[Action], assignment: Sequence[int]) -> list[int]:
        """One timestep: check and apply the actions, then the assignment as the kit does
        (assignment, then finished errands, then reveal). Returns the tasks finished."""
        errors = joint_action_errors(self.problem.grid, self.poses, actions)
        self.errors += [f"t={self.timestep}: {e}" for e in errors]
        if not errors:  # the kit makes every agent wait after an invalid joint action
            grid = self.problem.grid
            self.poses = [step(grid, p, a) for p, a in zip(self.poses, actions, strict=True)]
        self.timestep += 1
        self._assign(assignment)
        done = self._finish()
        self._reveal()
        return done

    def _assign(self, assignment: Sequence[int]) -> None:
        seen: dict[int, int] = {}
        for agent, task_id in enumerate(assignment):
            if task_id == -1:
                continue
            if task_id not in self.open_tasks:
                self.errors.append(f"t={self.timestep}: agent {agent} given closed task {task_id}")
            elif task_id in seen:
                self.errors.append(f"t={self.timestep}: task {task_id} given to two agents")
            seen[task_id] = agent
        for agent, current in enumerate(self.assignment):
            opened = current != -1 and self.open_tasks[current].next_index > 0
            if opened and assignment[agent] != current:
                self.errors.append(
                    f"t={self.timestep}: agent {agent} dropped opened task {current}"
                )
        for task_id in self.assignment:
            if task_id != -1:
                self.open_tasks[task_id].agent = -1
        self.assignment = [t if t in self.open_tasks else -1 for t in assignment]
        for agent, task_id in enumerate(self.assignment):
            if task_id != -1:
                self.open_tasks[task_id].agent = agent

    def _finish(self) -> list[int]:
        done: list[int] = []
        for agent, task_id in enumerate(self.assignment):
            if task_id == -1:
                continue
            task = self.open_tasks[task_id]
            if self.poses[agent].location == task.locations[task.next_index]:
                task.next_index += 1
                if task.next_index == len(task.locations):
                    del self.open_tasks[task_id]
                    self.assignment[agent] = -1
                    self.finished += 1
                    done.append(task_id)
        return done

    def _reveal(self) -> None:
        tasks = self.problem.tasks
        while len(self.open_tasks) < self.problem.tasks_revealed:
            task_id = self._next_task
            locations = tasks[task_id % len(tasks)]
            self.open_tasks[task_id] = _Task(task_id, locations, self.timestep)
            self._next_task += 1
