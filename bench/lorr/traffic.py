"""One-way traffic on a LoRR grid, like a Manhattan street plan: head-on meetings cannot happen.

Two agents driving towards each other in one aisle each stand on the other's route: a cycle in
the Banker's waits-for relation, and the policy holds one of them until the other is through.
With every row driven one way and every column one way, alternating, nobody meets anybody
head-on and the relation has far fewer cycles, at the price of some longer routes.

Which way a line goes: the single-width aisles (cells walled in on both sides across the line)
alternate among themselves, from the top or the left; any other line goes by the parity of
its index. Where that leaves cells that cannot reach each other, the moves between the parts
are made two-way until every free cell can reach every other.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import replace

import networkx as nx

from bench.lorr.problem import Grid

__all__ = ["one_way_moves"]


def _directions(
    grid: Grid, lines: int, across: int, cell_at: Callable[[int, int], int]
) -> list[bool]:
    """For each line, True if it is driven towards higher indices (every other line among
    each kind, the first one included)."""
    narrow: list[int] = []
    for line in range(lines):
        for k in range(across):
            cell = cell_at(line, k)
            if cell not in grid.free:
                continue
            sides = [cell_at(line + d, k) for d in (-1, 1) if 0 <= line + d < lines]
            if len(sides) == 2 and not any(s in grid.free for s in sides):
                narrow.append(line)
                break
    rank = {line: i for i, line in enumerate(narrow)}
    return [rank.get(line, line) % 2 == 0 for line in range(lines)]


def one_way_moves(grid: Grid, docks: Collection[int] = ()) -> dict[int, tuple[int, ...]]:
    """Each free cell's allowed next cells under the one-way plan (strongly connected). A dock
    is no street: it is entered from and left to any free neighbour."""
    streets = replace(grid, free=grid.free - frozenset(docks))
    moves = _streets(streets)
    for dock in docks:
        doors = [n for n in grid.neighbours(dock) if n in streets.free]
        moves[dock] = tuple(doors)
        for door in doors:
            moves[door] = tuple(sorted((*moves[door], dock)))
    return moves


def _streets(grid: Grid) -> dict[int, tuple[int, ...]]:
    cols = grid.cols
    # a row is a horizontal line: walled in means the cells above and below are not free
    # the top row and the left column run towards higher indices (making the outer ring of
    # warehouse_small_200 one loop instead gridlocked it sooner: 2.19 against 3.67 tasks per
    # step over 1000 steps, bench/lorr/README.md)
    east = _directions(grid, grid.rows, cols, lambda r, c: r * cols + c)
    south = _directions(grid, cols, grid.rows, lambda c, r: r * cols + c)
    graph = nx.DiGraph()
    graph.add_nodes_from(grid.free)
    for cell in grid.free:
        row, col = divmod(cell, cols)
        for n in grid.neighbours(cell):
            n_row, n_col = divmod(n, cols)
            along_row = n_row == row and (n_col > col) == east[row]
            if along_row or (n_col == col and (n_row > row) == south[col]):
                graph.add_edge(cell, n)
    while True:
        parts = list(nx.strongly_connected_components(graph))
        if len(parts) <= 1:
            break
        part_of = {c: i for i, part in enumerate(parts) for c in part}
        for cell in grid.free:
            for n in grid.neighbours(cell):
                if part_of[cell] != part_of[n]:
                    graph.add_edge(cell, n)
                    graph.add_edge(n, cell)
    return {c: tuple(sorted(graph.successors(c))) for c in sorted(grid.free)}
