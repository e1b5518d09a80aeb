"""Stations drawn on a lane (or so close that a vehicle parked there would stand in it).

A station must stay a leaf, so the lane cannot run on through it. The lane is split at the
point nearest the station: the first `reach` metres of one side become the station's access
lane (the station joined to it by a short link), a new junction there, the other side ends
short of the station as a stub, far enough that a
vehicle parked at the station keeps out of the stub's corridor. A side is only cut off when the
roadmap stays in one piece without the lane running through; stubs no station uses are
dropped once every station is joined (`drop_stubs`).
"""

from __future__ import annotations

import networkx as nx
import shapely
import shapely.ops
from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry

from warehouse.agv import AgvSpec
from warehouse.clearance import minimum_radius
from warehouse.draft import Draft, multi_lines
from warehouse.floorplan import StationMark

STUB_MIN_M = 0.3
"""A cut-off side shorter than this is not kept as a stub."""
LINK_MIN_M = 1e-3
"""A station closer than this to the lane is on it: no link from the station to the lane."""


def split_at_station(
    draft: Draft,
    mark: StationMark,
    clear: BaseGeometry,
    lengths: tuple[float, float],
    agv: AgvSpec,
    stubs: set[str],
    others: list[Point],
    lonely: bool,
) -> bool:
    """Split the nearest roadmap lane within `within` of the station there; the station takes
    a side that gives it an access lane of at least `reach`: one along which no other station
    stands first (a station further along it could only be joined by stranding this one),
    the shorter first; with `lonely` only such a side. `lengths` is (reach, within).
    New stub ends are added to `stubs`. False if no lane is near or every cut splits the
    roadmap."""
    reach, within = lengths
    here = Point(mark.x, mark.y)
    near = sorted(
        (line.distance(here), edge)
        for edge, (a, b, line) in draft.edges.items()
        if not {a, b} & draft.stations.keys()
    )
    for distance, edge in near:
        if distance > within:
            return False
        sides = _sides(draft, edge, here, reach, others, 2 * minimum_radius(agv))
        for crowded, _, side in sides:
            if lonely and crowded:
                continue
            if _cut(draft, mark, (edge, side), clear, reach, agv, stubs):
                return True
    return False


def _sides(
    draft: Draft, edge: int, here: Point, reach: float, others: list[Point], near: float
) -> list[tuple[int, float, str]]:
    """(stations along it, length, end node) of each side long enough, fewest stations and
    shortest first."""
    a, b, line = draft.edges[edge]
    foot = line.project(here)
    parts = {
        b: shapely.ops.substring(line, foot, line.length),
        a: shapely.ops.substring(line, 0.0, foot),
    }
    crowded = {
        end: sum(1 for point in others if part.distance(point) < near)
        for end, part in parts.items()
    }
    fitting = [end for end, part in parts.items() if part.length >= reach]
    return sorted((crowded[end], parts[end].length, end) for end in fitting)


def _cut(
    draft: Draft,
    mark: StationMark,
    where: tuple[int, str],
    clear: BaseGeometry,
    reach: float,
    agv: AgvSpec,
    stubs: set[str],
) -> bool:
    """Cut lane `where[0]` at the station, which takes the side toward node `where[1]`."""
    edge, side = where
    a, b, line = draft.edges[edge]
    here = (mark.x, mark.y)
    foot = line.project(Point(here))
    other = a if side == b else b
    if not _stays_whole(draft, edge, other):
        return False
    forward = side == b
    access = shapely.ops.substring(line, foot, line.length if forward else 0.0)
    link = LineString([here, access.coords[0]])
    others = multi_lines([ln for e, (_, _, ln) in draft.edges.items() if e != edge])
    if link.length > LINK_MIN_M and (not clear.covers(link) or shapely.intersects(others, link)):
        return False
    del draft.edges[edge]
    keep_away = 2 * minimum_radius(agv) + 0.05
    stub_end = foot - keep_away if forward else foot + keep_away
    stub_length = stub_end if forward else line.length - stub_end
    if stub_length >= STUB_MIN_M:
        stub = shapely.ops.substring(line, 0.0 if forward else line.length, stub_end)
        end = draft.new_node(stub.coords[-1])
        stubs.add(end)
        draft.add_edge(other, end, stub)
    end = side
    along = max(reach - link.length, STUB_MIN_M)
    if access.length > along + STUB_MIN_M:
        rest = shapely.ops.substring(access, along, access.length)
        access = shapely.ops.substring(access, 0.0, along)
        end = draft.new_node(access.coords[-1])
        draft.add_edge(end, side, rest)
    coords = [here] if link.length > LINK_MIN_M else []
    coords += [(float(x), float(y)) for x, y in access.coords]
    draft.add_edge(draft.add_station(mark), end, LineString(coords))
    return True


def _stays_whole(draft: Draft, edge: int, other: str) -> bool:
    """Without `edge`, the end the station keeps leads on, and `other` (the stub's end) is
    left with no lane or still reaches it: nothing else hangs on the cut-off side alone."""
    a, b, _ = draft.edges[edge]
    graph = nx.MultiGraph()
    graph.add_edges_from((u, v) for e, (u, v, _) in draft.edges.items() if e != edge)
    side = b if other == a else a
    if not graph.has_node(side):
        return False
    return not graph.has_node(other) or bool(nx.has_path(graph, other, side))


def drop_stubs(draft: Draft, stubs: set[str]) -> None:
    """Remove stubs that lead to no station, and junctions left with no lane."""
    for end in sorted(stubs):
        while end in draft.pos and end not in draft.stations and len(draft.incident(end)) == 1:
            (edge,) = draft.incident(end)
            a, b, _ = draft.edges.pop(edge)
            del draft.pos[end]
            end = b if a == end else a
            if draft.incident(end):
                break
