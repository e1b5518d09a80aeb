"""Lane graphs made directly in code, for property tests and benchmarks of the core.

A real warehouse comes from a floorplan (`warehouse.lanegraph`); these skip the geometry step so
hypothesis can generate thousands of layouts: a grid of intersections with some lanes removed
(irregular, narrow), and stations hung off the grid as leaves with their own access lanes.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import networkx as nx

from warehouse.model import Lane, Node, NodeKind, Warehouse


@dataclass(frozen=True)
class GridSpec:
    columns: int = 4
    rows: int = 3
    spacing_m: float = 6.0
    docks: int = 4
    loading: int = 3
    trucks: int = 2
    capacity: int = 2
    drop_fraction: float = 0.0  # share of grid lanes removed (keeping it connected)
    seed: int = 0


def grid_warehouse(spec: GridSpec) -> Warehouse:
    """A connected grid with stations as leaves on distinct grid nodes (around the border)."""
    rng = random.Random(spec.seed)
    nodes: dict[str, Node] = {}
    for c in range(spec.columns):
        for r in range(spec.rows):
            node_id = f"n{c}_{r}"
            nodes[node_id] = Node(
                node_id, NodeKind.INTERSECTION, c * spec.spacing_m, r * spec.spacing_m
            )
    grid = nx.grid_2d_graph(spec.columns, spec.rows)
    edges = sorted(grid.edges())
    rng.shuffle(edges)
    for edge in edges[: int(len(edges) * spec.drop_fraction)]:
        grid.remove_edge(*edge)
        if not nx.is_connected(grid):
            grid.add_edge(*edge)
    lanes: dict[str, Lane] = {}
    for (c1, r1), (c2, r2) in sorted(grid.edges()):
        a, b = f"n{c1}_{r1}", f"n{c2}_{r2}"
        lane_id = f"l{len(lanes) + 1}"
        lanes[lane_id] = Lane(
            lane_id, a, b, (nodes[a].position, nodes[b].position), capacity=spec.capacity
        )
    stations = (
        [(f"Dock-{i + 1}", NodeKind.DOCK, None) for i in range(spec.docks)]
        + [(f"Loading-{chr(65 + i)}", NodeKind.LOADING, chr(65 + i)) for i in range(spec.loading)]
        + [(f"Truck-{i + 1}", NodeKind.UNLOADING, None) for i in range(spec.trucks)]
    )
    anchors = _border(spec.columns, spec.rows)
    if len(stations) > len(anchors):
        raise ValueError(
            f"{len(stations)} stations do not fit on a {spec.columns}x{spec.rows} grid"
        )
    rng.shuffle(anchors)
    for (name, kind, pallet), (c, r) in zip(stations, anchors, strict=False):
        anchor = nodes[f"n{c}_{r}"]
        dx, dy = _outward(c, r, spec.columns, spec.rows)
        node = Node(name, kind, anchor.x + dx * 3.0, anchor.y + dy * 3.0, name=name, pallet=pallet)
        nodes[name] = node
        lane_id = f"l{len(lanes) + 1}"
        lanes[lane_id] = Lane(lane_id, name, anchor.id, (node.position, anchor.position), 1)
    return Warehouse(nodes=nodes, lanes=lanes, name=f"grid{spec.columns}x{spec.rows}-s{spec.seed}")


def _border(columns: int, rows: int) -> list[tuple[int, int]]:
    return [
        (c, r)
        for c in range(columns)
        for r in range(rows)
        if c in (0, columns - 1) or r in (0, rows - 1)
    ]


def _outward(c: int, r: int, columns: int, rows: int) -> tuple[int, int]:
    """A direction away from the grid, so a station's access lane crosses no other lane."""
    if r == 0:
        return (0, -1)
    if r == rows - 1:
        return (0, 1)
    return (-1, 0) if c == 0 else (1, 0)
