"""A virtual vehicle passes a lane's marks where the live service's legs end: one geometry."""

from __future__ import annotations

import pytest

from server.core.motion.legs import LaneGeometries, lane_legs
from server.core.motion.marks import MarkKind
from warehouse.agv import AGV, VehicleTiming
from warehouse.model import Warehouse
from warehousim.track import Track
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
