"""PathFollower driving the pymunk AGV: speed profile, path tracking, extend and stop."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.affinity import rotate, translate
from shapely.geometry import GeometryCollection, LineString, Point, Polygon, box
from shapely.ops import unary_union

from agents.controller import PathFollower
from sim2d.world import World
from warehouse.agv import AGV, Turns, VehicleTiming
from warehouse.arc_turn import fit_arc
from warehouse.floorplan import Floorplan

DT = 0.01
OPEN_HALL = Floorplan("open.mif", box(-30, -30, 30, 30), GeometryCollection(), ())
Pose = tuple[float, float, float]
SPOT = VehicleTiming(turns=Turns.SPOT)


@dataclass
class Trace:
    world: World
    follower: PathFollower
    poses: list[Pose] = field(default_factory=list)
    speeds: list[float] = field(default_factory=list)

    def max_distance_to(self, line: LineString) -> float:
        return max(line.distance(Point(x, y)) for x, y, _ in self.poses)


def drive(
    path: list[tuple[float, float]],
    start: Pose = (0.0, 0.0, 0.0),
    floorplan: Floorplan = OPEN_HALL,
    max_s: float = 60.0,
    on_step: Callable[[Trace], None] | None = None,
    timing: VehicleTiming = SPOT,
) -> Trace:
    """Run follower + world until the follower is done (or `max_s` simulated seconds); spot
    turns unless `timing` says (the polyline tests; arcs are tested on their own below)."""
    trace = Trace(World(floorplan, start, DT), PathFollower(AGV, timing))
    trace.follower.set_path(path)
    world, follower = trace.world, trace.follower
    while world.time < max_s:
        if on_step is not None:
            on_step(trace)
        world.step(*follower.command(world.pose, world.speed, DT))
        trace.poses.append(world.pose)
        trace.speeds.append(world.speed)
        if follower.done:
            break
    return trace


def peak_acceleration(speeds: list[float], window: int = 10) -> float:
    """Largest |dv/dt| between speeds sampled `window` steps apart."""
    return max(abs(b - a) / (window * DT) for a, b in zip(speeds, speeds[window:], strict=False))


def test_straight_path_ends_within_5_cm_below_2_m_s_and_within_the_accel_limit() -> None:
    trace = drive([(12.0, 0.0)])
    x, y, _ = trace.world.pose
    assert trace.follower.done
    assert math.hypot(x - 12.0, y) < 0.05
    assert max(trace.speeds) <= AGV.max_speed_m_s + 1e-9
    assert max(trace.speeds) == pytest.approx(AGV.max_speed_m_s)
    assert peak_acceleration(trace.speeds) <= AGV.max_accel_m_s2 * 1.05


def test_the_final_waypoint_is_never_passed() -> None:
    trace = drive([(6.0, 0.0)])
    assert max(x for x, _, _ in trace.poses) <= 6.0 + 1e-3


def test_l_shaped_path_stays_within_15_cm_of_the_polyline() -> None:
    path = [(6.0, 0.0), (6.0, 5.0)]
    trace = drive(path)
    assert trace.follower.done
    assert trace.max_distance_to(LineString([(0.0, 0.0), *path])) <= 0.15
    assert math.dist(trace.world.pose[:2], path[-1]) < 0.05


def test_u_turn_at_a_station_leaf_stays_within_15_cm_and_comes_back_on_the_lane() -> None:
    path = [(5.0, 0.0), (8.0, 0.0), (5.0, 0.0), (5.0, -4.0)]
    trace = drive(path)
    assert trace.follower.done
    assert trace.max_distance_to(LineString([(0.0, 0.0), *path])) <= 0.15
    assert max(x for x, _, _ in trace.poses) <= 8.0 + 1e-3
    assert math.dist(trace.world.pose[:2], path[-1]) < 0.05


def test_a_sharp_corner_is_taken_by_stopping_and_turning_on_the_spot() -> None:
    trace = drive([(5.0, 0.0), (5.0, 5.0)])
    at_corner = [
        (speed, theta)
        for (x, y, theta), speed in zip(trace.poses, trace.speeds, strict=True)
        if math.hypot(x - 5.0, y) < 0.02
    ]
    assert min(abs(speed) for speed, _ in at_corner) < 0.01
    headings = [theta for _, theta in at_corner]
    assert min(headings) < 0.05 and max(headings) > math.pi / 2 - 0.05


def test_a_gentle_bend_is_driven_through_slower_but_without_stopping() -> None:
    path = [(5.0, 0.0), (10.0, 1.5)]  # a 17 degree bend
    trace = drive(path)
    near_bend = [s for (x, y, _), s in zip(trace.poses, trace.speeds, strict=True) if 4.0 < x < 6.0]
    assert 0.2 < min(near_bend) < AGV.max_speed_m_s * 0.9
    assert trace.max_distance_to(LineString([(0.0, 0.0), *path])) <= 0.15


def test_extend_before_the_end_gives_no_stop_at_the_old_end() -> None:
    def extend_once(trace: Trace) -> None:
        if trace.world.time == pytest.approx(1.5):
            trace.follower.extend([(12.0, 0.0)])

    trace = drive([(6.0, 0.0)], on_step=extend_once)
    near_joint = [
        s for (x, _, _), s in zip(trace.poses, trace.speeds, strict=True) if 4.0 < x < 8.0
    ]
    assert min(near_joint) > 1.5
    assert math.dist(trace.world.pose[:2], (12.0, 0.0)) < 0.05


def test_extend_after_arrival_starts_from_where_the_vehicle_stands() -> None:
    trace = drive([(3.0, 0.0)])
    trace.follower.extend([(3.0, 0.0), (3.0, 2.0)])
    assert not trace.follower.done
    world = trace.world
    while not trace.follower.done and world.time < 30:
        world.step(*trace.follower.command(world.pose, world.speed, DT))
    assert math.dist(world.pose[:2], (3.0, 2.0)) < 0.05


def test_stop_brakes_at_the_accel_limit_and_forgets_the_rest() -> None:
    stopped_at: list[float] = []

    def stop_at_full_speed(trace: Trace) -> None:
        if not stopped_at and trace.world.speed >= AGV.max_speed_m_s - 1e-9:
            stopped_at.append(trace.world.pose[0])
            trace.follower.stop()

    trace = drive([(20.0, 0.0)], on_step=stop_at_full_speed)
    braking_m = AGV.max_speed_m_s**2 / (2 * AGV.max_accel_m_s2)
    assert trace.follower.done
    assert trace.follower.remaining_m == 0.0
    assert trace.world.pose[0] == pytest.approx(stopped_at[0] + braking_m, abs=0.05)
    assert peak_acceleration(trace.speeds) <= AGV.max_accel_m_s2 * 1.05


def test_two_runs_give_bitwise_equal_poses() -> None:
    path = [(4.0, 0.0), (6.0, 1.0), (6.0, 4.0), (2.0, 4.0)]
    assert drive(path).poses == drive(path).poses


def test_done_and_remaining_distance_follow_the_released_path() -> None:
    follower = PathFollower(AGV, SPOT)
    assert follower.done and follower.remaining_m == 0.0
    follower.set_path([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)])
    assert not follower.done
    assert follower.remaining_m == pytest.approx(7.0)
    follower.command((0.0, 0.0, 0.0), 0.0, DT)
    assert follower.remaining_m == pytest.approx(7.0)
    follower.extend([(0.0, 4.0)])
    assert follower.remaining_m == pytest.approx(10.0)


def test_a_first_waypoint_where_the_vehicle_stands_does_not_make_it_turn() -> None:
    follower = PathFollower()
    follower.set_path([(0.02, 0.01), (5.0, 0.0)])
    left, right = follower.command((0.0, 0.0, 0.0), 0.0, DT)
    assert left == pytest.approx(right)
    assert left > 0


def test_stop_without_a_path_and_an_empty_path_leave_the_vehicle_standing() -> None:
    follower = PathFollower()
    follower.stop()
    follower.set_path([])
    assert follower.command((0.0, 0.0, 0.0), 0.0, DT) == (0.0, 0.0)
    assert follower.done


def test_non_finite_waypoints_are_rejected() -> None:
    with pytest.raises(ValueError, match="waypoint"):
        PathFollower().set_path([(1.0, math.inf)])


def _shelf_hall() -> Floorplan:
    """A 20 m x 12 m hall: three shelf rows (one slightly rotated) with 2 m aisles between."""
    shelves = [box(2, 2, 18, 3), box(2, 5, 18, 6), rotate(box(2, 8, 18, 9), 1.0)]
    pillar = translate(Polygon([(0, 0), (0.4, 0), (0.4, 0.4), (0, 0.4)]), 19.3, 0.2)
    return Floorplan("shelves.mif", box(0, 0, 20, 12), unary_union([*shelves, pillar]), ())


def test_a_route_through_shelf_aisles_touches_no_wall() -> None:
    hall = _shelf_hall()
    path = [(1.0, 4.0), (19.0, 4.0), (19.0, 7.0), (1.0, 7.0), (1.0, 10.5), (19.0, 10.5)]
    trace = drive(path, start=(1.0, 1.0, 0.0), floorplan=hall, max_s=120.0)
    assert trace.follower.done
    assert trace.world.wall_contacts == 0
    assert trace.max_distance_to(LineString([(1.0, 1.0), *path])) <= 0.15


@settings(max_examples=12, deadline=None)
@given(
    heading=st.floats(-math.pi, math.pi),
    first=st.floats(0.5, 6.0),
    bend=st.floats(-math.pi, math.pi),
    second=st.floats(0.5, 6.0),
)
@example(heading=0.75, first=0.5, bend=0.0, second=0.5)  # an arc from rest once ended 7 cm off
def test_any_two_leg_path_ends_at_its_final_waypoint_without_passing_it(
    heading: float, first: float, bend: float, second: float
) -> None:
    a = (first * math.cos(heading), first * math.sin(heading))
    b = (a[0] + second * math.cos(heading + bend), a[1] + second * math.sin(heading + bend))
    trace = drive([a, b], start=(0.0, 0.0, 0.0))
    assert trace.follower.done
    assert math.dist(trace.world.pose[:2], b) < 0.05
    ux, uy = (b[0] - a[0]) / second, (b[1] - a[1]) / second
    assert all((x - b[0]) * ux + (y - b[1]) * uy <= 1e-3 for x, y, _ in trace.poses[-300:])


def _body(x: float, y: float, heading: float) -> Polygon:
    body = box(-AGV.length_m / 2, -AGV.width_m / 2, AGV.length_m / 2, AGV.width_m / 2)
    return translate(rotate(body, heading, origin=(0, 0), use_radians=True), x, y)


def _corner_run(timing: VehicleTiming, together: bool) -> float:
    """Drive (0,0) -> (6,0) -> (6,6), the lane after the corner released with the corner
    (`together`: the grant that leads on is in hand) or only once the vehicle is on its way.
    Checks the footprint stays in the lanes' corridor; returns the slowest speed within 0.5 m
    of the corner."""
    world = World(OPEN_HALL, (0.0, 0.0, 0.0), DT)
    follower = PathFollower(AGV, timing)
    follower.extend([(5.0, 0.0)])
    follower.extend([(6.0, 0.0), (6.0, 1.0), (6.0, 6.0)] if together else [(6.0, 0.0)])
    corridor = LineString([(0, 0), (6, 0), (6, 6)]).buffer(0.545).buffer(1e-3)
    slowest = math.inf
    while world.time < 40.0 and not (follower.done and world.time > 1.0):
        if not together and 1.0 <= world.time < 1.0 + DT:
            follower.extend([(6.0, 1.0), (6.0, 6.0)])
        world.step(*follower.command(world.pose, world.speed, DT))
        x, y, heading = world.pose
        assert corridor.contains(_body(x, y, heading))
        if math.dist((x, y), (6.0, 0.0)) < 0.5:
            slowest = min(slowest, world.speed)
    assert math.dist(world.pose[:2], (6.0, 6.0)) < 0.05
    return slowest


def test_an_arc_is_driven_through_a_corner_whose_next_lane_came_with_it() -> None:
    arcs = VehicleTiming(turns=Turns.ARC)
    slowest = _corner_run(arcs, together=True)
    arc = fit_arc((6.0, 0.0), 0.0, math.pi / 2, 1.0, 1.0, AGV, arcs)
    assert arc is not None
    assert 0.5 * arc.speed_m_s(1.0, AGV.max_speed_m_s) < slowest
    assert slowest <= arc.speed_m_s(1.0, AGV.max_speed_m_s) + 0.05


def test_a_corner_is_stopped_at_when_the_next_lane_is_not_known_there_or_arcs_are_off() -> None:
    assert _corner_run(VehicleTiming(turns=Turns.ARC), together=False) < 0.05
    assert _corner_run(VehicleTiming(turns=Turns.SPOT), together=True) < 0.05


@settings(max_examples=12, deadline=None)
@given(bend_deg=st.floats(46.0, 120.0), left=st.booleans(), room=st.floats(0.6, 3.0))
def test_any_junction_bend_is_driven_through_inside_the_corridor(
    bend_deg: float, left: bool, room: float
) -> None:
    """Stop point `room` before the junction, clear point `room` after it, all in one grant."""
    bend = math.radians(bend_deg) * (1 if left else -1)
    corner = (6.0, 0.0)
    out = [(6.0 + k * math.cos(bend), k * math.sin(bend)) for k in (room, room + 5.0)]
    world = World(OPEN_HALL, (0.0, 0.0, 0.0), DT)
    follower = PathFollower(AGV, VehicleTiming(turns=Turns.ARC))
    follower.extend([(6.0 - room, 0.0)])
    follower.extend([corner, *out])
    corridor = LineString([(0.0, 0.0), corner, out[-1]]).buffer(0.545).buffer(0.02)
    slowest = math.inf
    while world.time < 40.0 and not (follower.done and world.time > 1.0):
        world.step(*follower.command(world.pose, world.speed, DT))
        x, y, heading = world.pose
        assert corridor.contains(_body(x, y, heading))
        if math.dist((x, y), corner) < 0.3:
            slowest = min(slowest, world.speed)
    assert slowest > 0.2
    assert math.dist(world.pose[:2], out[-1]) < 0.05
