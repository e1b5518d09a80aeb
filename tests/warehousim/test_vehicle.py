"""A virtual vehicle passes a lane's marks where the live service's legs end: one geometry."""

from __future__ import annotations

import math
from functools import partial

import pytest

from server.core.motion.legs import LaneGeometries, LaneGeometry, lane_legs
from server.core.motion.marks import MarkKind
from warehouse.agv import AGV, Turns, VehicleTiming
from warehouse.arc_turn import fit_arc, turn_between
from warehouse.model import Warehouse
from warehousim.track import Track, heading_of
from warehousim.vehicle import Passed, SimVehicle


def drive(vehicle: SimVehicle, until: float = 100.0) -> list[tuple[float, Passed]]:
    """Wake the vehicle until it has nothing left to do; where it was at each thing passed."""
    passed: list[tuple[float, Passed]] = []
    t = 0.0
    while (at := vehicle.next_wake(t)) is not None and at < until:
        t = max(at, t + 1e-9)
        passed += [(vehicle.s(t), each) for each in vehicle.wake(t)]
    return passed


def test_the_front_vehicle_passes_its_marks_where_the_live_legs_end(grid: Warehouse) -> None:
    geometry = LaneGeometries(grid, AGV)("l1", "n0_0")
    vehicle = SimVehicle("v1", "d", Track(geometry.point_at(0.0), 0.0), AGV, VehicleTiming())
    vehicle.release_lane(0.0, geometry)
    legs = lane_legs(geometry, ahead=0, slot_m=AGV.slot_m, from_node=False)
    expected = [(leg.end_s, mark) for leg in legs for mark in leg.marks]
    passed = drive(vehicle)
    assert [mark for _, mark in passed] == [mark for _, mark in expected]
    for (s, _), (end_s, _) in zip(passed, expected, strict=True):
        assert s == pytest.approx(end_s, abs=1e-6)
    assert vehicle.s(1000.0) == pytest.approx(geometry.stop_s)


def test_a_follower_asks_for_nothing_until_it_is_at_the_front(grid: Warehouse) -> None:
    geometry = LaneGeometries(grid, AGV)("l1", "n0_0")
    vehicle = SimVehicle("v2", "d", Track(geometry.point_at(0.0), 0.0), AGV, VehicleTiming())
    vehicle.ahead = 1
    vehicle.release_lane(0.0, geometry)
    assert [mark for _, mark in drive(vehicle)] == [(MarkKind.CLEARED, "n0_0")]
    vehicle.ahead = 0
    assert [mark for _, mark in drive(vehicle)] == [(MarkKind.IN_FRONT, "n0_1")]


def _right_angle(grid: Warehouse) -> tuple[LaneGeometry, LaneGeometry]:
    """Two lanes of the grid driven one after the other with a right angle between them."""
    geometries = LaneGeometries(grid, AGV)
    for first in grid.lanes.values():
        for via in (first.a, first.b):
            one = geometries(first.id, via)
            for second in grid.lanes.values():
                if second.id == first.id or one.to not in (second.a, second.b):
                    continue
                two = geometries(second.id, one.to)
                (a, b), (c, d) = one.path.coords[-2:], two.path.coords[:2]
                bend = turn_between(heading_of(a, b), heading_of(c, d))
                if abs(abs(bend) - math.pi / 2) < 1e-6:
                    return one, two
    raise AssertionError("the grid has no right angle")


def test_a_junction_bend_is_driven_as_an_arc_with_marks_in_their_lane_places(
    grid: Warehouse,
) -> None:
    one, two = _right_angle(grid)
    timing = VehicleTiming(turns=Turns.ARC)
    fit = partial(fit_arc, agv=AGV, timing=timing)
    heading = heading_of(*one.path.coords[:2])
    vehicle = SimVehicle("v1", "d", Track(one.point_at(0.0), heading, fit), AGV, timing)
    vehicle.release_lane(0.0, one)
    vehicle.release_lane(0.0, two)  # granted on at once: the vehicle may drive through
    assert vehicle.track.turn_points == [] and len(vehicle.track.arcs) == 1
    arc = next(iter(vehicle.track.arcs.values()))
    assert arc.tangent_m <= min(one.path.length - one.stop_s, two.clear_s) + 1e-9
    shortening = arc.shortening_m
    t, passed = 0.0, []
    speeds = []
    while (at := vehicle.next_wake(t)) is not None and at < 100.0:
        speeds += [vehicle.profile.v(t + (at - t) * k / 20) for k in range(20)]
        t = max(at, t + 1e-9)
        passed += [(vehicle.pose(t), each) for each in vehicle.wake(t)]
    # no stop on the way, the arc's speed cap kept, the heading turning smoothly
    cap = arc.speed_m_s(timing.lateral_accel_m_s2, AGV.max_speed_m_s)
    fast = [k for k, v in enumerate(speeds) if v >= cap / 2]
    assert min(speeds[fast[0] : fast[-1]]) >= cap / 2
    along = [vehicle.track.pose_at(k * 0.01)[2] for k in range(int(vehicle.track.length / 0.01))]
    turned = [abs(turn_between(a, b)) for a, b in zip(along, along[1:], strict=False)]
    assert max(turned) <= 0.01 / arc.radius + 1e-9  # no heading jump anywhere
    s_lo = vehicle.track.cumulative[next(iter(vehicle.track.arcs)) - 1]
    for k in range(200):
        probe = vehicle.profile.time_at(s_lo + arc.length * k / 199)
        assert probe is not None and vehicle.profile.v(probe) <= cap + 1e-6
    # each mark is passed where it lies on its lane, whatever the arc took off the track
    where = {mark: pose for pose, mark in passed}
    for geometry in (one, two):
        x, y = geometry.point_at(geometry.clear_s)
        assert math.dist(where[(MarkKind.CLEARED, geometry.via)][:2], (x, y)) < 1e-6
    x, y = two.point_at(two.approach_s)
    assert math.dist(where[(MarkKind.IN_FRONT, two.to)][:2], (x, y)) < 1e-6
    assert vehicle.track.length == pytest.approx(one.path.length + two.path.length - shortening)


def test_a_pose_asked_before_the_track_grows_is_worked_out_again(grid: Warehouse) -> None:
    # the arc rounding the junction moves the end of the first lane back: asked there again,
    # the track answers from its new shape, as one that was never asked before does
    one, two = _right_angle(grid)
    fit = partial(fit_arc, agv=AGV, timing=VehicleTiming(turns=Turns.ARC))
    heading = heading_of(*one.path.coords[:2])
    asked, fresh = (Track(one.point_at(0.0), heading, fit) for _ in range(2))
    for track in (asked, fresh):
        track.extend(one.path.coords)
    end = asked.length
    before = asked.pose_at(end)
    for track in (asked, fresh):
        track.extend(two.path.coords, one.path.length - one.stop_s, two.clear_s)
    assert asked.arcs and asked.pose_at(end) == fresh.pose_at(end) != before
