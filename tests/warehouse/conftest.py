"""Independent geometry checks of a lane graph, shared by the warehouse tests as fixtures.

They recompute the separation rules from the finished `Warehouse` alone, without the builder's
code, so a builder bug cannot hide behind its own checker.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable

import pytest
import shapely
from shapely.geometry import LineString, Point

from warehouse.agv import AGV
from warehouse.clearance import lane_direction, minimum_radius, smallest_angle
from warehouse.floorplan import Floorplan
from warehouse.model import Warehouse, lane_capacity

CORRIDOR_M = AGV.half_diagonal_m + 0.05
"""Half-width of a lane's swept corridor: any footprint of a vehicle on the lane, any heading."""
SLIVER_M2 = 1e-4
"""Overlaps below a square centimetre are polygon-approximation noise."""


def problems(warehouse: Warehouse, plan: Floorplan) -> list[str]:
    """Every broken invariant, checked from the geometry alone."""
    found: list[str] = separation_problems(warehouse)
    free = plan.free_space
    base = minimum_radius(AGV)
    for node in warehouse.nodes.values():
        lanes = [warehouse.lane_between(node.id, n) for n in warehouse.graph.neighbors(node.id)]
        theta = smallest_angle([lane_direction(lane.path_from(node.id)) for lane in lanes])
        d = node.radius_m + AGV.length_m / 2
        if node.radius_m < base - 1e-9 or d * math.sin(theta / 2) < base - 1e-3:
            found.append(f"node {node.id}: radius {node.radius_m} too small for {theta:.2f} rad")
        if node.is_station != (not re.fullmatch(r"n\d+", node.id)):
            found.append(f"node {node.id}: id does not follow the naming rule")
    for lane in warehouse.lanes.values():
        a, b = warehouse.nodes[lane.a], warehouse.nodes[lane.b]
        if lane.geometry[0] != a.position or lane.geometry[-1] != b.position:
            found.append(f"lane {lane.id}: geometry does not run from {a.id} to {b.id}")
        for via, to in ((a.id, b.id), (b.id, a.id)):
            clear = warehouse.clear_m(lane.id, via, AGV.length_m)
            if clear + warehouse.stop_back_m(lane.id, to, AGV.length_m) > lane.length_m - 1e-6:
                found.append(f"lane {lane.id}: a vehicle from {via} stops before it clears it")
        slots = lane_capacity(lane.length_m, a.radius_m, b.radius_m, AGV.slot_m)
        gap = _follower_gap(lane.geometry) if slots > 1 else math.inf
        bent = lane.capacity == 1 and gap < 2 * AGV.half_diagonal_m + 0.02
        if lane.capacity != slots and not bent and not _capped(lane.geometry, lane.capacity, plan):
            found.append(f"lane {lane.id}: wrong capacity")
        if lane.capacity > 1 and gap < 2 * AGV.half_diagonal_m - 1e-3:
            found.append(f"lane {lane.id}: two vehicles a slot apart round its bend touch")
        line = LineString(lane.geometry)
        if not free.covers(line) or line.distance(free.boundary) < AGV.width_m / 2 - 1e-6:
            found.append(f"lane {lane.id}: closer than half the AGV's width to a wall")
    for one, two in itertools.combinations(warehouse.lanes.values(), 2):
        shared = {one.a, one.b} & {two.a, two.b}
        touch = LineString(one.geometry).intersection(LineString(two.geometry))
        allowed = shapely.union_all([Point(warehouse.nodes[n].position) for n in shared])
        if not touch.is_empty and not allowed.buffer(1e-6).covers(touch):
            found.append(f"lanes {one.id} and {two.id} cross away from a common node")
    return found


def _capped(geometry: tuple[tuple[float, float], ...], capacity: int, plan: Floorplan) -> bool:
    """The lane runs along a lane drawn with this capacity (a drawn cap below what fits)."""
    middle = LineString(geometry).interpolate(0.5, normalized=True)
    return any(
        rule.capacity == capacity and rule.line.distance(middle) <= 0.31 for rule in plan.lane_rules
    )


def _follower_gap(geometry: tuple[tuple[float, float], ...]) -> float:
    """Least straight-line distance between two points a slot apart along the lane: where a
    follower stops behind a vehicle ahead (round a sharp bend, closer than along the lane)."""
    line = LineString(geometry)
    steps = int((line.length - AGV.slot_m) / 0.02)
    return min(
        (
            line.interpolate(i * 0.02).distance(line.interpolate(i * 0.02 + AGV.slot_m))
            for i in range(max(steps, -1) + 1)
        ),
        default=math.inf,
    )


def separation_problems(warehouse: Warehouse) -> list[str]:
    """The three rules that keep vehicles on different lanes apart, computed independently of
    the builder: corridors meet only in a shared node's zone (parked vehicles count), a waiting
    vehicle touches no other corridor nor a vehicle turning at its node, zones never overlap."""
    found: list[str] = []
    lanes = sorted(warehouse.lanes.values(), key=lambda lane: lane.id)
    nodes = warehouse.nodes
    corridor = {lane.id: LineString(lane.geometry).buffer(CORRIDOR_M) for lane in lanes}
    zone = {n.id: Point(n.position).buffer(n.radius_m) for n in nodes.values()}

    def outside(overlap: shapely.Geometry, shared: set[str]) -> float:
        allowed = shapely.union_all([zone[n].buffer(0.005) for n in shared])
        return float(overlap.difference(allowed).area)

    for one, two in itertools.combinations(lanes, 2):
        shared = {one.a, one.b} & {two.a, two.b}
        if outside(corridor[one.id].intersection(corridor[two.id]), shared) > SLIVER_M2:
            found.append(f"corridors of {one.id} and {two.id} meet outside a shared zone")
    for station in (n for n in nodes.values() if n.is_station):
        access = warehouse.access_lane(station.id)
        junction = access.other_end(station.id)
        parked = Point(station.position).buffer(AGV.half_diagonal_m)
        for lane in lanes:
            shared = {junction} & {lane.a, lane.b}
            if lane is not access and outside(parked.intersection(corridor[lane.id]), shared) > (
                SLIVER_M2
            ):
                found.append(f"a vehicle parked at {station.id} stands in lane {lane.id}")
    for lane in lanes:
        for end in (lane.a, lane.b):
            path = LineString(lane.path_from(end))
            centre = path.interpolate(nodes[end].radius_m + AGV.length_m / 2)
            ahead = path.interpolate(nodes[end].radius_m + AGV.length_m / 2 - 0.05)
            heading = math.atan2(ahead.y - centre.y, ahead.x - centre.x)
            waiting = rectangle(centre.x, centre.y, heading)
            turning = Point(nodes[end].position).buffer(AGV.half_diagonal_m)
            if waiting.intersection(turning).area > SLIVER_M2:
                found.append(f"a vehicle waiting on {lane.id} for {end} hits one turning there")
            for other in lanes:
                if other is not lane and waiting.intersection(corridor[other.id]).area > SLIVER_M2:
                    found.append(f"a vehicle waiting on {lane.id} for {end} touches {other.id}")
    for u, v in itertools.combinations(sorted(nodes.values(), key=lambda n: n.id), 2):
        if math.dist(u.position, v.position) < u.radius_m + v.radius_m - 1e-3:
            found.append(f"clear zones of {u.id} and {v.id} overlap")
    return found


def rectangle(x: float, y: float, heading: float) -> shapely.Polygon:
    """The AGV's footprint centred at (x, y), its length along `heading`."""
    c, s = math.cos(heading), math.sin(heading)
    hl, hw = AGV.length_m / 2, AGV.width_m / 2
    corners = [(x + c * dx - s * dy, y + s * dx + c * dy) for dx, dy in
               ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]  # fmt: skip
    return shapely.Polygon(corners)


@pytest.fixture(scope="session")
def layout_problems() -> Callable[[Warehouse, Floorplan], list[str]]:
    """`problems(warehouse, floorplan)`: every broken invariant, from the geometry alone."""
    return problems


@pytest.fixture(scope="session")
def separation_problems_check() -> Callable[[Warehouse], list[str]]:
    return separation_problems
