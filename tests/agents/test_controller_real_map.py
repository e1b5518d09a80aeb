"""PathFollower and the pymunk AGV on a real warehouse map: the Moving AI MAPF benchmark
`warehouse-10-20-10-2-2.map`, its blocked cells turned into shelf polygons.

The grid gives no scale; 1.5 m cells make its 2-cell aisles 3 m wide. The route is the
grid's shortest path from the free cell nearest the top-left corner to the one nearest the
centre, shortened to straight legs that keep the AGV's footprint clear of every shelf.
"""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx
import pytest
from shapely import prepared
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

from agents.controller import PathFollower
from sim2d.world import World
from warehouse.agv import AGV
from warehouse.floorplan import Floorplan

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "movingai-mapf"
MAP = DATA / "warehouse-10-20-10-2-2.map"
CELL_M = 1.5
CLEARANCE_M = AGV.half_diagonal_m + 0.15
BLOCKED = set("@OTW")

pytestmark = pytest.mark.skipif(not MAP.exists(), reason=f"{MAP} is not there")

Cell = tuple[int, int]


def _read_grid(path: Path) -> list[str]:
    lines = path.read_text().splitlines()
    return lines[lines.index("map") + 1 :]


def _centre(cell: Cell, rows: int) -> tuple[float, float]:
    row, col = cell
    return ((col + 0.5) * CELL_M, (rows - row - 0.5) * CELL_M)


def _floorplan(grid: list[str]) -> Floorplan:
    """Blocked runs of each row as boxes (row 0 is the top, so y grows upwards)."""
    rows, runs = len(grid), []
    for r, line in enumerate(grid):
        y0 = (rows - r - 1) * CELL_M
        col = 0
        while col < len(line):
            if line[col] in BLOCKED:
                end = col
                while end < len(line) and line[end] in BLOCKED:
                    end += 1
                runs.append(box(col * CELL_M, y0, end * CELL_M, y0 + CELL_M))
                col = end
            else:
                col += 1
    floor = box(0, 0, len(grid[0]) * CELL_M, rows * CELL_M)
    return Floorplan(MAP.name, floor, unary_union(runs), ())


def _route(grid: list[str], floorplan: Floorplan) -> list[tuple[float, float]]:
    rows, cols = len(grid), len(grid[0])
    graph = nx.grid_2d_graph(rows, cols)
    graph.remove_nodes_from(
        [(r, c) for r in range(rows) for c in range(cols) if grid[r][c] in BLOCKED]
    )

    def nearest(r: float, c: float) -> Cell:
        return min(graph.nodes, key=lambda n: (n[0] - r) ** 2 + (n[1] - c) ** 2)

    cells = nx.shortest_path(graph, nearest(0, 0), nearest(rows / 2, cols / 2))
    points = [_centre(cell, rows) for cell in cells]
    clear = prepared.prep(floorplan.free_space.buffer(-CLEARANCE_M))
    route = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1 and not clear.contains(LineString([points[i], points[j]])):
            j -= 1
        route.append(points[j])
        i = j
    return route


def test_a_route_along_the_aisles_of_a_real_warehouse_map_touches_no_shelf() -> None:
    grid = _read_grid(MAP)
    floorplan = _floorplan(grid)
    route = _route(grid, floorplan)
    (x0, y0), (x1, y1) = route[0], route[1]
    world = World(floorplan, (x0, y0, math.atan2(y1 - y0, x1 - x0)))
    follower = PathFollower()
    follower.set_path(route[1:])
    line = LineString(route)
    worst = 0.0
    while not follower.done and world.time < 600:
        world.step(*follower.command(world.pose, world.speed, 0.01))
        worst = max(worst, line.distance(Point(world.pose[:2])))
    assert follower.done
    assert math.dist(world.pose[:2], route[-1]) < 0.05
    assert world.wall_contacts == 0
    assert worst <= 0.15
