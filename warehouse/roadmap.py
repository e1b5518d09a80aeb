"""Corridor-centre roadmaps as chains: polylines that meet only at their end points.

`skeleton_chains` finds the centres of the corridors automatically: the Voronoi diagram of
densely sampled boundary points of the (eroded) free space approximates its medial axis; edges
that lie inside the free space are kept, short dangling spurs (toward corners) are pruned and
degree-2 runs are merged into chains. `explicit_chains` does the same noding for lanes drawn in
the file. The lane-graph builder turns chains into lanes and, since corridor centres swing wide
through open floor, pulls them taut with `pull_taut`.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry

SAMPLE_SPACING_M = 0.25
"""Boundary sampling for the Voronoi skeleton; finer costs time, coarser bends corridors."""
SPUR_LENGTH_M = 2.5
"""Dead ends shorter than this are artefacts of room corners, not corridors."""
SNAP_M = 0.3
"""Explicit lane end points closer than this are one node."""
PULL_PASSES = 400
"""Bound on the passes of one `pull_taut` round; each slides every corner by about one piece."""
PULL_ROUNDS = 4
"""At most this many `pull_taut` rounds; the first removes the swings, the rest tighten."""


def skeleton_chains(space: BaseGeometry) -> list[LineString]:
    """Chains along the medial axis of `space` (a polygon or multipolygon)."""
    if space.is_empty:
        return []
    points = shapely.get_coordinates(shapely.segmentize(space.boundary, SAMPLE_SPACING_M))
    edges = _voronoi_edges(points)
    shapely.prepare(space)
    inside = edges[shapely.contains_properly(space, edges)]
    return _prune_spurs(_merge(list(inside)), space)


def _voronoi_edges(points: np.ndarray) -> np.ndarray:
    """The Voronoi diagram's edges as two-point lines, each once: the sides of its cells.

    GEOS's `only_edges` answer is the same diagram, but it clips the edges against the
    envelope with a full overlay that nodes every segment: 1.2-1.8 s of a 150 m hall's 3.4 s
    build, against about 0.1 s for the cells. Each inner side belongs to two cells; the first
    copy, in the cells' order, is kept.
    """
    cells = shapely.get_parts(shapely.voronoi_polygons(shapely.MultiPoint(points)))
    # a cell is convex, so its coordinates are those of its exterior ring alone
    coords, ring = shapely.get_coordinates(cells, return_index=True)
    same_ring = ring[1:] == ring[:-1]
    sides = np.stack([coords[:-1][same_ring], coords[1:][same_ring]], axis=1)
    # the two cells of a side may place its ends a rounding error apart: compare at 1 um
    ends = np.round(sides, 6)
    backwards = (ends[:, 0, 0] > ends[:, 1, 0]) | (
        (ends[:, 0, 0] == ends[:, 1, 0]) & (ends[:, 0, 1] > ends[:, 1, 1])
    )
    undirected = np.where(backwards[:, None, None], ends[:, ::-1], ends).reshape(-1, 4)
    return shapely.linestrings(sides[_first_copies(undirected)])


def _first_copies(rows: np.ndarray) -> np.ndarray:
    """Indices of the first copy of each distinct row, ascending: `np.unique(rows, axis=0,
    return_index=True)` without its sort of the rows as records, about twice as slow."""
    order = np.lexsort(rows.T[::-1])  # stable: each run of equal rows starts at its first copy
    ordered = rows[order]
    starts = np.ones(len(rows), dtype=bool)
    starts[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    return np.sort(order[starts])


def explicit_chains(
    lanes: tuple[BaseGeometry, ...], keep: list[tuple[float, float]] | None = None
) -> list[LineString]:
    """Drawn lanes noded at crossings, end points snapped within `SNAP_M` to other ends or
    onto other lanes (a T drawn slightly short still joins); chains are also cut where they
    pass within `SNAP_M` of a point of `keep` (drawn ends that must stay nodes)."""
    if not lanes:
        return []
    ends = np.array([c for line in lanes for c in (line.coords[0], line.coords[-1])])
    snapped = [_snap_ends(line, ends) for line in lanes]
    result = []
    for index, line in enumerate(snapped):
        others = shapely.union_all(snapped[:index] + snapped[index + 1 :])
        result.append(_snap_onto(line, others))
    chains = _merge(list(shapely.get_parts(shapely.union_all(result))))
    return [piece for chain in chains for piece in _cut_at(chain, keep or [])]


def _cut_at(chain: LineString, points: list[tuple[float, float]]) -> list[LineString]:
    """`chain` cut at the inner vertex nearest each of `points` within `SNAP_M`."""
    coords = shapely.get_coordinates(chain)
    if not points or len(coords) < 3:
        return [chain]
    inner = coords[1:-1]
    near = set()
    for point in points:
        gaps = np.linalg.norm(inner - np.array(point), axis=1)
        if gaps.min() <= SNAP_M:
            near.add(int(np.argmin(gaps)) + 1)
    cuts = [0, *sorted(near), len(coords) - 1]
    return [LineString(coords[i : j + 1]) for i, j in zip(cuts, cuts[1:], strict=False)]


def _snap_ends(line: BaseGeometry, ends: np.ndarray) -> LineString:
    coords = [tuple(c) for c in line.coords]
    for index in (0, -1):
        near = ends[np.linalg.norm(ends - np.array(coords[index]), axis=1) <= SNAP_M]
        first = near[np.lexsort((near[:, 1], near[:, 0]))][0]
        coords[index] = (float(first[0]), float(first[1]))
    return LineString(coords)


def _snap_onto(line: LineString, others: BaseGeometry) -> LineString:
    coords = list(line.coords)
    if others.is_empty:
        return line
    for index in (0, -1):
        end = shapely.Point(coords[index])
        if 0 < others.distance(end) <= SNAP_M:
            target = shapely.ops.nearest_points(others, end)[0]
            if index == 0:
                coords.insert(0, (target.x, target.y))
            else:
                coords.append((target.x, target.y))
    return LineString(coords)


def _merge(pieces: list[BaseGeometry]) -> list[LineString]:
    if not pieces:
        return []
    merged = shapely.line_merge(shapely.union_all(pieces))
    return [line for line in shapely.get_parts(merged) if line.length > 1e-9]


def _prune_spurs(chains: list[LineString], space: BaseGeometry) -> list[LineString]:
    """Drop dead ends shorter than `SPUR_LENGTH_M` or than 1.5 x the corridor half-width at
    their junction: those run into room corners, not along corridors."""
    boundary = space.boundary
    while True:
        degree: dict[tuple[float, float], int] = defaultdict(int)
        for chain in chains:
            degree[chain.coords[0]] += 1
            degree[chain.coords[-1]] += 1
        keep = [c for c in chains if not _is_spur(c, degree, boundary)]
        if len(keep) == len(chains):
            return chains
        chains = _merge(keep)


def _is_spur(
    chain: LineString, degree: dict[tuple[float, float], int], boundary: BaseGeometry
) -> bool:
    first, last = chain.coords[0], chain.coords[-1]
    if min(degree[first], degree[last]) != 1 or max(degree[first], degree[last]) < 3:
        return False
    junction = first if degree[first] >= 3 else last
    half_width = boundary.distance(shapely.Point(junction))
    return bool(chain.length < max(SPUR_LENGTH_M, 1.5 * half_width))


def pull_taut(chain: LineString, space: BaseGeometry) -> LineString:
    """`chain` shortened while keeping its ends and its way round the obstacles. The chain is
    cut into `SAMPLE_SPACING_M` pieces; then, pass after pass, every other corner whose
    triangle with its two neighbours lies in `space` is cut off (the straighter line can be
    swept onto the old one without crossing an obstacle), so corners slide toward the
    obstacles they wrap. Long cuts leave no points to slide along, so the result is cut into
    pieces again, for `PULL_ROUNDS` rounds or until it stops getting shorter."""
    line = chain
    for _ in range(PULL_ROUNDS):
        pulled = _cut_corners(
            shapely.get_coordinates(shapely.segmentize(line, SAMPLE_SPACING_M)), space
        )
        if pulled.length > line.length - 1e-3:
            return pulled if pulled.length < line.length else line
        line = pulled
    return line


def _cut_corners(points: np.ndarray, space: BaseGeometry) -> LineString:
    for _ in range(PULL_PASSES):
        if len(points) < 3:
            break
        triangles = shapely.polygons(
            np.stack([points[:-2], points[1:-1], points[2:], points[:-2]], axis=1)
        )
        corner = shapely.area(triangles) > 1e-9
        removable = np.zeros(len(triangles), dtype=bool)
        removable[corner] = shapely.covers(space, triangles[corner])
        drop = np.zeros(len(points), dtype=bool)
        for index in np.flatnonzero(removable) + 1:
            drop[index] = not drop[index - 1]
        if not drop.any():
            break
        points = points[~drop]
    return LineString(points).simplify(0.0)
