"""Access lanes: joining each station to the roadmap as a leaf with one straight lane.

Tried in order: a corridor that dead-ends at the station becomes its access lane; else the
nearest junction or roadmap point at least `reach` away that the station sees along a clear
straight segment meeting the roadmap at `MIN_ACCESS_ANGLE` or more; else a new junction beside
the corridor with the roadmap lane bent through it. An access lane keeps two corridor
half-widths (`warehouse.clearance`) from every lane it does not join and from other stations,
so vehicles on it, or parked at either station, never touch vehicles elsewhere.
"""

from __future__ import annotations

import itertools
import math
import re
from typing import Any

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry

from warehouse.agv import AgvSpec
from warehouse.clearance import lane_direction, minimum_radius, smallest_angle
from warehouse.draft import Draft, multi_lines
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan, StationMark
from warehouse.model import ROOM_SLACK_M, lane_room_m
from warehouse.model import Point as XY
from warehouse.onlane import drop_stubs, split_at_station
from warehouse.radii import Radii
from warehouse.roadmap import SNAP_M
from warehouse.rows import BAY_GAP_M, JUNCTION_GAP_M, Row, tight_rows
from warehouse.slide import slide_junction

CANDIDATE_STEP_M = 0.25
FINE_STEP_M = 0.05
SLIDE_STEP_M = 0.2
SQUARE_ENOUGH = math.radians(12)
"""A bay leaning less than this off square is as good as square (no junction is slid for it)."""
FINE_SPAN_M = 2.0
MIN_ACCESS_ANGLE = math.radians(45)
NEAR_LANES_M = 6.0
"""Bays are looked for first on the lanes at most this much further than `reach` from the
station (where nearly every station finds one), then on all lanes."""
DEAD_END_SNAP_M = 1.5
"""A station this close to the dead end of an automatic corridor takes that corridor over."""


def attach_stations(
    draft: Draft,
    floorplan: Floorplan,
    clear: BaseGeometry,
    reach: dict[str, float],
    radii: Radii,
) -> None:
    """Join every station (in `_attach_order`, for determinism; if one finds no bay, again with
    the stations nearest a cross aisle's junction first, `_junction_owners`, then with every
    kind's stations in reverse order: a row of docks drifting aslant from one end may fit
    from the other); the error is the first order's. `reach[name]` is the least access-lane
    length the builder asks for, raised when a junction's zone turns out large."""
    rows = tight_rows(floorplan.stations)
    marks = _fanned(sorted(floorplan.stations, key=_attach_order), rows)
    owners = _junction_owners(draft, marks, rows)
    kinds = dict.fromkeys(mark.kind for mark in marks)
    orders = [
        marks,
        [m for m in marks if m.name in owners] + [m for m in marks if m.name not in owners],
        [m for kind in kinds for m in reversed(marks) if m.kind == kind],  # rows from the end
    ]
    errors: list[MapError] = []
    for order in [o for i, o in enumerate(orders) if o not in orders[:i]]:
        trial = draft.copy()
        try:
            _attach_all(trial, floorplan, clear, reach, radii, (order, rows))
        except MapError as error:
            errors.append(error)
            continue
        draft.__dict__.update(trial.__dict__)
        return
    raise errors[0]


def _attach_all(
    draft: Draft,
    floorplan: Floorplan,
    clear: BaseGeometry,
    reach: dict[str, float],
    radii: Radii,
    order: tuple[list[StationMark], list[Row]],
) -> None:
    """Join the stations in `order[0]`; the first that finds no bay raises `MapError`."""
    marks, rows = order
    agv = radii.agv
    snap = SNAP_M if floorplan.lanes else DEAD_END_SNAP_M
    stubs: set[str] = set()
    on_lane = 2 * minimum_radius(agv)
    for mark in marks:
        here = reach[mark.name]
        if _take_over_dead_end(draft, mark, clear, snap, here):
            continue
        others = [Point(m.x, m.y) for m in marks if m is not mark]
        if (
            floorplan.lanes
            and not _on_one_way(mark, floorplan, on_lane)
            and split_at_station(draft, mark, clear, (here, on_lane), agv, stubs, others, True)
        ):
            continue
        try:
            _attach(draft, mark, clear, others, here, radii, (floorplan.source, rows))
        except MapError:
            if not split_at_station(draft, mark, clear, (here, here), agv, stubs, others, False):
                raise
    drop_stubs(draft, stubs)


def _on_one_way(mark: StationMark, floorplan: Floorplan, within: float) -> bool:
    """The station stands on a lane drawn one-way: cutting the lane there would end its one
    way in a dead end, so the lane is bent off the station (a bay) before it is cut."""
    here = Point(mark.x, mark.y)
    return any(rule.oneway and rule.line.distance(here) < within for rule in floorplan.lane_rules)


def _junction_owners(draft: Draft, marks: list[StationMark], rows: list[Row]) -> set[str]:
    """The station nearest each plain junction (a cross aisle meeting the corridor), if within
    two junction gaps: joined first, it takes the junction over, so its neighbours in a row of
    docks keep square bays. Joined in row order, the dock before such a junction may lean off
    it and push every later dock further aslant until one finds no bay."""
    in_rows = {name for row in rows for name in row.names}
    best: dict[str, tuple[float, str]] = {}
    for key in draft.pos:
        if not _plain_junction(draft, key):
            continue
        for mark in marks:
            gap = math.dist(draft.pos[key], (mark.x, mark.y))
            if mark.name not in in_rows and gap < min(
                2 * JUNCTION_GAP_M, best.get(key, (math.inf,))[0]
            ):
                best[key] = (gap, mark.name)
    return {name for _, name in best.values()}


def _fanned(marks: list[StationMark], rows: list[Row]) -> list[StationMark]:
    """`marks` with each tight row's stations, in the places the row takes, joined from its
    middle outward (`warehouse.rows`)."""
    by_name = {mark.name: mark for mark in marks}
    result = list(marks)
    for row in rows:
        places = sorted(i for i, mark in enumerate(result) if mark.name in row.names)
        for place, name in zip(places, row.middle_out(), strict=True):
            result[place] = by_name[name]
    return result


def _attach_order(mark: StationMark) -> tuple[str, list[tuple[int, int, str]]]:
    """Kind, then name with its numbers compared as numbers: Dock-2 before Dock-10, so a row of
    docks is joined one neighbour after the other."""
    parts = re.findall(r"(\d+)|(\D+)", mark.name)
    return (str(mark.kind), [_number_key(d) if d else (-1, 0, t) for d, t in parts])


def _number_key(digits: str) -> tuple[int, int, str]:
    """A run of digits ordered as its number, without int(): a name may carry thousands."""
    significant = digits.lstrip("0")
    return (0, len(significant), significant)


def _take_over_dead_end(
    draft: Draft, mark: StationMark, clear: BaseGeometry, snap: float, reach: float
) -> bool:
    """A dead-end lane passing within `snap` of the station becomes its access lane from the
    point nearest the station on (the stub beyond it, toward a room corner, is dropped): all
    of the rest if it leads on to other roadmap lanes, else (a lone corridor) `reach` metres."""
    here = (mark.x, mark.y)
    station = Point(here)
    ends = [
        (key, draft.incident(key)[0])
        for key in draft.pos
        if key not in draft.stations and len(draft.incident(key)) == 1
    ]
    ends.sort(key=lambda ke: (draft.edges[ke[1]][2].distance(station), ke[0]))
    for key, edge in ends:
        a, b, line = draft.edges[edge]
        if line.distance(station) > snap:
            return False
        far = b if a == key else a
        path = LineString(draft.path_from(edge, key))
        start = path.project(station)
        foot = path.interpolate(start)
        if a == b or far in draft.stations or path.length - start < reach:
            continue
        link = LineString([here, (foot.x, foot.y)]) if foot.distance(station) > 1e-6 else None
        if link is not None and not _clear_link(draft, edge, link, clear):
            continue
        onward = [
            e
            for e in draft.incident(far)
            if e != edge and not {draft.edges[e][0], draft.edges[e][1]} & draft.stations.keys()
        ]
        stop = path.length
        if not onward:
            if path.length - start < 2 * reach:
                continue
            stop = start + reach
        rest = shapely.ops.substring(path, start, stop)
        coords = [(float(x), float(y)) for x, y in rest.coords]
        del draft.edges[edge]
        del draft.pos[key]
        if stop < path.length:
            far = draft.new_node(coords[-1])
            draft.add_edge(
                far, b if a == key else a, shapely.ops.substring(path, stop, path.length)
            )
        draft.add_edge(draft.add_station(mark), far, LineString([here, *coords]))
        return True
    return False


def _clear_link(draft: Draft, edge: int, link: LineString, clear: BaseGeometry) -> bool:
    others = multi_lines([line for e, (_, _, line) in draft.edges.items() if e != edge])
    return bool(clear.covers(link) and not shapely.intersects(others, link))


def _attach(
    draft: Draft,
    mark: StationMark,
    clear: BaseGeometry,
    others: list[Point],
    reach: float,
    radii: Radii,
    context: tuple[str, list[Row]],
) -> None:
    where, rows = context
    agv = radii.agv
    origin = np.array([mark.x, mark.y])
    lines = multi_lines([line for _, _, line in draft.edges.values()])
    zones = (
        shapely.multipolygons(shapely.buffer(others, 2 * minimum_radius(agv))) if others else None
    )
    if _square_bay_by_sliding(draft, mark, clear, zones, reach, radii):
        return
    shapely.prepare(lines)
    station = Point(mark.x, mark.y)
    tried = -math.inf
    for within in (reach + NEAR_LANES_M, math.inf):
        points, targets = _candidates(draft, station, within + 1.0)  # 1 m: rounding aside
        distance = np.linalg.norm(points - origin, axis=1)
        nearest_first = np.argsort(distance, kind="stable")
        near = distance[nearest_first]
        order = nearest_first[(near >= reach) & (near > tried) & (near <= within)].tolist()
        for start in range(0, len(order), 64):
            batch = order[start : start + 64]
            segments = shapely.linestrings([[origin, points[i]] for i in batch])
            approach = shapely.linestrings(
                [[origin, origin + (points[i] - origin) * (1 - 0.02 / distance[i])] for i in batch]
            )
            ok = ~shapely.intersects(lines, approach)
            if zones is not None:
                ok[ok] = ~shapely.intersects(zones, approach[ok])
            ok[ok] = shapely.covers(clear, segments[ok])  # the costly test, only where still open
            for i, good, segment in zip(batch, ok, segments, strict=True):
                if (
                    good
                    and _angle_ok(draft, targets[i], origin, points[i])
                    and _apart(draft, targets[i], segment, agv)
                    and _room_ok(draft, targets[i], (mark.x, mark.y), radii)
                ):
                    _connect(draft, mark, targets[i])
                    return
        tried = within
    if _attach_by_detour(draft, mark, clear, others, reach, radii):
        return
    nearest = lines.distance(Point(mark.x, mark.y)) if draft.edges else math.inf
    raise MapError(
        f"{where}, object {mark.object_no}",
        f"station {mark.name} at ({mark.x:g}, {mark.y:g}) cannot be joined to the lanes: no "
        f"clear straight access lane of at least {reach:.2f} m that keeps "
        f"{2 * minimum_radius(agv):.2f} m from other lanes and stations (the nearest lane is "
        f"{nearest:.2f} m away); {_remedy(mark, clear, others, (nearest, reach), rows)}",
    )


def _remedy(
    mark: StationMark,
    clear: BaseGeometry,
    others: list[Point],
    distances: tuple[float, float],
    rows: list[Row],
) -> str:
    """What change to the drawing would let the station have a bay."""
    nearest, reach = distances
    here = Point(mark.x, mark.y)
    row = next((row for row in rows if mark.name in row.names), None)
    if row is not None and row.spacing_m < BAY_GAP_M:
        return (
            f"the stations {', '.join(row.names)} stand {row.spacing_m:.2f} m apart; bays side "
            f"by side need {BAY_GAP_M:.2f} m (an AGV's diagonal plus clearance, since a parked "
            "AGV turns on the spot): move them apart"
        )
    if row is not None:
        return (
            f"the stations {', '.join(row.names)} stand {row.spacing_m:.2f} m apart, so their "
            f"bays fan out and the corridor must run {row.depth_m:.2f} m from the row (it is "
            f"{nearest:.2f} m): widen the floor in front of the row, split the row, or set "
            f"the stations {JUNCTION_GAP_M:.2f} m apart (square bays)"
        )
    crowding = sorted(
        (here.distance(p), p.x, p.y)
        for p in others
        if here.distance(p) < JUNCTION_GAP_M and clear.covers(LineString([here, p]))
    )
    if crowding:
        gap, x, y = crowding[0]
        return (
            f"it is {gap:.2f} m from the station at ({x:g}, {y:g}); stations side "
            f"by side need {JUNCTION_GAP_M:.2f} m each so that every one has a bay of its own: "
            "move them apart or put every other one elsewhere"
        )
    if nearest < reach:
        return (
            f"the floor beside it is too narrow to keep the lane {reach:.2f} m away: set the "
            f"station {reach - nearest:.2f} m further back from the corridor (into a bay of "
            "its own) or widen the corridor"
        )
    return "move it into open floor or give it a bay of its own off the corridor"


def _square_bay_by_sliding(
    draft: Draft,
    mark: StationMark,
    clear: BaseGeometry,
    zones: BaseGeometry | None,
    reach: float,
    radii: Radii,
) -> bool:
    """A square bay onto the nearest corridor whose foot is too close to a junction of the
    corridor that no station uses yet: the junction slides onto the foot (`warehouse.slide`),
    or as far toward it as the lanes at the junction allow (a bay leaning a little)."""
    here = Point(mark.x, mark.y)
    roadmap = sorted(
        (line.distance(here), e)
        for e, (a, b, line) in draft.edges.items()
        if not {a, b} & draft.stations.keys()
    )
    if not roadmap or roadmap[0][0] < reach:
        return False
    edge = roadmap[0][1]
    a, b, line = draft.edges[edge]
    foot = _square_foot(line, here, clear)
    square = here.distance(line.interpolate(foot))
    for end, along in ((a, foot), (b, line.length - foot)):
        if along >= JUNCTION_GAP_M or not _plain_junction(draft, end):
            continue
        if along <= math.tan(SQUARE_ENOUGH) * square:
            continue  # the junction itself is as good as square: `_attach` takes it
        for part in np.arange(along, SLIDE_STEP_M / 2, -SLIDE_STEP_M):
            trial = draft.copy()
            node = slide_junction(trial, end, edge, float(part), clear)
            if node and _bay_ok(trial, mark, node, clear, zones, radii):
                _connect(trial, mark, ("node", node, 0.0))
                draft.__dict__.update(trial.__dict__)
                return True
    return False


def _square_foot(line: LineString, here: Point, clear: BaseGeometry) -> float:
    """Where along `line` a bay square to the wall the station stands against meets it (the
    corridor may still lean where it swings to a junction), else the nearest point."""
    wall = shapely.ops.nearest_points(clear.boundary, here)[0]
    away = np.array([here.x - wall.x, here.y - wall.y])
    norm = float(np.hypot(*away))
    if norm > 1e-9:
        reach = here.distance(line) * 3 + 1.0
        end = np.array([here.x, here.y]) + away / norm * reach
        crossing = line.intersection(LineString([(here.x, here.y), tuple(end)]))
        if not crossing.is_empty:
            return float(line.project(Point(shapely.get_coordinates(crossing)[0])))
    return float(line.project(here))


def _paths_at(draft: Draft, key: str) -> list[list[XY]]:
    return [draft.path_from(e, key) for e in draft.incident(key)]


def _plain_junction(draft: Draft, key: str) -> bool:
    """A roadmap junction of three or more lanes, none of them a station's access lane."""
    edges = draft.incident(key)
    ends = {n for e in edges for n in draft.edges[e][:2]}
    return key not in draft.stations and len(edges) >= 3 and not ends & draft.stations.keys()


def _bay_ok(
    draft: Draft,
    mark: StationMark,
    node: str,
    clear: BaseGeometry,
    zones: BaseGeometry | None,
    radii: Radii,
) -> bool:
    """The straight access lane from the station to `node` passes every check `_attach` makes."""
    origin = np.array([mark.x, mark.y])
    point = np.array(draft.pos[node])
    segment = LineString([origin, point])
    approach = shapely.ops.substring(segment, 0.0, segment.length - 0.02)
    lines = multi_lines([line for _, _, line in draft.edges.values()])
    target = ("node", node, 0.0)
    headings = [lane_direction(trial_path) for trial_path in _paths_at(draft, node)]
    headings.append(math.atan2(origin[1] - point[1], origin[0] - point[0]))
    return bool(
        smallest_angle(headings) >= MIN_ACCESS_ANGLE
        and clear.covers(segment)
        and not shapely.intersects(lines, approach)
        and (zones is None or not shapely.intersects(zones, approach))
        and _angle_ok(draft, target, origin, point)
        and _apart(draft, target, segment, radii.agv)
        and _room_ok(draft, target, (mark.x, mark.y), radii)
    )


def _attach_by_detour(
    draft: Draft,
    mark: StationMark,
    clear: BaseGeometry,
    others: list[Point],
    reach: float,
    radii: Radii,
) -> bool:
    """For a station too close to a corridor's centre line: bend the roadmap lane toward a new
    junction placed `reach` or more from the station, so that the access lane and both legs of
    the bent lane meet at angles of at least `MIN_ACCESS_ANGLE`. Picks the smallest detour."""
    here = np.array([mark.x, mark.y])
    roadmap = {
        e: (a, b, line)
        for e, (a, b, line) in draft.edges.items()
        if a not in draft.stations and b not in draft.stations
    }
    if not roadmap:
        return False
    agv = radii.agv
    zones = [p.buffer(2 * minimum_radius(agv)) for p in others]
    best: tuple[float, int, float, float, tuple[float, float]] | None = None
    apart: dict[int, BaseGeometry] = {}
    for radius in reach + np.array([0.0, 0.4, 0.8, 1.4]):
        for angle in np.linspace(0, 2 * math.pi, 36, endpoint=False):
            via = (
                float(here[0] + radius * math.cos(angle)),
                float(here[1] + radius * math.sin(angle)),
            )
            option = _best_leg_pair(draft, (roadmap, apart), clear, zones, here, via, radius, radii)
            if option is not None and (best is None or option[0] < best[0]):
                best = option
    if best is None:
        return False
    _, edge, start, end, via = best
    junction = draft.detour(edge, start, end, via)
    draft.add_edge(draft.add_station(mark), junction, LineString([(mark.x, mark.y), via]))
    return True


def _best_leg_pair(
    draft: Draft,
    lanes: tuple[dict[int, tuple[str, str, LineString]], dict[int, BaseGeometry]],
    clear: BaseGeometry,
    zones: list[BaseGeometry],
    here: np.ndarray,
    via: tuple[float, float],
    access: float,
    radii: Radii,
) -> tuple[float, int, float, float, tuple[float, float]] | None:
    roadmap, apart = lanes  # the roadmap lanes; every lane but one, by that one
    point = Point(via)
    if not clear.covers(point):
        return None
    edge = min(roadmap, key=lambda e: (roadmap[e][2].distance(point), e))
    line = roadmap[edge][2]
    centre = line.project(point)
    to_station = math.atan2(here[1] - via[1], here[0] - via[0])
    link = LineString([tuple(here), via])
    if not clear.covers(link) or any(z.intersects(link) for z in zones):
        return None
    if edge not in apart:  # the draft does not change while a station's detours are tried
        apart[edge] = multi_lines([ln for e, (_, _, ln) in draft.edges.items() if e != edge])
    others = apart[edge]
    approach = shapely.ops.substring(link, 0, link.length - 0.02)
    agv = radii.agv
    if shapely.distance(others, link) < 2 * minimum_radius(agv):
        return None
    best = None
    for half in (0.6, 0.9, 1.2, 1.8, 2.5, 3.2, 4.0):
        start, end = centre - half, centre + half
        if start < JUNCTION_GAP_M / 2 or end > line.length - JUNCTION_GAP_M / 2:
            continue
        p1, p2 = line.interpolate(start), line.interpolate(end)
        legs = [LineString([(p1.x, p1.y), via]), LineString([via, (p2.x, p2.y)])]
        bent = [
            LineString([*shapely.ops.substring(line, 0, start).coords, via]),
            LineString([via, *shapely.ops.substring(line, end, line.length).coords]),
        ]
        if any(part.intersects(approach) for part in bent):
            continue
        headings = [
            to_station,
            math.atan2(p1.y - via[1], p1.x - via[0]),
            math.atan2(p2.y - via[1], p2.x - via[0]),
        ]
        if smallest_angle(headings) < MIN_ACCESS_ANGLE:
            continue
        if not all(clear.covers(leg) for leg in legs):
            continue
        if any(shapely.distance(others, leg) < 2 * minimum_radius(agv) for leg in legs):
            continue
        if any(z.intersects(leg) for z in zones for leg in legs):
            continue
        cost = access + legs[0].length + legs[1].length - 2 * half
        ends = (radii.at(draft, roadmap[edge][0]), radii.at(draft, roadmap[edge][1]))
        if (best is None or cost < best[0]) and _bay_fits(tuple(here), via, bent, radii, ends):
            best = (cost, edge, start, end, via)
    return best


def _bay_fits(
    station: tuple[float, float],
    via: tuple[float, float],
    bent: list[LineString],
    radii: Radii,
    ends: tuple[float, float],
) -> bool:
    """The access lane and both legs of the bent lane leave one AGV room between the zones of
    the new junction (sized from the lanes leaving it) and of their far ends (radii `ends`)."""
    agv = radii.agv
    back = [(float(x), float(y)) for x, y in bent[0].coords][::-1]
    on = [(float(x), float(y)) for x, y in bent[1].coords]
    radius = radii.of_paths(via, [[via, station], back, on])
    lanes = [((via, station), minimum_radius(agv)), (tuple(back), ends[0]), (tuple(on), ends[1])]
    return all(lane_room_m(path, radius, far, agv.length_m) >= ROOM_SLACK_M for path, far in lanes)


def _candidates(
    draft: Draft, station: Point, within: float
) -> tuple[np.ndarray, list[tuple[str, object, float]]]:
    """Junctions and points along the roadmap lanes within `within` of `station` where an
    access lane may join: every `CANDIDATE_STEP_M`, every `FINE_STEP_M` near the foot of the
    perpendicular from `station`, and the foot itself (a square bay). A bay pushed aside by its
    neighbour's junction takes the nearest place that fits, so a row of docks does not drift
    ever further aslant. The order (junctions, then lanes in the draft's order) does not depend
    on `within`, so the nearest candidates come in the same order whatever lanes are left out."""
    coords: list[Any] = []
    targets: list[tuple[str, object, float]] = []
    for key, pos in draft.pos.items():
        if key not in draft.stations and draft.incident(key):
            coords.append(pos)
            targets.append(("node", key, 0.0))
    roadmap = [
        (edge, line)
        for edge, (a, b, line) in draft.edges.items()
        if a not in draft.stations and b not in draft.stations
    ]
    if roadmap and math.isfinite(within):
        near = shapely.distance([line for _, line in roadmap], station) <= within
        roadmap = [lane for lane, keep in zip(roadmap, near, strict=True) if keep]
    feet = shapely.line_locate_point([line for _, line in roadmap], station) if roadmap else []
    lines: list[LineString] = []
    distances: list[np.ndarray] = []
    for (edge, line), foot in zip(roadmap, feet, strict=True):
        fine = np.arange(foot - FINE_SPAN_M, foot + FINE_SPAN_M, FINE_STEP_M)
        along = np.concatenate([np.arange(0.0, line.length, CANDIDATE_STEP_M), fine, [foot]])
        along = along[(along >= JUNCTION_GAP_M) & (along <= line.length - JUNCTION_GAP_M)]
        lines.extend([line] * len(along))
        distances.append(along)
        targets.extend(zip(itertools.repeat("edge"), itertools.repeat(edge), along.tolist()))
    if lines:
        points = shapely.line_interpolate_point(lines, np.concatenate(distances))
        coords.extend(shapely.get_coordinates(points))
    return np.array(coords).reshape(-1, 2), targets


def _angle_ok(
    draft: Draft, target: tuple[str, object, float], origin: np.ndarray, point: np.ndarray
) -> bool:
    heading = math.atan2(origin[1] - point[1], origin[0] - point[0])
    if target[0] == "node":
        key = str(target[1])
        others = [lane_direction(draft.path_from(e, key)) for e in draft.incident(key)]
    else:
        _a, _b, line = draft.edges[int(str(target[1]))]
        t = target[2]
        p0, p1 = line.interpolate(max(0.0, t - 0.5)), line.interpolate(min(line.length, t + 0.5))
        along = math.atan2(p1.y - p0.y, p1.x - p0.x)
        others = [along, along + math.pi]
    return all(_angle_between(heading, h) >= MIN_ACCESS_ANGLE for h in others)


def _apart(
    draft: Draft, target: tuple[str, object, float], segment: BaseGeometry, agv: AgvSpec
) -> bool:
    """The access lane's corridor stays off the corridors of lanes it does not join."""
    key = str(target[1])
    joined = set(draft.incident(key)) if target[0] == "node" else {int(key)}
    others = [line for e, (_, _, line) in draft.edges.items() if e not in joined]
    return not others or shapely.distance(multi_lines(others), segment) >= 2 * minimum_radius(agv)


def _room_ok(draft: Draft, target: tuple[str, object, float], station: XY, radii: Radii) -> bool:
    """Every lane at the junction the access lane would meet, and the access lane, still hold
    one AGV between their end zones once the junction's zone has grown for the new lane."""
    agv = radii.agv
    if target[0] == "node":
        key = str(target[1])
        at = draft.pos[key]
        lanes = [
            (draft.path_from(e, key), radii.at(draft, _far_end(draft, e, key)))
            for e in draft.incident(key)
        ]
    else:
        edge = int(str(target[1]))
        a, b, line = draft.edges[edge]
        point = line.interpolate(target[2])
        at = (point.x, point.y)
        before = shapely.ops.substring(line, target[2], 0.0)
        after = shapely.ops.substring(line, target[2], line.length)
        lanes = [
            (_coords(before), radii.at(draft, a)),
            (_coords(after), radii.at(draft, b)),
        ]
    lanes.append(([at, station], minimum_radius(agv)))
    radius = radii.of_paths(at, [path for path, _ in lanes])
    return all(
        lane_room_m(tuple(path), radius, far, agv.length_m) >= ROOM_SLACK_M for path, far in lanes
    )


def _far_end(draft: Draft, edge: int, key: str) -> str:
    a, b, _ = draft.edges[edge]
    return b if a == key else a


def _coords(line: BaseGeometry) -> list[XY]:
    return [(float(x), float(y)) for x, y in line.coords]


def _angle_between(a: float, b: float) -> float:
    d = abs(a - b) % (2 * math.pi)
    return min(d, 2 * math.pi - d)


def _connect(draft: Draft, mark: StationMark, target: tuple[str, object, float]) -> None:
    junction = (
        str(target[1]) if target[0] == "node" else draft.split(int(str(target[1])), target[2])
    )
    station = draft.add_station(mark)
    draft.add_edge(station, junction, LineString([(mark.x, mark.y), draft.pos[junction]]))
