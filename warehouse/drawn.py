"""Explicit lanes driven as drawn: the file's `oneway` and `capacity` carried onto the lane graph.

The builder splits, bends and merges the drawn lanes (crossings, stations, short links), so a
built lane is matched back to the drawn lane it runs along: the one most of its sample points
lie on. A matched lane takes the drawn direction (its local heading compared with the drawn
line's where they coincide, so a closed loop drawn as one Pline works too) unless it joins a
station (a bay is driven in and out), and its capacity is capped at the drawn one. Then every
station must still reach every other along the directions, else the map is refused naming a
station that cannot be reached.
"""

from __future__ import annotations

from dataclasses import replace

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString

from warehouse.errors import MapError
from warehouse.floorplan import Floorplan, LaneRule
from warehouse.model import Lane, Warehouse
from warehouse.roadmap import SNAP_M

MATCH_M = SNAP_M + 0.01
"""A built lane's point lies on a drawn lane within this distance (ends snap up to SNAP_M)."""
SAMPLES = np.linspace(0.0, 1.0, 11)
TANGENT_M = 0.05
MIN_SAMPLES = 2
"""A built lane matches a drawn one with at least this many of its `SAMPLES` on it (a lane that
only touches it where they cross has one)."""


def drawn_rules(warehouse: Warehouse, rules: tuple[LaneRule, ...]) -> dict[str, LaneRule]:
    """The drawn lane each built lane runs along, for the lanes that match one."""
    found: dict[str, LaneRule] = {}
    if not rules:
        return found
    lines = [rule.line for rule in rules]
    for lane in warehouse.lanes.values():
        points = shapely.line_interpolate_point(LineString(lane.geometry), SAMPLES, normalized=True)
        near = [int(np.count_nonzero(shapely.distance(line, points) <= MATCH_M)) for line in lines]
        best = int(np.argmax(near))
        if near[best] >= MIN_SAMPLES:
            found[lane.id] = rules[best]
    return found


def apply_rules(warehouse: Warehouse, floorplan: Floorplan) -> Warehouse:
    """`warehouse` with the drawn directions and capacities; `MapError` if a station can no
    longer be reached along the directions."""
    matched = drawn_rules(warehouse, floorplan.lane_rules)
    if not matched:
        return warehouse
    lanes = dict(warehouse.lanes)
    for lane_id, rule in matched.items():
        lane = lanes[lane_id]
        if rule.capacity is not None and rule.capacity < lane.capacity:
            lane = replace(lane, capacity=rule.capacity)
        ends = (warehouse.nodes[lane.a], warehouse.nodes[lane.b])
        if rule.oneway and not any(node.is_station for node in ends):
            lane = _one_way_as(lane, rule.line)
        lanes[lane_id] = lane
    built = Warehouse(nodes=warehouse.nodes, lanes=lanes, name=warehouse.name)
    _check_directed_reach(built, floorplan)
    return built


def drawn_two_way(warehouse: Warehouse, floorplan: Floorplan) -> frozenset[str]:
    """Lanes drawn with `oneway` no: the one-way layout leaves them two-way."""
    matched = drawn_rules(warehouse, floorplan.lane_rules)
    return frozenset(lane_id for lane_id, rule in matched.items() if rule.oneway is False)


def _one_way_as(lane: Lane, drawn: LineString) -> Lane:
    """The lane one-way in the drawn direction: a -> b if it heads the way the drawn line does
    where the two coincide."""
    line = LineString(lane.geometry)
    agree = 0.0
    for fraction in SAMPLES:
        at = line.length * float(fraction)
        point = line.interpolate(at)
        if drawn.distance(point) > MATCH_M:
            continue
        ahead = _heading(line, at)
        along = _heading(drawn, drawn.project(point))
        agree += float(np.dot(ahead, along))
    if agree >= 0:
        return replace(lane, oneway=True)
    return replace(lane, a=lane.b, b=lane.a, geometry=lane.geometry[::-1], oneway=True)


def _heading(line: LineString, at: float) -> np.ndarray:
    """Unit direction of `line` at distance `at` along it."""
    low, high = max(0.0, at - TANGENT_M), min(line.length, at + TANGENT_M)
    p, q = line.interpolate(low), line.interpolate(high)
    step = np.array([q.x - p.x, q.y - p.y])
    norm = float(np.hypot(*step))
    return step / norm if norm > 0 else step


def _check_directed_reach(warehouse: Warehouse, floorplan: Floorplan) -> None:
    """Every station reaches every dock and back along the lanes' directions."""
    graph = warehouse.drive_graph
    objects = {mark.name: mark.object_no for mark in floorplan.stations}
    for dock in warehouse.docks:
        there = nx.descendants(graph, dock.id) | {dock.id}
        back = nx.ancestors(graph, dock.id) | {dock.id}
        for name in sorted(objects):
            if name not in there or name not in back:
                way = "cannot be reached from" if name not in there else "has no way back to"
                raise MapError(
                    f"{floorplan.source}, object {objects[name]}",
                    f"station {name} {way} dock {dock.id} along the lanes' "
                    "drawn directions: make a lane on the way two-way (oneway no) or draw "
                    "one the other way",
                )
