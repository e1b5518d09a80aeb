"""SimulatedVehicle: released waypoints, stop, timed lift and drop, odometry."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import box

from agents.vehicle import ActionRefused, SimulatedVehicle
from warehouse.floorplan import Floorplan

HALL = Floorplan("hall.mif", box(0, 0, 20, 10), box(15, 0, 15.2, 10), ())


def test_released_waypoints_are_driven_to_and_odometry_counts_the_distance() -> None:
    vehicle = SimulatedVehicle(HALL, (1.0, 1.0, 0.0))
    assert not vehicle.busy
    vehicle.release([(6.0, 1.0), (6.0, 5.0)])
    assert vehicle.busy
    assert vehicle.run_until_idle(60.0)
    assert math.dist(vehicle.pose[:2], (6.0, 5.0)) < 0.05
    assert vehicle.distance_m == pytest.approx(9.0, abs=0.05)
    assert vehicle.remaining_m == 0.0
    assert vehicle.wall_contacts == 0


def test_lift_keeps_the_vehicle_still_for_its_duration_then_it_carries() -> None:
    vehicle = SimulatedVehicle(HALL, (1.0, 1.0, 0.0))
    vehicle.lift(2.0)
    vehicle.release([(5.0, 1.0)])
    while vehicle.time < 2.0 - 1e-9:
        assert not vehicle.carrying
        vehicle.step()
        assert vehicle.pose[:2] == pytest.approx((1.0, 1.0), abs=1e-9)
    assert vehicle.carrying
    assert vehicle.run_until_idle(30.0)
    assert math.dist(vehicle.pose[:2], (5.0, 1.0)) < 0.05


def test_drop_takes_its_time_and_leaves_the_vehicle_empty() -> None:
    vehicle = SimulatedVehicle(HALL, (1.0, 1.0, 0.0))
    vehicle.lift(0.0)
    assert vehicle.carrying and not vehicle.busy
    vehicle.drop(1.5)
    assert vehicle.busy and vehicle.carrying
    assert vehicle.run_until_idle(5.0)
    assert not vehicle.carrying
    assert vehicle.time == pytest.approx(1.5)


def test_lift_while_driving_is_refused() -> None:
    vehicle = SimulatedVehicle(HALL, (1.0, 1.0, 0.0))
    vehicle.release([(8.0, 1.0)])
    vehicle.step()
    with pytest.raises(ActionRefused, match="while moving"):
        vehicle.lift(1.0)


def test_drop_without_a_pallet_and_lift_with_one_are_refused() -> None:
    vehicle = SimulatedVehicle(HALL, (1.0, 1.0, 0.0))
    with pytest.raises(ActionRefused, match="not carrying"):
        vehicle.drop(1.0)
    vehicle.lift(0.0)
    with pytest.raises(ActionRefused, match="already carrying"):
        vehicle.lift(1.0)


@pytest.mark.parametrize("duration", [-1.0, math.nan])
def test_a_negative_or_missing_duration_is_refused(duration: float) -> None:
    with pytest.raises(ActionRefused, match="duration"):
        SimulatedVehicle(HALL, (1.0, 1.0, 0.0)).lift(duration)


def test_stop_brakes_and_leaves_the_vehicle_idle_short_of_the_goal() -> None:
    vehicle = SimulatedVehicle(HALL, (1.0, 5.0, 0.0))
    vehicle.release([(13.0, 5.0)])
    while vehicle.speed < 1.5:
        vehicle.step()
    vehicle.stop()
    assert vehicle.run_until_idle(10.0)
    assert vehicle.pose[0] < 13.0 - 1.0
    assert abs(vehicle.speed) < 0.01


def test_a_route_into_a_wall_reports_the_contact() -> None:
    vehicle = SimulatedVehicle(HALL, (10.0, 5.0, 0.0))
    vehicle.release([(18.0, 5.0)])
    assert not vehicle.run_until_idle(10.0)
    assert vehicle.wall_contacts >= 1
    assert vehicle.pose[0] < 15.0


def test_run_until_idle_gives_up_after_max_s() -> None:
    vehicle = SimulatedVehicle(HALL, (1.0, 5.0, 0.0))
    vehicle.release([(13.0, 5.0)])
    assert not vehicle.run_until_idle(1.0)
    assert vehicle.time == pytest.approx(1.0)
    assert vehicle.busy


def test_two_vehicles_with_the_same_commands_end_bitwise_equal() -> None:
    def run() -> tuple[float, float, float]:
        vehicle = SimulatedVehicle(HALL, (1.0, 1.0, 0.2))
        vehicle.release([(6.0, 1.0), (6.0, 6.0), (2.0, 8.0)])
        vehicle.run_until_idle(60.0)
        return vehicle.pose

    assert run() == run()
