"""One-step space-time claims with priority inheritance (PIBT, Okumura et al. 2019), turn-aware.

Why: claims of a whole trip make the Banker's waits-for relation full of cycles with 200
agents, and claims of a few cells (hops) gridlock, because each hop is safe but the sequence
is not (bench/lorr/README.md). Here every agent claims one cell for the next timestep only, in
priority order (longest on the way to its errand first), and a claim that falls on a cell
another agent stands in asks that agent to claim a cell of its own first (it inherits the
claimer's priority); if it cannot, the claimer tries its next-best cell. The result is a set
of next cells in which no two agents share a cell or swap: the space-time claims of one step.

LoRR agents face a way and turn 90 degrees per step, so a claimed cell not ahead of its agent
becomes a turn towards it and a wait; every agent that claimed the cell of a waiting agent
waits too (`actions`), which keeps the joint action free of conflicts. Candidate cells are
ranked by the steps they cost: distance to the errand from there plus the turns it takes to
face them (a wait costs one step), so an agent keeps its heading when that costs nothing and
never prefers waiting to a way that is as short.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping, Sequence

from bench.lorr.problem import Grid
from bench.lorr.rules import Action, Pose

__all__ = ["next_cells", "actions", "turns_to_face"]

Distance = Callable[[int, int], float]  # (cell, goal) -> steps; a goal of -1 means none


def heading(grid: Grid, here: int, there: int) -> int:
    """The orientation (0 east, 1 south, 2 west, 3 north) that faces `there` from `here`."""
    return {1: 0, grid.cols: 1, -1: 2, -grid.cols: 3}[there - here]


def turns_to_face(orientation: int, wanted: int) -> int:
    """Quarter turns between two orientations (0, 1 or 2)."""
    k = (wanted - orientation) % 4
    return min(k, 4 - k)


def next_cells(
    grid: Grid,
    moves: Mapping[int, Sequence[int]],
    poses: Sequence[Pose],
    goals: Sequence[int],
    priorities: Sequence[float],
    distance: Distance,
    rng: random.Random,
) -> list[int]:
    """Each agent's cell for the next timestep: no two in one cell, no two swapping.

    `moves` gives the cells an agent may claim from each cell (its free neighbours); `goals`
    each agent's next errand (-1: none, any cell will do); higher `priorities` claim first.
    """
    here = [p.location for p in poses]
    standing = {cell: agent for agent, cell in enumerate(here)}
    claimed: dict[int, int] = {}  # cell -> agent claiming it for the next step
    nxt: list[int | None] = [None] * len(poses)
    ties = [rng.random() for _ in poses]

    def rank(agent: int) -> list[int]:
        goal, pose = goals[agent], poses[agent]
        cells = [pose.location, *moves[pose.location]]
        if goal < 0:
            return [pose.location, *sorted(cells[1:], key=lambda c: rng.random())]

        def key(cell: int) -> tuple[float, float, float]:
            d = distance(cell, goal)
            if cell == pose.location:
                return (d + 1, d, ties[agent])  # a wait costs a step, as a turn does
            turns = turns_to_face(pose.orientation, heading(grid, pose.location, cell))
            return (d + turns, d, rng.random())

        return sorted(cells, key=key)

    def claim(agent: int, parent: int | None) -> bool:
        for cell in rank(agent):
            if cell in claimed:
                continue
            if parent is not None and cell == here[parent]:
                continue  # the parent comes from there: no swap
            claimed[cell] = agent
            nxt[agent] = cell
            other = standing.get(cell, agent)
            if other != agent and nxt[other] is None and not claim(other, agent):
                continue  # `other` stays and now claims the cell itself
            return True
        nxt[agent] = here[agent]
        claimed[here[agent]] = agent
        return False

    order = sorted(range(len(poses)), key=lambda a: (-priorities[a], a))
    for agent in order:
        if nxt[agent] is None:
            claim(agent, None)
    return [c if c is not None else here[a] for a, c in enumerate(nxt)]


def actions(grid: Grid, poses: Sequence[Pose], cells: Sequence[int]) -> list[Action]:
    """The LoRR actions that carry out `cells` (from `next_cells`) as far as headings allow:
    an agent not facing its next cell turns towards it and waits, and so does, in a chain,
    every agent whose next cell is the cell of one that waits."""
    acts = [Action.W] * len(poses)
    waiting: list[int] = []
    coming: dict[int, int] = {}  # next cell -> agent moving into it
    for agent, (pose, cell) in enumerate(zip(poses, cells, strict=True)):
        if cell == pose.location:
            waiting.append(agent)
            continue
        wanted = heading(grid, pose.location, cell)
        if wanted == pose.orientation:
            acts[agent] = Action.FW
            coming[cell] = agent
        else:
            acts[agent] = Action.CCR if (pose.orientation - wanted) % 4 == 1 else Action.CR
            waiting.append(agent)
    while waiting:
        cell = poses[waiting.pop()].location
        follower = coming.pop(cell, None)
        if follower is not None:
            acts[follower] = Action.W
            waiting.append(follower)
    return acts
