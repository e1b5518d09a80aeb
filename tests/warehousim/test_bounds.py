"""Makespan and distance bounds: exact on tiny layouts, never above an observed run."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from server.core.motion.legs import LaneGeometry
from warehouse.agv import AGV, Turns, VehicleTiming
from warehouse.arc_turn import fit_arc
from warehouse.assets import maps_dir
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehouse.orders.missions import Mission
from warehousim.bounds import distance_bound, makespan_bound
from warehousim.engine import Engine, SimConfig
from warehousim.leg_times import LegTimes
from warehousim.runner import SCENARIOS, run_scenario, run_simulation, scenario_files

TURN_RATE = 1.5


def _corridor(bend: bool) -> Warehouse:
    """Dock -> junction -> loading station, with a right angle at the junction if `bend`."""
    far = (10.0, 12.0) if bend else (22.0, 0.0)
    nodes = {
        "Dock-1": Node("Dock-1", NodeKind.DOCK, 0.0, 0.0),
        "j": Node("j", NodeKind.INTERSECTION, 10.0, 0.0),
        "Loading-A": Node("Loading-A", NodeKind.LOADING, *far, pallet="A"),
    }
    lanes = {
        "l1": Lane("l1", "Dock-1", "j", ((0.0, 0.0), (10.0, 0.0))),
        "l2": Lane("l2", "j", "Loading-A", ((10.0, 0.0), far)),
    }
    return Warehouse(nodes, lanes)


def _legs(warehouse: Warehouse) -> LegTimes:
    return LegTimes(warehouse, AGV, VehicleTiming(turn_rate_rad_s=TURN_RATE, turns=Turns.SPOT))


def test_a_straight_leg_takes_one_accelerate_cruise_brake_profile() -> None:
    legs = _legs(_corridor(bend=False))
    seconds = legs.seconds("Dock-1", "Loading-A", heading=0.0)
    assert seconds == pytest.approx(22.0 / 2.0 + 2.0 / 1.0)  # L / v + v / a


def test_a_right_angle_costs_a_stop_and_a_spot_turn() -> None:
    legs = _legs(_corridor(bend=True))
    seconds = legs.seconds("Dock-1", "Loading-A", heading=0.0)
    assert seconds == pytest.approx(10 / 2 + 2 + (math.pi / 2) / TURN_RATE + 12 / 2 + 2)


def test_a_right_angle_driven_as_an_arc_costs_no_stop_and_is_shorter() -> None:
    warehouse = _corridor(bend=True)
    timing = VehicleTiming(turn_rate_rad_s=TURN_RATE, turns=Turns.ARC)
    legs = LegTimes(warehouse, AGV, timing)
    seconds = legs.seconds("Dock-1", "Loading-A", heading=0.0)
    one = LaneGeometry.of(warehouse, AGV, "l1", "Dock-1")
    two = LaneGeometry.of(warehouse, AGV, "l2", "j")
    room_in = one.path.length - one.stop_s
    arc = fit_arc((10.0, 0.0), 0.0, math.pi / 2, room_in, two.clear_s, AGV, timing)
    assert arc is not None
    # one run: 22 m less the arc's shortening at v, one accelerate-and-brake overhead
    assert seconds == pytest.approx((22 - arc.shortening_m) / 2 + 2)
    engine = Engine(warehouse, [], ["Dock-1"], SimConfig(timing=timing))
    vehicle = engine.vehicles["agv-1"]
    vehicle.release_lane(0.0, one)
    vehicle.release_lane(0.0, two)
    vehicle.release_station(0.0, "Loading-A")
    t = 0.0
    while (at := vehicle.next_wake(t)) is not None and at < 100.0:
        t = max(at, t + 1e-9)
        vehicle.wake(t)
    assert len(vehicle.track.arcs) == 1 and not vehicle.track.turn_points
    assert seconds <= vehicle.profile.end_time  # the bound is below the driven leg


def test_a_short_run_never_reaches_top_speed() -> None:
    legs = _legs(_corridor(bend=False))
    assert legs.overhead_s(1.0) + 1.0 / 2.0 == pytest.approx(2.0)  # 2 sqrt(L / a)
    assert legs.overhead_s(0.0) == 0.0


def test_leaving_a_station_starts_with_turning_round() -> None:
    legs = _legs(_corridor(bend=False))
    back = legs.seconds("Loading-A", "Dock-1")  # arrived facing east, must face west
    assert back == pytest.approx(math.pi / TURN_RATE + 22.0 / 2.0 + 2.0)
    assert legs.turn_round_s("Loading-A") == pytest.approx(math.pi / TURN_RATE)


def test_one_vehicle_work_bound_adds_up_its_missions() -> None:
    warehouse = _corridor(bend=False)
    legs = _legs(warehouse)
    missions = tuple(Mission(f"m{k}", "o", "Dock-1", 1, 0, "A", "Loading-A") for k in range(2))
    bound = makespan_bound([(missions,)], ["Dock-1"], legs, 10.0, 10.0)
    there = 22.0 / 2.0 + 2.0
    round_trip = 2 * (math.pi / TURN_RATE + there)
    # dock -> load, lift, back, drop; then load again from the dock and back
    expected = there + 2 * (10.0 + 10.0) + round_trip + (math.pi / TURN_RATE + there)
    assert bound.work_s == pytest.approx(expected)
    assert distance_bound([(missions,)], ["Dock-1"], lambda a, b: 0.0 if a == b else 22.0) == 88.0


def test_a_pipelined_chain_waits_only_for_the_truck_to_be_free() -> None:
    """Pipelined, the second group's pallet may be on board before the first is dropped: the
    chain counts only the turn round and the drop between them (not a lift and a leg)."""
    warehouse = _corridor(bend=False)
    legs = _legs(warehouse)
    early = Mission("o/s2/A/1", "o", "Dock-1", 2, 0, "A", "Loading-A")
    late = Mission("o/s1/A/1", "o", "Dock-1", 1, 1, "A", "Loading-A")
    groups = [((early,), (late,))]
    strict = makespan_bound(groups, ["Dock-1"], legs, 10.0, 10.0)
    pipelined = makespan_bound(groups, ["Dock-1"], legs, 10.0, 10.0, pipelined=True)
    own = 10.0 + legs.seconds("Loading-A", "Dock-1") + 10.0
    turn_and_drop = legs.turn_round_s("Dock-1") + 10.0
    assert strict.chain_s - pipelined.chain_s == pytest.approx(own - turn_and_drop)


def test_bounds_of_the_paper_scenario_are_below_its_run() -> None:
    result = run_scenario("s1")
    assert 0 < result["lower_bound_s"] <= result["makespan_s"]
    assert 0 < result["distance_bound_m"] <= result["distance_m"]
    assert result["gap_to_lower_bound_pct"] >= 0 and result["gap_to_distance_bound_pct"] >= 0
    assert result["lower_bound_s"] == max(result["bounds"].values())


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    scenario=st.sampled_from(SCENARIOS),
    corridor_map=st.booleans(),
    vehicles=st.integers(1, 4),
    planner=st.sampled_from(["munkres_sa", "munkres", "greedy", "cyclic"]),
    seed=st.integers(0, 2**16),
)
def test_no_run_beats_its_bounds(
    scenario: str, corridor_map: bool, vehicles: int, planner: str, seed: int
) -> None:
    map_path, orders = scenario_files(scenario)
    if corridor_map:
        map_path = maps_dir() / "narrow.mif"
    result = run_simulation(map_path, orders, vehicles=vehicles, planner=planner, seed=seed)
    assert result["pallets_delivered"] == result["pallets_ordered"]
    assert result["lower_bound_s"] <= result["makespan_s"]
    assert result["distance_bound_m"] <= result["distance_m"]
