"""FleetState as a specification: moves, FIFO lane queues, capacity, direction, integrity.

The map used throughout:

    Dock-1 --d1-- a ====L (capacity 2)==== b --d2-- Dock-2
                  |                        |
                 la                        t1
                  |                        |
              Loading-A                 Truck-1
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

from server.core.scheduling.fleet_state import AtStation, FleetState, OnLane
from warehouse.model import NodeKind, Warehouse

STATIONS = {
    "Dock-1": NodeKind.DOCK,
    "Dock-2": NodeKind.DOCK,
    "Loading-A": NodeKind.LOADING,
    "Truck-1": NodeKind.UNLOADING,
}
LANES = [
    ("d1", "Dock-1", "a", 1),
    ("la", "Loading-A", "a", 1),
    ("L", "a", "b", 2),
    ("d2", "Dock-2", "b", 1),
    ("t1", "Truck-1", "b", 1),
]
TRIP_1 = ("Dock-1", "a", "Loading-A", "a", "b", "Truck-1", "b", "a", "Dock-1")

MapBuilder = Callable[..., Warehouse]


@pytest.fixture
def hall(make_map: MapBuilder) -> Warehouse:
    return make_map(LANES, STATIONS)


def two_on_l(hall: Warehouse) -> FleetState:
    """v1 in front and v2 behind it on L, both heading for b."""
    return FleetState.build(
        hall,
        {"v1": OnLane("L", "b"), "v2": OnLane("L", "b")},
        {"v1": ("b", "Dock-2"), "v2": ("b", "Truck-1", "b", "a", "Dock-1")},
        lane_order={"L": ("v1", "v2")},
    )


def test_build_queues_vehicles_on_their_lane_front_first(hall: Warehouse) -> None:
    state = two_on_l(hall)
    assert state.queues == {"L": ("v1", "v2")}
    assert state.is_front("v1") and not state.is_front("v2")


def test_leaving_a_station_enters_its_access_lane_and_consumes_the_station(hall: Warehouse) -> None:
    state = FleetState.build(hall, {"v1": AtStation("Dock-1")}, {"v1": TRIP_1})
    moved = state.advanced("v1")
    assert moved.positions["v1"] == OnLane("d1", "a")
    assert moved.paths["v1"] == TRIP_1[1:]
    assert moved.queues == {"d1": ("v1",)}


def test_entering_a_station_keeps_it_as_the_head_and_frees_the_lane(hall: Warehouse) -> None:
    state = FleetState.build(hall, {"v1": OnLane("la", "Loading-A")}, {"v1": TRIP_1[2:]})
    moved = state.advanced("v1")
    assert moved.positions["v1"] == AtStation("Loading-A")
    assert moved.paths["v1"] == TRIP_1[2:]
    assert moved.queues == {}
    assert moved.station_occupant("Loading-A") == "v1"


def test_crossing_an_intersection_moves_to_the_next_lane(hall: Warehouse) -> None:
    state = FleetState.build(hall, {"v1": OnLane("d1", "a")}, {"v1": ("a", "b", "Dock-2")})
    moved = state.advanced("v1")
    assert moved.positions["v1"] == OnLane("L", "b")
    assert moved.paths["v1"] == ("b", "Dock-2")
    assert moved.queues == {"L": ("v1",)}


def test_advancing_returns_a_new_state_and_leaves_the_old_one_as_it_was(hall: Warehouse) -> None:
    state = FleetState.build(hall, {"v1": AtStation("Dock-1")}, {"v1": TRIP_1})
    state.advanced("v1")
    assert state.positions["v1"] == AtStation("Dock-1")
    assert state.paths["v1"] == TRIP_1
    assert state.queues == {}


def test_a_finished_vehicle_has_nowhere_to_go(hall: Warehouse) -> None:
    state = FleetState.build(hall, {"v1": AtStation("Dock-1")}, {"v1": ("Dock-1",)})
    assert state.is_finished("v1")
    assert state.next_step("v1") is None
    assert not state.step_is_possible("v1")
    with pytest.raises(ValueError, match="nowhere to go"):
        state.advanced("v1")


def test_a_vehicle_on_the_last_lane_to_its_dock_is_not_finished(hall: Warehouse) -> None:
    state = FleetState.build(hall, {"v1": OnLane("d2", "Dock-2")}, {"v1": ("Dock-2",)})
    assert not state.is_finished("v1")
    assert state.next_step("v1") == AtStation("Dock-2")
    assert state.advanced("v1").is_finished("v1")


def test_a_follower_cannot_move_until_the_vehicle_ahead_has_left(hall: Warehouse) -> None:
    state = two_on_l(hall)
    assert not state.step_is_possible("v2")
    after = state.advanced("v1")
    assert after.queues["L"] == ("v2",)
    assert after.step_is_possible("v2")


def test_followers_join_the_back_of_the_queue(hall: Warehouse) -> None:
    state = FleetState.build(
        hall,
        {"v1": OnLane("L", "b"), "v2": OnLane("d1", "a")},
        {"v1": ("b", "Dock-2"), "v2": ("a", "b", "Truck-1", "b", "a", "Dock-1")},
    )
    assert state.step_is_possible("v2")
    assert state.advanced("v2").queues["L"] == ("v1", "v2")


def test_a_full_lane_takes_no_one_more(hall: Warehouse) -> None:
    state = FleetState.build(
        hall,
        {"v1": OnLane("L", "b"), "v2": OnLane("L", "b"), "v3": OnLane("la", "a")},
        {"v1": ("b", "Dock-2"), "v2": ("b", "Truck-1", "b", "a", "Dock-1"), "v3": ("a", "b")},
        lane_order={"L": ("v1", "v2")},
    )
    assert not state.can_enter_lane("L", "b")
    assert not state.step_is_possible("v3")


def test_a_lane_takes_no_one_driving_the_other_way(hall: Warehouse) -> None:
    state = FleetState.build(
        hall,
        {"v1": OnLane("L", "b"), "v2": AtStation("Truck-1")},
        {"v1": ("b", "Dock-2"), "v2": ("Truck-1", "b", "a", "Dock-1")},
    )
    assert state.can_enter_lane("L", "b")
    assert not state.can_enter_lane("L", "a")
    assert state.advanced("v2").positions["v2"] == OnLane("t1", "b")
    assert not state.advanced("v2").step_is_possible("v2")


def test_an_occupied_station_cannot_be_entered(hall: Warehouse) -> None:
    state = FleetState.build(
        hall,
        {"v1": AtStation("Truck-1"), "v2": OnLane("t1", "Truck-1")},
        {"v1": ("Truck-1",), "v2": ("Truck-1", "b", "a", "Dock-1")},
    )
    assert state.station_occupant("Truck-1") == "v1"
    assert not state.step_is_possible("v2")


def test_with_path_takes_a_vehicle_out_of_its_dock_on_a_new_route(hall: Warehouse) -> None:
    empty = FleetState.build(hall, {}, {})
    state = empty.with_path("v1", TRIP_1, AtStation("Dock-1"))
    assert state.positions == {"v1": AtStation("Dock-1")}
    assert state.paths["v1"] == TRIP_1
    assert empty.positions == {}


def test_with_path_on_the_same_lane_keeps_the_vehicles_place_in_the_queue(hall: Warehouse) -> None:
    state = two_on_l(hall).with_path("v1", ("b", "Truck-1", "b", "Dock-2"), OnLane("L", "b"))
    assert state.queues["L"] == ("v1", "v2")
    assert state.paths["v1"] == ("b", "Truck-1", "b", "Dock-2")


def test_with_path_elsewhere_takes_the_vehicle_off_its_old_lane(hall: Warehouse) -> None:
    state = two_on_l(hall).with_path("v1", ("Dock-2",), AtStation("Dock-2"))
    assert state.queues == {"L": ("v2",)}
    assert state.is_front("v2")


def test_without_removes_the_vehicle_everywhere(hall: Warehouse) -> None:
    state = two_on_l(hall).without("v1")
    assert state.vehicles == ["v2"]
    assert state.queues == {"L": ("v2",)}
    assert "v1" not in state.paths
    assert two_on_l(hall).without("v1").without("v2").queues == {}


@pytest.mark.parametrize(
    ("positions", "paths", "message"),
    [
        ({"v1": AtStation("Dock-1")}, {"v1": ()}, "empty path"),
        ({"v1": AtStation("Dock-1")}, {"v1": ("a", "Dock-1")}, "stands at Dock-1 but heads to a"),
        ({"v1": OnLane("d1", "a")}, {"v1": ("b", "Dock-2")}, "drives to a, heads to b"),
        ({"v1": AtStation("Dock-1")}, {"v1": ("Dock-1", "b")}, "no lane between Dock-1 and b"),
        (
            {"v1": AtStation("Truck-1"), "v2": AtStation("Truck-1")},
            {"v1": ("Truck-1",), "v2": ("Truck-1",)},
            "share a station",
        ),
        (
            {"v1": OnLane("t1", "b"), "v2": OnLane("t1", "b")},
            {"v1": ("b",), "v2": ("b",)},
            "holds 2 > capacity 1",
        ),
        (
            {"v1": OnLane("L", "b"), "v2": OnLane("L", "a")},
            {"v1": ("b",), "v2": ("a",)},
            "both ways",
        ),
    ],
)
def test_check_rejects_states_that_break_the_rules(
    hall: Warehouse, positions: dict, paths: dict, message: str
) -> None:
    with pytest.raises((ValueError, KeyError), match=message):
        FleetState.build(hall, positions, paths)


def test_check_rejects_a_queue_naming_a_vehicle_that_is_not_on_that_lane(hall: Warehouse) -> None:
    with pytest.raises(ValueError):
        FleetState.build(
            hall, {"v1": AtStation("Dock-1")}, {"v1": ("Dock-1",)}, lane_order={"L": ("v1",)}
        )


def test_check_rejects_a_vehicle_driving_to_a_node_its_lane_does_not_reach(
    hall: Warehouse,
) -> None:
    with pytest.raises(ValueError):
        FleetState.build(hall, {"v1": OnLane("d1", "b")}, {"v1": ("b", "Dock-2")})
