"""Lane occupancy from reported poses: capacity and direction, once per episode."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest

from server.lane_monitor import LaneMonitor
from warehouse.model import Warehouse


@pytest.fixture
def corridor(make_corridor: Callable[[int], Warehouse]) -> Warehouse:
    return make_corridor(2)


def test_two_vehicles_following_each_other_within_capacity_are_fine(
    corridor: Warehouse,
) -> None:
    monitor = LaneMonitor(corridor)
    assert monitor.observe("a", (8.0, 0.0, 0.0)) == []
    assert monitor.observe("b", (5.0, 0.0, 0.0)) == []
    assert monitor.violations == 0


def test_a_third_vehicle_on_a_lane_for_two_is_reported_once(corridor: Warehouse) -> None:
    monitor = LaneMonitor(corridor)
    monitor.observe("a", (12.0, 0.0, 0.0))
    monitor.observe("b", (8.0, 0.0, 0.0))
    (violation,) = monitor.observe("c", (4.0, 0.0, 0.0))
    assert violation.lane == "main" and "capacity 2" in violation.reason
    assert monitor.observe("c", (4.5, 0.0, 0.0)) == []
    assert monitor.violations == 1


def test_vehicles_facing_each_other_on_a_lane_are_reported(corridor: Warehouse) -> None:
    monitor = LaneMonitor(corridor)
    monitor.observe("a", (12.0, 0.0, 0.0))
    (violation,) = monitor.observe("b", (6.0, 0.0, math.pi))
    assert "both ways" in violation.reason


def test_a_vehicle_in_a_node_zone_or_off_the_lanes_is_on_no_lane(corridor: Warehouse) -> None:
    monitor = LaneMonitor(corridor)
    monitor.observe("a", (10.0, 0.0, 0.0))
    assert monitor.observe("b", (0.3, 0.0, math.pi)) == []  # crossing the west junction
    assert monitor.observe("c", (10.0, 2.0, math.pi)) == []  # beside the lane
