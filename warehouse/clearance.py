"""Clear zones and swept corridors: the geometry that keeps AGVs on different lanes apart.

The scheduler separates vehicles only per lane and per node, so the lane graph itself must
guarantee that vehicles it lets move at the same time never touch:
- a lane's corridor is its geometry buffered by `minimum_radius` (half the AGV's diagonal plus
  `MARGIN_M`): every footprint of a vehicle on the lane, at any heading, lies inside it;
- corridors of two lanes may meet only inside the clear zone (disc of `radius_m`) of a node the
  two lanes share, and a parked vehicle (a disc of half the diagonal around the station) only
  meets other corridors there too;
- a vehicle waiting in front of a node (centre `radius_m + length/2` before it along the lane)
  touches no other lane's corridor (not even inside the zone, where a vehicle crossing the
  node may be) and no vehicle turning on the spot at the node;
- clear zones of two nodes never overlap.
`zone_radius` finds the smallest radius that satisfies the node-local rules; `conflicts`
finds every broken rule of a whole graph, so the builder can repair it and tests can check it.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import shapely
import shapely.ops
from shapely.geometry import LineString, Point, Polygon

from warehouse.agv import AgvSpec
from warehouse.model import Point as XY

MARGIN_M = 0.05
DIRECTION_PROBE_M = 1.0
"""A lane's direction at a node is measured this far along it."""
RADIUS_STEP_M = 0.02
RADIUS_LIMIT_M = 3.0
"""Beyond this a node's lanes leave it too close together: `zone_radius` gives up (inf)."""
TOLERANCE_M = 2e-3
"""Overlaps thinner than this are polygon-approximation noise, not a conflict."""
_QUAD_SEGS = 16


def minimum_radius(agv: AgvSpec) -> float:
    return agv.half_diagonal_m + MARGIN_M


def lane_direction(path: Sequence[XY]) -> float:
    """Heading (radians) of a path leaving its first point, probed `DIRECTION_PROBE_M` along."""
    x0, y0 = path[0]
    travelled = 0.0
    for (xa, ya), (xb, yb) in itertools.pairwise(path):
        step = math.hypot(xb - xa, yb - ya)
        if travelled + step >= DIRECTION_PROBE_M and step > 0:
            t = (DIRECTION_PROBE_M - travelled) / step
            return math.atan2(ya + t * (yb - ya) - y0, xa + t * (xb - xa) - x0)
        travelled += step
    xe, ye = path[-1]
    return math.atan2(ye - y0, xe - x0)


def smallest_angle(headings: Sequence[float]) -> float:
    """Smallest angle between any two headings (pi for fewer than two)."""
    ordered = sorted(h % (2 * math.pi) for h in headings)
    if len(ordered) < 2:
        return math.pi
    gaps = [b - a for a, b in itertools.pairwise(ordered)]
    gaps.append(ordered[0] + 2 * math.pi - ordered[-1])
    return min(min(gaps), math.pi)


def corridor(path: Sequence[XY], agv: AgvSpec) -> Polygon:
    """Everything a vehicle driving `path` can cover, at any heading."""
    return LineString(path).buffer(minimum_radius(agv), quad_segs=_QUAD_SEGS)


def zone(position: XY, radius: float) -> Polygon:
    return Point(position).buffer(radius, quad_segs=_QUAD_SEGS)


def footprint(centre: XY, heading: float, agv: AgvSpec) -> Polygon:
    """The AGV's rectangle centred at `centre`, its length along `heading`."""
    c, s = math.cos(heading), math.sin(heading)
    hl, hw = agv.length_m / 2, agv.width_m / 2
    x, y = centre
    return Polygon(
        [
            (x + c * dx - s * dy, y + s * dx + c * dy)
            for dx, dy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))
        ]
    )


def waiting_footprint(path: Sequence[XY], radius: float, agv: AgvSpec) -> Polygon | None:
    """Footprint of a vehicle waiting to enter `path[0]` (it drives toward it along `path`);
    None if the path is too short to hold it."""
    line = LineString(path)
    along = radius + agv.length_m / 2
    if line.length < along + 1e-9:
        return None
    centre = line.interpolate(along)
    ahead = line.interpolate(max(0.0, along - 0.05))
    heading = math.atan2(ahead.y - centre.y, ahead.x - centre.x)
    return footprint((centre.x, centre.y), heading, agv)


def zone_radius(position: XY, paths: Sequence[Sequence[XY]], agv: AgvSpec) -> float:
    """Smallest clear-zone radius at a node whose lanes leave it along `paths` (each starting
    at `position`): where two corridors meet next to the node they meet inside the zone, and
    a vehicle waiting on any lane touches neither another lane's corridor nor a vehicle
    turning on the spot at the node. `inf` if above `RADIUS_LIMIT_M`."""
    base = minimum_radius(agv)
    probe = RADIUS_LIMIT_M + agv.length_m + DIRECTION_PROBE_M
    heads = [_head(path, probe) for path in paths]
    pairs = itertools.combinations(heads, 2)
    radius = max([base, *(_meeting(position, one, two, agv) for one, two in pairs)])
    corridors = [_head_corridor(h, agv) for h in heads]
    turning = zone(position, agv.half_diagonal_m)
    while radius <= RADIUS_LIMIT_M:
        if all(_waits_clear(h, radius, turning, corridors, i, agv) for i, h in enumerate(heads)):
            return radius
        radius += RADIUS_STEP_M
    return math.inf


# The builder asks for the zones of many nodes whose lanes differ in one head only (a bay
# being tried, a lane being pulled taut): the geometry of each head is cached, not redrawn.
@functools.lru_cache(maxsize=8192)
def _head_corridor(head: tuple[XY, ...], agv: AgvSpec) -> Polygon:
    return corridor(head, agv)


@functools.lru_cache(maxsize=8192)
def _meeting(position: XY, one: tuple[XY, ...], two: tuple[XY, ...], agv: AgvSpec) -> float:
    """How far from the node at `position` the corridors of two of its lanes meet next to it."""
    node = Point(position)
    parts = shapely.get_parts(_head_corridor(one, agv).intersection(_head_corridor(two, agv)))
    return max([0.0, *(p.hausdorff_distance(node) for p in parts if p.distance(node) < 1e-9)])


@functools.lru_cache(maxsize=32768)
def _shrunk_waiting(head: tuple[XY, ...], radius: float, agv: AgvSpec) -> Polygon | None:
    waiting = waiting_footprint(head, radius, agv)
    return None if waiting is None else waiting.buffer(-TOLERANCE_M)


def _waits_clear(
    head: tuple[XY, ...],
    radius: float,
    turning: Polygon,
    corridors: Sequence[Polygon],
    own: int,
    agv: AgvSpec,
) -> bool:
    """A vehicle waiting on `head` clears one turning on the spot at the node and every
    other lane's corridor."""
    shrunk = _shrunk_waiting(head, radius, agv)
    if shrunk is None:
        return True
    if shrunk.intersects(turning):
        return False
    return not any(shrunk.intersects(c) for i, c in enumerate(corridors) if i != own)


def _head(path: Sequence[XY], length: float) -> tuple[XY, ...]:
    line = LineString(path)
    if line.length <= length:
        return tuple((float(x), float(y)) for x, y in line.coords)
    return tuple((float(x), float(y)) for x, y in shapely.ops.substring(line, 0, length).coords)


@dataclass(frozen=True)
class Conflict:
    """A broken separation rule, `where` a point of it. Kinds and their keys: "corridor"
    (lane, lane), "station" (station, lane), "waiting" (lane waited on, lane touched),
    "turning" (lane waited on, node turned at), "zones" (node, node)."""

    kind: str
    first: str
    second: str
    where: XY


@dataclass(frozen=True)
class LaneShape:
    a: str
    b: str
    path: tuple[XY, ...]


def conflicts(
    positions: Mapping[str, XY],
    radii: Mapping[str, float],
    lanes: Mapping[str, LaneShape],
    stations: set[str],
    agv: AgvSpec,
) -> list[Conflict]:
    """Every broken rule of the module docstring, in a deterministic order."""
    keys = sorted(lanes)
    shapes = [corridor(lanes[k].path, agv) for k in keys]
    zones = {n: zone(positions[n], radii[n]) for n in positions if math.isfinite(radii[n])}
    found: list[Conflict] = []
    tree = shapely.STRtree(shapes)
    pairs = tree.query(shapes, predicate="intersects") if shapes else ((), ())
    for i, j in zip(*pairs, strict=True):
        if i < j:
            found.extend(_corridor_pair(keys[i], keys[j], shapes[i], shapes[j], lanes, zones))
    found.extend(_stations_near(keys, shapes, lanes, stations, positions, zones, agv))
    at: dict[str, list[str]] = {node: [] for node in positions}
    for key in keys:
        for end in dict.fromkeys((lanes[key].a, lanes[key].b)):
            at[end].append(key)
    for node in sorted(positions):
        found.extend(_waiting(node, positions, radii, (lanes, at[node]), (keys, shapes, tree), agv))
    found.extend(_zone_overlaps(positions, radii))
    return found


def _allowed(shared: set[str], zones: Mapping[str, Polygon]) -> Polygon:
    discs = [zones[n].buffer(TOLERANCE_M) for n in sorted(shared) if n in zones]
    return shapely.union_all(discs) if discs else Polygon()


def _outside(overlap: shapely.Geometry, allowed: Polygon) -> XY | None:
    rest = overlap.difference(allowed) if not allowed.is_empty else overlap
    if rest.is_empty or rest.buffer(-TOLERANCE_M / 2).is_empty:
        return None
    point = rest.representative_point()
    return (round(point.x, 3), round(point.y, 3))


def _corridor_pair(
    one: str,
    two: str,
    first: Polygon,
    second: Polygon,
    lanes: Mapping[str, LaneShape],
    zones: Mapping[str, Polygon],
) -> list[Conflict]:
    shared = {lanes[one].a, lanes[one].b} & {lanes[two].a, lanes[two].b}
    where = _outside(first.intersection(second), _allowed(shared, zones))
    return [] if where is None else [Conflict("corridor", one, two, where)]


def _stations_near(
    keys: list[str],
    shapes: list[Polygon],
    lanes: Mapping[str, LaneShape],
    stations: set[str],
    positions: Mapping[str, XY],
    zones: Mapping[str, Polygon],
    agv: AgvSpec,
) -> list[Conflict]:
    """Parked vehicles touching corridors of lanes other than their own, lane by lane and
    station by station (the tree only finds the pairs to look at)."""
    names = sorted(stations)
    if not names or not shapes:
        return []
    parked = [Point(positions[s]).buffer(agv.half_diagonal_m, quad_segs=_QUAD_SEGS) for s in names]
    junctions: dict[str, set[str]] = {s: set() for s in names}
    for other in lanes.values():
        for station, far in ((other.a, other.b), (other.b, other.a)):
            if station in junctions:
                junctions[station].add(far)
    lane_of, disc_of = shapely.STRtree(parked).query(shapes, predicate="intersects")
    found = []
    for i, j in sorted(zip(lane_of.tolist(), disc_of.tolist(), strict=True)):
        key, station, lane = keys[i], names[j], lanes[keys[i]]
        if station in (lane.a, lane.b):
            continue
        allowed = _allowed(junctions[station] & {lane.a, lane.b}, zones)
        where = _outside(parked[j].intersection(shapes[i]), allowed)
        if where is not None:
            found.append(Conflict("station", station, key, where))
    return found


def _waiting(
    node: str,
    positions: Mapping[str, XY],
    radii: Mapping[str, float],
    at: tuple[Mapping[str, LaneShape], list[str]],
    corridors: tuple[list[str], list[Polygon], shapely.STRtree],
    agv: AgvSpec,
) -> list[Conflict]:
    """Vehicles waiting to enter `node` on its lanes (`at`: the lanes and the keys of those
    ending at `node`) that touch a vehicle turning there or another lane's corridor
    (`corridors`: every lane's key and corridor, in key order, and their tree)."""
    if not math.isfinite(radii[node]):
        return []
    lanes, own = at
    keys, shapes, tree = corridors
    turning = zone(positions[node], agv.half_diagonal_m)
    found = []
    for key in own:
        lane = lanes[key]
        path = lane.path if lane.a == node else lane.path[::-1]
        waiting = waiting_footprint(path, radii[node], agv)
        if waiting is None:
            continue
        shrunk = waiting.buffer(-TOLERANCE_M)
        if shrunk.intersects(turning):
            found.append(Conflict("turning", key, node, positions[node]))
        for index in sorted(tree.query(shrunk, predicate="intersects").tolist()):
            if keys[index] != key:
                point = shrunk.intersection(shapes[index]).representative_point()
                found.append(Conflict("waiting", key, keys[index], (point.x, point.y)))
    return found


def _zone_overlaps(positions: Mapping[str, XY], radii: Mapping[str, float]) -> list[Conflict]:
    found = []
    finite = sorted(n for n in positions if math.isfinite(radii[n]))
    for one, two in itertools.combinations(finite, 2):
        gap = math.dist(positions[one], positions[two])
        if gap < radii[one] + radii[two] - TOLERANCE_M:
            x = (positions[one][0] + positions[two][0]) / 2
            y = (positions[one][1] + positions[two][1]) / 2
            found.append(Conflict("zones", one, two, (round(x, 3), round(y, 3))))
    return found
