"""Floorplan -> lane graph (`Warehouse`), with the geometry the supervisor's safety model needs.

Steps: a roadmap of chains (corridor centres of the free space eroded by half the AGV's width
plus `MARGIN_M`, or the file's explicit lanes); every station joined by one straight access lane
to a junction on the roadmap (splitting a roadmap lane there); automatic roadmap lanes pulled
taut between their junctions inside that eroded space; then the graph is made simple,
node clear zones are sized from the lanes' geometry (`warehouse.clearance`), lanes too short to
hold one AGV clear of both end zones are contracted (junction-junction) or their station is
re-attached further away, and separation conflicts (corridors of lanes that share no node
overlapping, zones overlapping) are repaired by merging junctions, dropping a roadmap lane the
stations can do without or re-attaching a station, else refused with a `MapError`. Ids are
deterministic: stations keep their names, junctions become `n1..` and lanes `l1..` in
coordinate order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NoReturn

import networkx as nx
import shapely
import shapely.ops
from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry

from warehouse.access import attach_stations
from warehouse.agv import AGV, AgvSpec
from warehouse.clearance import (
    RADIUS_LIMIT_M,
    Conflict,
    LaneShape,
    conflicts,
    lane_direction,
    minimum_radius,
    smallest_angle,
)
from warehouse.draft import Draft
from warehouse.drawn import apply_rules
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan, StationMark
from warehouse.model import (
    ROOM_SLACK_M,
    Lane,
    Node,
    NodeKind,
    Warehouse,
    followers_fit,
    lane_capacity,
    lane_room_m,
)
from warehouse.model import Point as XY
from warehouse.radii import Radii
from warehouse.roadmap import SNAP_M, explicit_chains, pull_taut, skeleton_chains
from warehouse.rows import tight_rows
from warehouse.setback import set_back

MARGIN_M = 0.15
"""Extra clearance between a roadmap lane and any wall, beyond half the AGV's width."""
SIMPLIFY_M = 0.1
"""Lane simplification tolerance; smaller than MARGIN_M, so lanes stay clear of walls."""
ARC_SLACK_M = 0.005
"""Buffered corners are polygons a few millimetres inside the true arc: lanes pulled taut
against them keep this much more from walls, so still `MARGIN_M`."""
ATTEMPTS = 6
REACH_STEP_M = 0.5
"""How much longer a station's access lane is asked to be after an attempt failed."""
MIN_PULLED_ANGLE = math.radians(45)
SET_BACK_SLACK_M = 0.1
"""Corridor lanes are set back this much beyond the shortest access lane from stations."""
CROWDED_RADIUS_M = 1.6
"""A short link between two junctions is dropped (if the stations can do without it) rather
than contracted when the merged junction's zone would grow beyond this: its lanes would leave
it close together, every neighbouring lane would turn short and be contracted in turn."""
MERGE_LIMIT_M = 4.0
"""Two junctions whose lanes crowd each other are merged if at most this far apart."""


def build_warehouse(floorplan: Floorplan, agv: AgvSpec = AGV) -> Warehouse:
    """The lane graph of `floorplan`; `MapError` names the station or object that prevents it."""
    where = floorplan.source
    _check_station_kinds(floorplan)
    free = floorplan.free_space
    for mark in floorplan.stations:
        _check_station_place(mark, floorplan, free, agv)
    _check_same_floor(floorplan, free)
    first = minimum_radius(agv) * (1 + math.sqrt(2)) + agv.length_m + 2 * ROOM_SLACK_M  # a T
    if floorplan.lanes:
        chains = explicit_chains(floorplan.lanes, _rule_ends(floorplan))
    else:
        eroded = free.buffer(-(agv.width_m / 2 + MARGIN_M))
        chains = skeleton_chains(eroded)
        deeper = {
            name: row.depth_m + SET_BACK_SLACK_M
            for row in tight_rows(floorplan.stations)
            if math.isfinite(row.depth_m)
            for name in row.names
        }
        eroded = set_back(eroded, chains, floorplan.stations, first + SET_BACK_SLACK_M, deeper)
        chains = [c.simplify(SIMPLIFY_M) for c in skeleton_chains(eroded)]
    if not chains:
        raise MapError(where, "the free floor has no corridor wide enough for the AGV")
    reach = dict.fromkeys((mark.name for mark in floorplan.stations), first)
    radii = Radii(agv)
    for _attempt in range(ATTEMPTS):
        draft = Draft.from_chains(chains)
        clear = free.buffer(-agv.width_m / 2)
        shapely.prepare(clear)
        attach_stations(draft, floorplan, clear, reach, radii)
        if not floorplan.lanes:
            _pull_roads(draft, free, radii, agv)
        short = _settle(draft, clear, radii, where)
        if not short:
            warehouse = _freeze(draft, floorplan, radii)
            _check_reachable(warehouse, floorplan)
            return apply_rules(warehouse, floorplan)
        for name, move in short.items():
            reach[name] = max(
                reach[name] + REACH_STEP_M, min(move.needed, reach[name] + 3.0) + 0.05
            )
    name, move = next(iter(short.items()))
    mark = draft.stations[name]
    raise MapError(f"{where}, object {mark.object_no}", f"station {name} {move.reason}")


@dataclass(frozen=True)
class _Move:
    """A station to attach anew with an access lane of at least `needed` metres; `reason`
    completes "station X ..." in the error raised when no attempt succeeds."""

    needed: float
    reason: str


def _rule_ends(floorplan: Floorplan) -> list[XY]:
    """Drawn lane ends that must stay nodes: where lanes with other directions or capacities
    meet, or two one-way lanes meet head to head or tail to tail (merged into one lane, the
    built lane could only take one of their rules)."""
    ends: list[tuple[XY, tuple[bool | None, int | None], int]] = [
        ((float(x), float(y)), (rule.oneway, rule.capacity), role)
        for rule in floorplan.lane_rules
        for role, (x, y) in enumerate((rule.line.coords[0], rule.line.coords[-1]))
    ]
    keep = []
    for point, rule, _ in ends:
        meeting = [(r, role) for p, r, role in ends if math.dist(p, point) <= SNAP_M]
        rules = {r for r, _ in meeting}
        roles = [role for _, role in meeting]
        if len(rules) > 1 or (rule[0] and len(meeting) == 2 and roles[0] == roles[1]):
            keep.append(point)
    return keep


# --- stations ----------------------------------------------------------------------------
def _check_station_kinds(floorplan: Floorplan) -> None:
    for kind, label in (
        (NodeKind.LOADING, "loading station"),
        (NodeKind.UNLOADING, "unloading station (truck)"),
        (NodeKind.DOCK, "dock"),
    ):
        if not any(mark.kind == kind for mark in floorplan.stations):
            raise MapError(floorplan.source, f"no {label}: a warehouse needs at least one")


def _check_station_place(
    mark: StationMark, floorplan: Floorplan, free: BaseGeometry, agv: AgvSpec
) -> None:
    where = f"{floorplan.source}, object {mark.object_no}"
    point = Point(mark.x, mark.y)
    if not floorplan.floor.covers(point):
        raise MapError(
            where, f"station {mark.name} at ({mark.x:g}, {mark.y:g}) is outside the floor"
        )
    if floorplan.obstacles.intersects(point):
        raise MapError(
            where, f"station {mark.name} at ({mark.x:g}, {mark.y:g}) is inside a wall or obstacle"
        )
    gap = free.boundary.distance(point)
    if gap < minimum_radius(agv) - 1e-9:
        raise MapError(
            where,
            f"station {mark.name} is {gap:.2f} m from a wall; an AGV turning on the spot there "
            f"needs {minimum_radius(agv):.2f} m",
        )


# --- pulling the roadmap taut ----------------------------------------------------------------
def _pull_roads(draft: Draft, free: BaseGeometry, radii: Radii, agv: AgvSpec) -> None:
    """Pull every roadmap lane taut between its junctions (the corridor centres swing wide
    through open floor), keeping the wall margin and off the space parked vehicles need. A
    lane stays as it was where pulling would leave a lane at either end too short for its
    end zones, or would close the angle between lanes at either end below
    `MIN_PULLED_ANGLE`: lanes leaving a node closer together widen its zone."""
    space = free.buffer(-(agv.width_m / 2 + MARGIN_M + ARC_SLACK_M))
    parked = [Point(draft.pos[s]).buffer(2 * minimum_radius(agv)) for s in draft.stations]
    if parked:
        space = space.difference(shapely.union_all(parked))
    shapely.prepare(space)
    for edge, (a, b, line) in list(draft.edges.items()):
        if {a, b} & draft.stations.keys():
            continue
        fitting = _fitting_lanes(draft, (a, b), radii, agv)
        angles = _angles(draft, (a, b))
        draft.edges[edge] = (a, b, pull_taut(line, space))
        narrower = [
            after < min(before, MIN_PULLED_ANGLE)
            for before, after in zip(angles, _angles(draft, (a, b)), strict=True)
        ]
        if any(narrower) or not fitting <= _fitting_lanes(draft, (a, b), radii, agv):
            draft.edges[edge] = (a, b, line)


def _angles(draft: Draft, nodes: tuple[str, str]) -> list[float]:
    """The smallest angle between the lanes leaving each of `nodes`."""
    return [
        smallest_angle([lane_direction(draft.path_from(e, key)) for e in draft.incident(key)])
        for key in nodes
    ]


def _fitting_lanes(draft: Draft, nodes: tuple[str, str], radii: Radii, agv: AgvSpec) -> set[int]:
    """The lanes at `nodes` long enough to hold one AGV clear of both end zones."""
    return {
        e
        for node in nodes
        for e in draft.incident(node)
        if _room(
            draft, e, radii.at(draft, draft.edges[e][0]), radii.at(draft, draft.edges[e][1]), agv
        )
        >= 0
    }


def _room(draft: Draft, edge: int, radius_a: float, radius_b: float, agv: AgvSpec) -> float:
    """Spare length of `edge` beyond what one AGV needs between its end zones (< 0: short)."""
    coords = tuple(draft.edges.path(edge))
    return lane_room_m(coords, radius_a, radius_b, agv.length_m) - ROOM_SLACK_M


# --- making the graph simple, every lane long enough and every lane clear of the others ----
def _settle(draft: Draft, clear: BaseGeometry, radii: Radii, where: str) -> dict[str, _Move]:
    """Drop or contract short junction lanes and repair separation conflicts; return the stations
    whose access lane is too short or too close to another lane (to be attached anew)."""
    agv = radii.agv
    for _ in range(4 * len(draft.edges) + 10):
        _make_simple(draft, agv, radii)
        radius = radii.of(draft)
        rooms = {
            e: _room(draft, e, radius[a], radius[b], agv) for e, (a, b, _) in draft.edges.items()
        }
        short = sorted((room, edge) for edge, room in rooms.items() if room < 0)
        junction_lanes = [
            edge
            for _, edge in short
            if not ({draft.edges[edge][0], draft.edges[edge][1]} & draft.stations.keys())
        ]
        if junction_lanes:
            edge = junction_lanes[0]
            a, b, _ = draft.edges[edge]
            keep = a if len(draft.incident(a)) >= len(draft.incident(b)) else b
            merged = draft.copy()
            merged.contract(edge, keep, clear)
            if radii.at(merged, keep) > CROWDED_RADIUS_M and _droppable(draft, edge):
                del draft.edges[edge]  # contracting would pile the lanes onto one crowded node
            else:
                draft.__dict__.update(merged.__dict__)
            continue
        result: dict[str, _Move] = {}
        for room, edge in short:
            a, b, line = draft.edges[edge]
            station = a if a in draft.stations else b
            needed = line.length - room
            result[station] = _Move(
                needed, f"is too close to the corridor: its access lane needs {needed:.2f} m"
            )
        if result:
            return result
        found = _conflicts(draft, radius, agv)
        if not found:
            return {}
        moved = _repair(draft, found[0], clear, agv, where)
        if moved:
            return moved
    raise MapError(where, "the lane graph does not settle: lanes keep getting too short")


def _conflicts(draft: Draft, radius: dict[str, float], agv: AgvSpec) -> list[Conflict]:
    used = {k for a, b, _ in draft.edges.values() for k in (a, b)}
    lanes = {
        str(edge): LaneShape(a, b, tuple(draft.edges.path(edge)))
        for edge, (a, b, _) in draft.edges.items()
    }
    positions = {k: draft.pos[k] for k in sorted(used)}
    return conflicts(positions, radius, lanes, set(draft.stations) & used, agv)


def _repair(
    draft: Draft, conflict: Conflict, clear: BaseGeometry, agv: AgvSpec, where: str
) -> dict[str, _Move]:
    """Remove one conflict: move a station's access lane (returned, the caller re-attaches),
    merge two junctions, or drop a roadmap lane the graph can do without."""
    if conflict.kind == "zones":
        return _repair_zones(draft, conflict.first, conflict.second, clear, agv)
    if conflict.kind == "station":
        return _move_station(draft, conflict.first, conflict.where, agv)
    if conflict.kind == "turning":
        node = conflict.second
        raise MapError(
            where,
            f"no clear zone fits the lanes at ({_xy(draft.pos[node])}): they meet there at "
            f"too sharp an angle for a zone of at most {RADIUS_LIMIT_M:g} m; widen the floor "
            "there or move the obstacle that makes the passages meet at a sharp angle",
        )
    first, second = int(conflict.first), int(conflict.second)
    for edge in (first, second):
        a, b, _ = draft.edges[edge]
        for station in (a, b):
            if station in draft.stations:
                return _move_station(draft, station, conflict.where, agv)
    if _merge_ends(draft, first, second, clear):
        return {}
    for edge in sorted((first, second), key=lambda e: (draft.edges[e][2].length, e)):
        if _droppable(draft, edge):
            del draft.edges[edge]
            return {}
    raise MapError(
        where,
        f"two corridors near ({_xy(conflict.where)}) are too close for two AGVs to pass "
        "and the lane graph cannot do without either: AGVs on two lanes need "
        f"{2 * minimum_radius(agv):.2f} m between the lanes' centre lines; widen the obstacle "
        "between the passages there or close one of them off with a wall",
    )


def _repair_zones(
    draft: Draft, one: str, two: str, clear: BaseGeometry, agv: AgvSpec
) -> dict[str, _Move]:
    for station in (one, two):
        if station in draft.stations:
            return _move_station(draft, station, draft.pos[station], agv)
    joining = [e for e in draft.incident(one) if two in draft.edges[e][:2]]
    if not joining:
        joining = [draft.add_edge(one, two, LineString([draft.pos[one], draft.pos[two]]))]
    keep = one if len(draft.incident(one)) >= len(draft.incident(two)) else two
    draft.contract(joining[0], keep, clear)
    return {}


def _move_station(
    draft: Draft, station: str, near: tuple[float, float], agv: AgvSpec
) -> dict[str, _Move]:
    (edge,) = draft.incident(station)
    reason = (
        f"cannot be joined without crowding the lanes near ({_xy(near)}): an AGV on its "
        "access lane or parked there would touch one on another lane"
    )
    return {station: _Move(draft.edges[edge][2].length + agv.slot_m, reason)}


def _merge_ends(draft: Draft, first: int, second: int, clear: BaseGeometry) -> bool:
    """Two lanes leaving two nearby junctions: contract the lane joining the junctions."""
    ends_one, ends_two = set(draft.edges[first][:2]), set(draft.edges[second][:2])
    joining = [
        e
        for e, (a, b, _) in draft.edges.items()
        if e not in (first, second)
        and ((a in ends_one and b in ends_two) or (b in ends_one and a in ends_two))
        and not {a, b} & draft.stations.keys()
        and draft.edges[e][2].length <= MERGE_LIMIT_M
    ]
    if not joining:
        return False
    edge = min(joining, key=lambda e: (draft.edges[e][2].length, e))
    a, b, _ = draft.edges[edge]
    keep = a if len(draft.incident(a)) >= len(draft.incident(b)) else b
    draft.contract(edge, keep, clear)
    return True


def _droppable(draft: Draft, edge: int) -> bool:
    """Without `edge` every station still reaches the stations it reached before (a dead
    end is droppable)."""
    if {draft.edges[edge][0], draft.edges[edge][1]} & draft.stations.keys():
        return False
    return _station_groups(draft, None) == _station_groups(draft, edge)


def _station_groups(draft: Draft, without: int | None) -> set[frozenset[str]]:
    graph = nx.MultiGraph()
    graph.add_nodes_from(draft.stations)
    graph.add_edges_from((a, b) for e, (a, b, _) in draft.edges.items() if e != without)
    return {
        frozenset(group & draft.stations.keys()) for group in nx.connected_components(graph)
    } - {frozenset()}


def _xy(point: tuple[float, float]) -> str:
    return f"{point[0]:.2f}, {point[1]:.2f}"


def _make_simple(draft: Draft, agv: AgvSpec, radii: Radii) -> None:
    """Split loops and parallel lanes with intermediate nodes so two nodes share one lane;
    where the pieces would be too short to hold an AGV, drop the longer duplicate instead."""
    radius = radii.of(draft)
    seen: set[frozenset[str]] = set()
    for edge in sorted(draft.edges, key=lambda e: (draft.edges[e][2].length, e)):
        a, b, line = draft.edges[edge]
        ends = frozenset((a, b))
        if a != b and ends not in seen:
            seen.add(ends)
            continue
        pieces = 3 if a == b else 2
        piece = max(radius[a], radius[b]) + minimum_radius(agv) + agv.slot_m + 0.3
        if line.length < pieces * piece:
            del draft.edges[edge]
            continue
        first = draft.split(edge, line.length / pieces)
        if pieces == 3:
            tail = max(draft.incident(first))
            draft.split(tail, draft.edges[tail][2].length / 2)


# --- freezing -------------------------------------------------------------------------------
def _freeze(draft: Draft, floorplan: Floorplan, radii: Radii) -> Warehouse:
    radius = {k: math.ceil(r * 1000) / 1000 for k, r in radii.of(draft).items()}
    used = {k for a, b, _ in draft.edges.values() for k in (a, b)}
    junctions = sorted(
        (k for k in draft.pos if k not in draft.stations and k in used),
        key=lambda k: (round(draft.pos[k][0], 6), round(draft.pos[k][1], 6)),
    )
    ids = {key: f"n{i}" for i, key in enumerate(junctions, start=1)}
    ids.update({name: name for name in draft.stations})
    nodes: dict[str, Node] = {}
    for key, node_id in ids.items():
        mark = draft.stations.get(key)
        x, y = draft.pos[key]
        nodes[node_id] = Node(
            id=node_id,
            kind=mark.kind if mark else NodeKind.INTERSECTION,
            x=x,
            y=y,
            name=mark.name if mark else None,
            pallet=mark.pallet if mark else None,
            radius_m=radius[key],
        )
    lanes: dict[str, Lane] = {}
    ordered = sorted(
        draft.edges.values(),
        key=lambda e: (round(e[2].centroid.x, 6), round(e[2].centroid.y, 6), e[2].length),
    )
    for i, (a, b, line) in enumerate(ordered, start=1):
        geometry = tuple((float(x), float(y)) for x, y in line.coords)
        lanes[f"l{i}"] = Lane(
            id=f"l{i}",
            a=ids[a],
            b=ids[b],
            geometry=geometry,
            capacity=_capacity(geometry, radius[a], radius[b], radii.agv),
        )
    return Warehouse(nodes=nodes, lanes=lanes, name=_name(floorplan.source))


def _capacity(geometry: tuple[XY, ...], radius_a: float, radius_b: float, agv: AgvSpec) -> int:
    """Slots between the end zones; one where a sharp bend brings a follower too close."""
    if not followers_fit(geometry, agv.slot_m, 2 * agv.half_diagonal_m):
        return 1
    return lane_capacity(LineString(geometry).length, radius_a, radius_b, agv.slot_m)


def _name(source: str) -> str:
    return source.replace("\\", "/").rsplit("/", 1)[-1].rsplit(".", 1)[0] or "warehouse"


def _check_same_floor(floorplan: Floorplan, free: BaseGeometry) -> None:
    """Walls that cut the floor in two leave no way between its parts, whatever lanes are
    built: say so first, before a station in the other part fails to find a lane of its own."""
    parts = list(shapely.get_parts(free))
    if len(parts) < 2:
        return
    where = {mark.name: _part_of(parts, mark) for mark in floorplan.stations}
    docks = [m for m in floorplan.stations if m.kind is NodeKind.DOCK]
    for dock in docks:
        for mark in sorted(floorplan.stations, key=lambda m: m.name):
            if where[mark.name] != where[dock.name]:
                _unreachable(floorplan, mark, dock)


def _part_of(parts: list[BaseGeometry], mark: StationMark) -> int:
    point = Point(mark.x, mark.y)
    return min(range(len(parts)), key=lambda k: parts[k].distance(point))


def _unreachable(floorplan: Floorplan, mark: StationMark, dock: StationMark) -> NoReturn:
    raise MapError(
        f"{floorplan.source}, object {mark.object_no}",
        f"station {mark.name} is not reachable from dock {dock.name} (object {dock.object_no})",
    )


def _check_reachable(warehouse: Warehouse, floorplan: Floorplan) -> None:
    component = {
        node: index
        for index, nodes in enumerate(nx.connected_components(warehouse.graph))
        for node in nodes
    }
    marks = {mark.name: mark for mark in floorplan.stations}
    for dock in warehouse.docks:
        for mark in sorted(floorplan.stations, key=lambda m: m.name):
            if component[mark.name] != component[dock.id]:
                _unreachable(floorplan, mark, marks[dock.id])
