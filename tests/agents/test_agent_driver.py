"""VehicleDriver: GoTo commands in, POSE/DONE/FAIL/CONTACT out, on simulated time only."""

from __future__ import annotations

import math

from shapely.geometry import box

from agents.driver import POSE_PERIOD_S, UNKNOWN_PALLET, VehicleDriver
from agents.vehicle import SimulatedVehicle
from protocol.messages import Contact, Done, Drop, Fail, GoTo, Lift, Pose, Stop, VehicleMessage
from warehouse.agv import Turns, VehicleTiming
from warehouse.floorplan import Floorplan, StationMark
from warehouse.model import NodeKind

HALL = Floorplan(
    "hall.mif",
    box(0, 0, 20, 10),
    box(15, 0, 15.2, 10),
    (StationMark("Loading-A", NodeKind.LOADING, 6.0, 5.0, "A", 3),),
)


def _driver(start: tuple[float, float, float] = (1.0, 1.0, 0.0)) -> VehicleDriver:
    return VehicleDriver(SimulatedVehicle(HALL, start), HALL.stations)


def _run(driver: VehicleDriver, until_s: float) -> list[VehicleMessage]:
    """Advance through every DONE up to `until_s`, as the agent's clock does over many ticks."""
    out: list[VehicleMessage] = []
    while driver.vehicle.time < until_s - 1e-9:
        out.extend(driver.advance(until_s))
    return out


def _not_poses(messages: list) -> list:
    return [m for m in messages if not isinstance(m, Pose)]


def test_two_gotos_are_done_in_order_and_the_vehicle_drives_through_the_first_end() -> None:
    driver = _driver()
    driver.accept(GoTo(1, ((6.0, 1.0),)))
    driver.accept(GoTo(2, ((11.0, 1.0),)))
    speed_at_first_done = None
    events = []
    while driver.vehicle.time < 30.0:
        for message in driver.advance(driver.vehicle.time + 0.1):
            if isinstance(message, Done) and message.seq == 1:
                speed_at_first_done = driver.vehicle.speed
            events.append(message)
    assert _not_poses(events) == [Done(1), Done(2)]
    assert speed_at_first_done is not None and speed_at_first_done > 1.5
    assert math.dist(driver.vehicle.pose[:2], (11.0, 1.0)) < 0.05


def test_done_for_a_goto_comes_when_its_last_waypoint_is_reached() -> None:
    driver = _driver()
    driver.accept(GoTo(1, ((6.0, 1.0), (6.0, 4.0))))
    for message in _run(driver, 30.0):
        if isinstance(message, Done):
            assert math.dist(driver.vehicle.pose[:2], (6.0, 4.0)) < 0.02
            return
    raise AssertionError("no DONE")


def test_poses_come_at_least_ten_times_per_simulated_second_while_moving() -> None:
    driver = _driver()
    driver.accept(GoTo(1, ((9.0, 1.0),)))
    times = [m.t for m in _run(driver, 10.0) if isinstance(m, Pose)]
    assert len(times) > 20
    assert max(b - a for a, b in zip(times, times[1:], strict=False)) <= POSE_PERIOD_S + 1e-6
    assert times == sorted(times)


def test_lift_waits_for_the_vehicle_to_arrive_then_carries_the_station_pallet() -> None:
    driver = _driver()
    driver.accept(GoTo(1, ((6.0, 1.0), (6.0, 5.0))))
    driver.accept(Lift(2))
    events = _run(driver, 40.0)
    assert _not_poses(events) == [Done(1), Done(2)]
    done_lift = events.index(Done(2))
    pose_before = events[done_lift - 1]
    assert isinstance(pose_before, Pose) and pose_before.load == "A"
    arrived = next(m.t for m in events if isinstance(m, Pose) and m.y > 4.99 and m.speed == 0)
    assert pose_before.t - arrived >= 10.0 - 0.02
    assert driver.pose().load == "A"


def test_lift_away_from_any_station_still_carries_an_unknown_pallet_and_drop_empties() -> None:
    driver = _driver()
    driver.accept(Lift(1))
    driver.accept(Drop(2))
    events = _not_poses(_run(driver, 25.0))
    assert events == [Done(1), Done(2)]
    assert driver.load is None
    lifted = _driver()
    lifted.accept(Lift(1))
    _run(lifted, 11.0)
    assert lifted.load == UNKNOWN_PALLET


def test_stop_brakes_and_fails_every_goto_it_cancels_then_is_done_at_rest() -> None:
    driver = _driver()
    driver.accept(GoTo(1, ((9.0, 1.0),)))
    driver.accept(GoTo(2, ((12.0, 1.0),)))
    _run(driver, 3.0)
    cancelled = driver.accept(Stop(3))
    assert [m.seq for m in cancelled if isinstance(m, Fail)] == [1, 2]
    events = _run(driver, 10.0)
    assert _not_poses(events) == [Done(3)]
    assert abs(driver.vehicle.speed) < 0.01
    assert driver.vehicle.pose[0] < 8.0


def test_wall_contacts_are_reported_when_the_count_changes() -> None:
    driver = _driver((13.0, 5.0, 0.0))
    driver.accept(GoTo(1, ((17.0, 5.0),)))
    contacts = [m for m in _run(driver, 10.0) if isinstance(m, Contact)]
    assert contacts and contacts[0] == Contact(1)
    assert [c.count for c in contacts] == sorted({c.count for c in contacts})


def test_after_forget_commands_the_vehicle_brakes_and_drives_nothing_more() -> None:
    driver = _driver()
    start = driver.vehicle.pose[:2]
    driver.accept(GoTo(1, ((6.0, 1.0),)))
    _run(driver, 1.0)
    driver.forget_commands()
    assert _not_poses(_run(driver, 20.0)) == []
    assert math.dist(driver.vehicle.pose[:2], (6.0, 1.0)) > 2.0
    assert math.dist(driver.vehicle.pose[:2], start) < 1.5


def test_a_lift_with_a_pallet_on_board_is_done_at_once() -> None:
    driver = _driver()
    driver.accept(Lift(1))
    _run(driver, 15.0)
    assert driver.load is not None
    assert driver.accept(Lift(2)) == [Done(2)]
    driver.accept(Drop(3))
    _run(driver, 30.0)
    assert driver.load is None
    assert driver.accept(Drop(4)) == [Done(4)]


def test_advance_pauses_right_after_a_done_so_the_supervisor_can_answer() -> None:
    driver = _driver()
    driver.accept(GoTo(1, ((6.0, 1.0),)))
    messages = driver.advance(30.0)
    assert messages[-1] == Done(1)
    assert driver.vehicle.time < 30.0


def test_done_comes_at_each_goto_end_when_the_path_between_is_rounded() -> None:
    """Tails are measured on the driven path: the arc through (6, 1) shortens it, and each
    DONE still comes where its GOTO's last waypoint is (the supervisor's mark)."""
    driver = VehicleDriver(
        SimulatedVehicle(HALL, (1.0, 1.0, 0.0), timing=VehicleTiming(turns=Turns.ARC)),
        HALL.stations,
    )
    ends = {1: (5.0, 1.0), 2: (6.0, 2.0), 3: (6.0, 4.0)}
    driver.accept(GoTo(1, (ends[1],)))
    driver.accept(GoTo(2, ((6.0, 1.0), ends[2])))
    driver.accept(GoTo(3, (ends[3],)))
    done_at = {}
    slowest = math.inf
    while driver.vehicle.time < 30.0:
        for message in driver.advance(driver.vehicle.time + 0.05):
            if isinstance(message, Done):
                done_at[message.seq] = driver.vehicle.pose[:2]
        if math.dist(driver.vehicle.pose[:2], (6.0, 1.0)) < 0.5:
            slowest = min(slowest, driver.vehicle.speed)
    assert sorted(done_at) == [1, 2, 3]
    for seq, end in ends.items():
        assert math.dist(done_at[seq], end) < 0.06
    assert slowest > 0.3  # the corner was driven through, not stopped at
