"""The pymunk world: walls stop the AGV, wheel speeds are capped, runs are deterministic."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import LineString, box

from sim2d.walls import WALL_RADIUS_M
from sim2d.world import World
from warehouse.agv import AGV
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan

WALL_X = 8.0


def _hall(obstacles: object = None) -> Floorplan:
    """A 10 m x 6 m hall with a 0.2 m thick wall across it at x = WALL_X."""
    walls = box(WALL_X, 0, WALL_X + 0.2, 6) if obstacles is None else obstacles
    return Floorplan(source="hall.mif", floor=box(0, 0, 10, 6), obstacles=walls, stations=())


def test_equal_wheel_speeds_drive_along_the_heading() -> None:
    world = World(_hall(), (2.0, 1.0, math.pi / 2))
    for _ in range(100):
        world.step(5.0, 5.0)
    x, y, theta = world.pose
    assert x == pytest.approx(2.0, abs=1e-6)
    assert y > 1.3
    assert theta == pytest.approx(math.pi / 2, abs=1e-6)
    assert world.speed == pytest.approx(0.5, abs=1e-6)


def test_wheel_speeds_are_clipped_to_the_agv_limit_of_two_metres_per_second() -> None:
    world = World(_hall(), (1.0, 3.0, 0.0))
    for _ in range(200):
        world.step(1000.0, 1000.0)
        assert world.speed <= AGV.max_speed_m_s + 1e-9
    assert world.speed == pytest.approx(AGV.max_speed_m_s)


def test_opposite_wheel_speeds_turn_on_the_spot() -> None:
    world = World(_hall(), (3.0, 3.0, 0.0))
    for _ in range(100):
        world.step(-2.0, 2.0)
    x, y, theta = world.pose
    assert (x, y) == pytest.approx((3.0, 3.0), abs=1e-6)
    assert theta > 0.5


def test_driving_into_a_wall_counts_a_contact_and_penetrates_at_most_a_centimetre() -> None:
    world = World(_hall(), (2.0, 3.0, 0.0))
    deepest = 0.0
    for _ in range(600):
        world.step(20.0, 20.0)
        front = world.pose[0] + AGV.length_m / 2
        deepest = max(deepest, front - (WALL_X - WALL_RADIUS_M))
    assert world.wall_contacts >= 1
    assert deepest <= 0.01
    assert abs(world.speed) < 0.05


def test_a_line_obstacle_is_a_wall_too() -> None:
    world = World(_hall(LineString([(WALL_X, 0), (WALL_X, 6)])), (2.0, 3.0, 0.0))
    for _ in range(600):
        world.step(20.0, 20.0)
    assert world.wall_contacts >= 1
    assert world.pose[0] < WALL_X


def test_the_floor_boundary_is_a_wall() -> None:
    world = World(_hall(box(20, 20, 21, 21)), (5.0, 3.0, math.pi))
    for _ in range(600):
        world.step(20.0, 20.0)
    assert world.wall_contacts >= 1
    assert world.pose[0] - AGV.length_m / 2 > -0.01


def test_driving_in_free_space_touches_no_wall() -> None:
    world = World(_hall(), (1.0, 3.0, 0.0))
    for _ in range(200):
        world.step(10.0, 10.0)
    assert world.wall_contacts == 0


def test_time_is_steps_times_dt() -> None:
    world = World(_hall(), (1.0, 3.0, 0.0), dt=0.02)
    for _ in range(50):
        world.step(0.0, 0.0)
    assert world.time == 1.0


def test_two_runs_with_the_same_inputs_end_bitwise_equal() -> None:
    def run() -> list[tuple[float, float, float]]:
        world = World(_hall(), (1.0, 2.0, 0.3))
        poses = []
        for i in range(800):
            world.step(20.0 * math.sin(i / 50), 15.0)
            poses.append(world.pose)
        return poses

    assert run() == run()


def test_start_inside_an_obstacle_is_rejected_naming_the_file() -> None:
    with pytest.raises(MapError, match=r"hall\.mif: start pose \(8\.100, 3\.000\) is inside"):
        World(_hall(), (8.1, 3.0, 0.0))


def test_start_outside_the_floor_is_rejected() -> None:
    with pytest.raises(MapError, match="outside the floor"):
        World(_hall(), (-1.0, 3.0, 0.0))


def test_non_finite_start_pose_is_rejected() -> None:
    with pytest.raises(MapError, match="not three finite numbers"):
        World(_hall(), (1.0, math.nan, 0.0))


@pytest.mark.parametrize("dt", [0.0, -0.01, math.inf])
def test_time_step_must_be_positive_and_finite(dt: float) -> None:
    with pytest.raises(ValueError, match="time step"):
        World(_hall(), (1.0, 3.0, 0.0), dt=dt)


def test_non_finite_wheel_speed_is_rejected() -> None:
    world = World(_hall(), (1.0, 3.0, 0.0))
    with pytest.raises(ValueError, match="wheel speed"):
        world.step(math.nan, 0.0)
