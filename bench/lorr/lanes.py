"""A LoRR grid as a Loadmaster lane graph: free cells are nodes, 4-neighbour moves are lanes.

Each lane has capacity 1 and length 1 m (one cell). A cell holds one agent at a time, so to the
safety policies every cell is a station (`Cell.is_station`): an agent standing in a cell blocks
everybody whose claimed route passes it, exactly what the Banker's test counts. Loadmaster's
warehouses keep stations as leaves so that a standing vehicle blocks nobody's through-route;
on a grid that rule cannot hold, and the test does not need it, so `GridWarehouse` skips it.

The Banker's test needs every claim to end in the vehicle's own dock, a place nobody else's
route ever enters. LoRR has no docks, so `choose_docks` picks one cell per agent (its start
cell where that is not an errand location, else the nearest such cell) such that the cells
left stay connected, and `Routes` never routes anyone through another agent's dock.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import networkx as nx

from bench.lorr.problem import Grid, LorrProblem
from warehouse.model import Lane, Node, NodeKind, Warehouse

__all__ = [
    "Cell",
    "GridWarehouse",
    "Routes",
    "cell_id",
    "choose_docks",
    "choose_parking",
    "grid_warehouse",
]


def cell_id(cell: int) -> str:
    return f"c{cell}"


def cell_of(node: str) -> int:
    return int(node[1:])


@dataclass(frozen=True)
class Cell(Node):
    """A grid cell: room for one agent, so the policies treat it as a station."""

    @property
    def is_station(self) -> bool:
        return True


@dataclass(frozen=True)
class GridWarehouse(Warehouse):
    """A Warehouse whose stations (every cell) may have several lanes."""

    def __post_init__(self) -> None:
        graph = nx.Graph()
        by_ends: dict[frozenset[str], str] = {}
        graph.add_nodes_from(self.nodes)
        for lane in self.lanes.values():
            self._check_lane(lane)
            by_ends[frozenset((lane.a, lane.b))] = lane.id
            graph.add_edge(lane.a, lane.b, lane=lane.id, weight=lane.length_m)
        object.__setattr__(self, "graph", graph)
        object.__setattr__(self, "_lane_by_ends", by_ends)
        object.__setattr__(self, "_path_cache", {})
        # the inherited cache keeps every path suffix ever asked about: bounded here instead
        bounded = lru_cache(maxsize=200_000)(super().path_resources)
        object.__setattr__(self, "path_resources", bounded)


def grid_warehouse(problem: LorrProblem, docks: Collection[int]) -> GridWarehouse:
    grid = problem.grid
    errands = {c for task in problem.tasks for c in task}
    nodes: dict[str, Node] = {}
    for cell in sorted(grid.free):
        row, col = divmod(cell, grid.cols)
        kind = NodeKind.DOCK if cell in docks else NodeKind.INTERSECTION
        kind = NodeKind.LOADING if cell in errands else kind
        nodes[cell_id(cell)] = Cell(cell_id(cell), kind, float(col), float(-row))
    lanes: dict[str, Lane] = {}
    for cell in sorted(grid.free):
        for other in grid.neighbours(cell):
            if other > cell:
                a, b = nodes[cell_id(cell)], nodes[cell_id(other)]
                lane_id = f"{a.id}-{b.id}"
                lanes[lane_id] = Lane(lane_id, a.id, b.id, (a.position, b.position), 1)
    return GridWarehouse(nodes=nodes, lanes=lanes, name=problem.name)


def _stays_connected(grid: Grid, passable: set[int], removed: int) -> bool:
    """Are the passable neighbours of `removed` still connected to each other without it?"""
    around = [n for n in grid.neighbours(removed) if n in passable]
    if len(around) <= 1:
        return bool(around)
    wanted, seen = set(around[1:]), {around[0]}
    queue = deque([around[0]])
    while queue and wanted:
        for n in grid.neighbours(queue.popleft()):
            if n in passable and n != removed and n not in seen:
                seen.add(n)
                wanted.discard(n)
                queue.append(n)
    return not wanted


def choose_docks(problem: LorrProblem) -> tuple[int, ...]:
    """A dock per agent: a cell that is no errand location, no other agent's start if it can
    be helped, and whose removal leaves the other free cells connected. Deterministic."""
    grid = problem.grid
    errands = {c for task in problem.tasks for c in task}
    starts = set(problem.starts)
    passable = set(grid.free)
    docks: dict[int, int] = {}

    def leaves_docks_a_door(cell: int) -> bool:
        taken = set(docks.values())
        return all(
            any(m in passable and m != cell for m in grid.neighbours(dock))
            for dock in grid.neighbours(cell)
            if dock in taken
        )

    def take(agent: int, cell: int) -> bool:
        if cell in errands or cell in docks.values():
            return False
        if not _stays_connected(grid, passable, cell) or not leaves_docks_a_door(cell):
            return False
        passable.discard(cell)
        docks[agent] = cell
        return True

    for agent, start in enumerate(problem.starts):
        take(agent, start)
    for agent, start in enumerate(problem.starts):
        if agent in docks:
            continue
        seen, queue = {start}, deque([start])
        while queue:
            cell = queue.popleft()
            if cell not in starts and take(agent, cell):
                break
            for n in grid.neighbours(cell):
                if n not in seen:
                    seen.add(n)
                    queue.append(n)
        else:
            raise ValueError(f"no cell left for agent {agent}'s dock")
    return tuple(docks[a] for a in range(len(problem.starts)))


def choose_parking(problem: LorrProblem) -> tuple[int, ...]:
    """Parking spots on open floor, which no route will pass (they are docks to `Routes`): free
    cells whose eight neighbours are all free, that are no errand location and no start, no
    two side by side, each leaving the other cells connected. Deterministic, row by row."""
    grid = problem.grid
    errands = {c for task in problem.tasks for c in task}
    starts = set(problem.starts)
    passable = set(grid.free)
    spots: list[int] = []
    for cell in sorted(grid.free):
        if cell in errands or cell in starts:
            continue
        row, col = divmod(cell, grid.cols)
        around = [
            (row + dr) * grid.cols + col + dc
            for dr in (-1, 0, 1)
            for dc in (-1, 0, 1)
            if (dr or dc) and 0 <= row + dr < grid.rows and 0 <= col + dc < grid.cols
        ]
        if len(around) < 8 or any(c not in grid.free for c in around):
            continue
        if any(n not in passable for n in grid.neighbours(cell)):
            continue  # next to another spot
        if _stays_connected(grid, passable, cell):
            passable.discard(cell)
            spots.append(cell)
    return tuple(spots)


class Routes:
    """Shortest routes in cells that pass no dock; a dock can only be a route's first or last
    cell. Distances to a target are computed once (breadth-first, backwards) and kept.

    `moves` gives each cell the cells one may drive to from it (default: every free
    neighbour); a one-way layout (`bench.lorr.traffic`) passes fewer."""

    def __init__(
        self, grid: Grid, docks: Iterable[int], moves: Mapping[int, Sequence[int]] | None = None
    ) -> None:
        self.grid = grid
        self.docks = frozenset(docks)
        self.moves = moves or {c: tuple(grid.neighbours(c)) for c in grid.free}
        comes_from: dict[int, list[int]] = {c: [] for c in grid.free}
        for cell, targets in self.moves.items():
            for n in targets:
                comes_from[n].append(cell)
        self._comes_from = {c: tuple(sorted(f)) for c, f in comes_from.items()}
        self._trees = lru_cache(maxsize=None)(self._tree)  # targets: errands and docks

    def _tree(self, target: int, avoid: frozenset[int] = frozenset()) -> dict[int, tuple[int, int]]:
        """(next cell, distance) toward `target` of every cell that can reach it."""
        tree = {target: (target, 0)}
        queue = deque([target])
        while queue:
            cell = queue.popleft()
            if cell != target and cell in self.docks:
                continue  # a dock ends a route
            depth = tree[cell][1] + 1
            for n in self._comes_from[cell]:
                if n not in tree and n not in avoid:
                    tree[n] = (cell, depth)
                    queue.append(n)
        return tree

    def distance(self, source: int, target: int) -> float:
        if source == target:
            return 0.0
        found = self._trees(target).get(source)
        return float("inf") if found is None else float(found[1])

    def nearest(
        self, source: int, wanted: Callable[[int], bool], avoid: frozenset[int]
    ) -> tuple[int, ...] | None:
        """The shortest route from `source` to a cell `wanted` accepts (a dock may be one),
        through no cell of `avoid` and no dock (breadth-first, forwards); None if none."""
        parent = {source: source}
        queue = deque([source])
        while queue:
            cell = queue.popleft()
            for n in self.moves[cell]:
                if n in parent or n in avoid:
                    continue
                parent[n] = cell
                if wanted(n):
                    path = [n]
                    while path[-1] != source:
                        path.append(parent[path[-1]])
                    return tuple(reversed(path))
                if n not in self.docks:
                    queue.append(n)
        return None

    def path(
        self, source: int, target: int, avoid: frozenset[int] = frozenset()
    ) -> tuple[int, ...] | None:
        """Cells from `source` to `target`, both included; None if there is no way."""
        avoid = avoid - {source, target}
        tree = self._tree(target, avoid) if avoid else self._trees(target)
        if source not in tree:
            return None
        path, cell = [source], source
        while cell != target:
            cell = tree[cell][0]
            path.append(cell)
        return tuple(path)
