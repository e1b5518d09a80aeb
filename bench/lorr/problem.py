"""League of Robot Runners problem files, read as the start-kit v2.1.2 reads them.

A problem JSON names a map (`mapFile`), agent starts (`agentFile`) and tasks (`taskFile`)
relative to itself, plus `teamSize` and `numTasksReveal`. Formats (see the start kit's
Input_Output_Format.md and shared/data/lorr-start-kit/SOURCES.md):
- map: Moving AI (`type octile`, `height H`, `width W`, `map`, then H rows), or the 2023 kiva
  layout whose first line is `ROWS,COLS`; `@` and `T` are obstacles, everything else free;
- agents: a count, then one linearised start (`row * width + col`) per line;
- tasks: a count, then one task per line: one or more comma-separated locations (errands in
  order). Lines starting with `#` are skipped, as the kit does.
The kit's `delayConfig` (2026) is not part of v2.1.2's rules and is ignored here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from warehouse.errors import InputError

__all__ = ["Grid", "LorrProblem", "read_grid", "read_problem"]

OBSTACLES = frozenset("@T")


@dataclass(frozen=True)
class Grid:
    rows: int
    cols: int
    free: frozenset[int]  # linearised free cells
    symbols: str  # the map's characters, row by row (len rows * cols)

    def neighbours(self, cell: int) -> list[int]:
        """Free 4-neighbours, in the kit's move order: east, south, west, north."""
        row, col = divmod(cell, self.cols)
        out = []
        for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0)):
            r, c = row + dr, col + dc
            if 0 <= r < self.rows and 0 <= c < self.cols and r * self.cols + c in self.free:
                out.append(r * self.cols + c)
        return out


@dataclass(frozen=True)
class LorrProblem:
    name: str
    grid: Grid
    starts: tuple[int, ...]
    tasks: tuple[tuple[int, ...], ...]
    tasks_revealed: int  # numTasksReveal * teamSize tasks are open at any time


def _lines(path: Path) -> list[str]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise InputError(str(path), f"cannot read: {error.strerror}") from None
    return [line.strip() for line in text.splitlines() if line.strip() and line[0] != "#"]


def read_grid(path: Path) -> Grid:
    lines = [line.rstrip("\n") for line in path.read_text(encoding="utf-8").splitlines()]
    if lines and lines[0].startswith("type"):
        rows, cols = int(lines[1].split()[1]), int(lines[2].split()[1])
        body = lines[4 : 4 + rows]
    else:
        rows, cols = (int(x) for x in lines[0].split(","))
        body = lines[1 : 1 + rows]
    if len(body) != rows or any(len(line) < cols for line in body):
        raise InputError(str(path), f"expected {rows} rows of {cols} cells")
    symbols = "".join(line[:cols] for line in body)
    free = frozenset(i for i, ch in enumerate(symbols) if ch not in OBSTACLES)
    return Grid(rows, cols, free, symbols)


def _numbers(path: Path) -> list[tuple[int, ...]]:
    lines = _lines(path)
    count = int(lines[0].split(",")[0])
    rows = [tuple(int(x) for x in line.split(",") if x.strip()) for line in lines[1 : 1 + count]]
    if len(rows) != count:
        raise InputError(str(path), f"announces {count} lines, has {len(rows)}")
    return rows


def _check_cells(path: Path, cells: tuple[int, ...], grid: Grid) -> None:
    bad = [c for c in cells if c not in grid.free]
    if bad:
        raise InputError(str(path), f"locations {bad[:5]} are not free cells of the map")


def read_problem(path: Path) -> LorrProblem:
    """The problem in `path` and the files it names."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        base = path.parent
        grid = read_grid(base / data["mapFile"])
        team = int(data["teamSize"])
        agents_path, tasks_path = base / data["agentFile"], base / data["taskFile"]
        reveal = float(data.get("numTasksReveal", 1))
    except (OSError, KeyError, ValueError) as error:
        raise InputError(str(path), f"not a LoRR problem: {error}") from None
    starts = tuple(row[0] for row in _numbers(agents_path))
    if len(starts) < team:
        raise InputError(str(agents_path), f"has {len(starts)} agents, teamSize is {team}")
    starts = starts[:team]
    tasks = tuple(_numbers(tasks_path))
    _check_cells(agents_path, starts, grid)
    _check_cells(tasks_path, tuple(c for task in tasks for c in task), grid)
    if not tasks or any(not task for task in tasks):
        raise InputError(str(tasks_path), "needs tasks of at least one location each")
    return LorrProblem(path.stem, grid, starts, tasks, int(reveal * team))
