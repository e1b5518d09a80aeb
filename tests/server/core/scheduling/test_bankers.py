"""The safety policies as specifications, on hand-drawn maps where the answer is known.

Head-on map (every lane capacity 1; the corridor a-b is the only way to the truck):

    Dock-1 --d1--+
                 a ====ab==== b --t1-- Truck-1
    Dock-2 --d2--+

Loop map for modified Banker's (every lane capacity 1):

    k --K-- m ---L--- n --N-- p
            |         |       |
            Z      Dock-2     P
            |                 |
            z -------M------- y
            |
          Dock-1
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

from server.core.scheduling import bankers
from server.core.scheduling.fleet_state import AtStation, FleetState, OnLane
from server.core.scheduling.oracle import Oracle
from server.core.scheduling.policies import (
    Bankers,
    ModifiedBankers,
    Mutex,
    make_policy,
    physical_verdict,
)
from warehouse.model import NodeKind, Warehouse

HEAD_ON_LANES = [
    ("d1", "Dock-1", "a", 1),
    ("d2", "Dock-2", "a", 1),
    ("ab", "a", "b", 1),
    ("t1", "Truck-1", "b", 1),
]
HEAD_ON_STATIONS = {"Dock-1": NodeKind.DOCK, "Dock-2": NodeKind.DOCK, "Truck-1": NodeKind.UNLOADING}

LOOP_LANES = [
    ("K", "k", "m", 1),
    ("L", "m", "n", 1),
    ("N", "n", "p", 1),
    ("P", "p", "y", 1),
    ("M", "y", "z", 1),
    ("Z", "z", "m", 1),
    ("dock1", "Dock-1", "z", 1),
    ("dock2", "Dock-2", "n", 1),
]
LOOP_STATIONS = {"Dock-1": NodeKind.DOCK, "Dock-2": NodeKind.DOCK}

MapBuilder = Callable[..., Warehouse]


@pytest.fixture
def head_on(make_map: MapBuilder) -> Warehouse:
    return make_map(HEAD_ON_LANES, HEAD_ON_STATIONS)


@pytest.fixture
def loop(make_map: MapBuilder) -> Warehouse:
    return make_map(LOOP_LANES, LOOP_STATIONS)


def unloading_and_arriving(head_on: Warehouse) -> FleetState:
    """v1 unloads at Truck-1; v2 waits at a to drive through the corridor to the same truck."""
    return FleetState.build(
        head_on,
        {"v1": AtStation("Truck-1"), "v2": OnLane("d2", "a")},
        {"v1": ("Truck-1", "b", "a", "Dock-1"), "v2": ("a", "b", "Truck-1", "b", "a", "Dock-2")},
    )


def circling(loop: Warehouse) -> FleetState:
    """v1 waits at m to go round the loop; v2, on M, drives the other way round to n."""
    return FleetState.build(
        loop,
        {"v1": OnLane("K", "m"), "v2": OnLane("M", "z")},
        {"v1": ("m", "n", "p", "y", "z", "Dock-1"), "v2": ("z", "m", "n", "Dock-2")},
    )


# --- Banker's -------------------------------------------------------------------------------
def test_bankers_holds_vehicle_that_would_close_a_cycle(head_on: Warehouse) -> None:
    state = unloading_and_arriving(head_on)
    assert bankers.is_safe(state)
    verdict = Bankers().admits_move(state, "v2")
    assert not verdict.allowed
    assert verdict.reason.startswith("unsafe:")
    assert not Oracle().is_truly_safe(state.advanced("v2"))


def test_a_vehicle_is_in_the_way_of_whoever_needs_its_station_or_lane(head_on: Warehouse) -> None:
    state = unloading_and_arriving(head_on)
    assert bankers.in_the_way(state, "v2") == {"v1"}
    assert bankers.in_the_way(state, "v1") == set()
    entered = state.advanced("v2")
    assert bankers.in_the_way(entered, "v1") == {"v2"}


def test_bankers_lets_the_vehicle_in_the_way_go_first(head_on: Warehouse) -> None:
    state = unloading_and_arriving(head_on)
    assert bankers.finishing_order(state) == ["v1", "v2"]
    assert Bankers().admits_move(state, "v1").allowed


def test_bankers_lets_followers_share_a_lane(make_map: MapBuilder) -> None:
    hall = make_map(
        [
            ("d1", "Dock-1", "a", 1),
            ("d2", "Dock-2", "a", 1),
            ("ab", "a", "b", 2),
            ("t1", "Truck-1", "b", 1),
            ("t2", "Truck-2", "b", 1),
            ("bc", "b", "c", 1),
            ("ca", "c", "a", 1),
        ],
        {
            "Dock-1": NodeKind.DOCK,
            "Dock-2": NodeKind.DOCK,
            "Truck-1": NodeKind.UNLOADING,
            "Truck-2": NodeKind.UNLOADING,
        },
    )
    state = FleetState.build(
        hall,
        {"v1": OnLane("ab", "b"), "v2": OnLane("d2", "a")},
        {
            "v1": ("b", "Truck-1", "b", "c", "a", "Dock-1"),
            "v2": ("a", "b", "Truck-2", "b", "c", "a", "Dock-2"),
        },
    )
    assert Bankers().admits_move(state, "v2").allowed
    followed = state.advanced("v2")
    assert followed.queues["ab"] == ("v1", "v2")
    assert bankers.in_the_way(followed, "v2") == {"v1"}
    assert bankers.in_the_way(followed, "v1") == set()
    assert bankers.finishing_order(followed) == ["v1", "v2"]


def test_bankers_names_the_vehicles_that_could_not_finish(head_on: Warehouse) -> None:
    stuck = unloading_and_arriving(head_on).advanced("v2")
    assert bankers.finishing_order(stuck) is None
    assert bankers.blocked_vehicles(stuck) == ["v1", "v2"]
    assert Bankers().admits_state(stuck, "v2").reason == "unsafe: v1, v2 could not finish"


def test_blocked_vehicles_leaves_out_those_that_can_finish(head_on: Warehouse) -> None:
    stuck = unloading_and_arriving(head_on).advanced("v2")
    bystander = stuck.with_path("v3", ("Dock-1",), OnLane("d1", "Dock-1"))
    assert bankers.blocked_vehicles(bystander) == ["v1", "v2"]


def test_bankers_refuses_moves_that_are_physically_impossible(head_on: Warehouse) -> None:
    state = unloading_and_arriving(head_on).advanced("v2").advanced("v2")
    assert state.positions["v2"] == OnLane("t1", "Truck-1")
    verdict = Bankers().admits_move(state, "v2")
    assert verdict.reason == "station Truck-1 occupied by v1"
    assert Bankers().admits_move(state, "v1").reason == "lane t1 taken by v2"


def test_a_follower_is_held_as_queued(make_map: MapBuilder) -> None:
    hall = make_map([("d1", "Dock-1", "a", 2)], {"Dock-1": NodeKind.DOCK})
    state = FleetState.build(
        hall,
        {"v1": OnLane("d1", "Dock-1"), "v2": OnLane("d1", "Dock-1")},
        {"v1": ("Dock-1",), "v2": ("Dock-1",)},
        lane_order={"d1": ("v1", "v2")},
    )
    assert physical_verdict(state, "v2").reason == "queued behind another vehicle"
    assert physical_verdict(state.advanced("v1"), "v1").reason == "route ends here"


# --- modified Banker's ----------------------------------------------------------------------
def test_modified_bankers_admits_move_that_bankers_refuses(loop: Warehouse) -> None:
    state = circling(loop)
    assert bankers.is_safe(state)
    entered = state.advanced("v1")
    assert not bankers.is_safe(entered)
    assert not Bankers().admits_move(state, "v1").allowed
    verdict = ModifiedBankers().admits_move(state, "v1")
    assert verdict == verdict.__class__(True, "granted: safe once v1 advances")
    assert bankers.is_safe(entered.advanced("v1"))
    assert Oracle().is_truly_safe(entered)


def test_modified_bankers_tries_the_named_vehicle_as_the_witness_first(loop: Warehouse) -> None:
    entered = circling(loop).advanced("v1")
    verdict = ModifiedBankers().admits_state(entered, "v2")
    assert verdict.reason == "granted: safe once v2 advances"
    assert bankers.is_safe(entered.advanced("v2"))


def test_modified_bankers_holds_when_nobody_can_advance_to_safety(head_on: Warehouse) -> None:
    state = unloading_and_arriving(head_on)
    verdict = ModifiedBankers().admits_move(state, "v2")
    assert not verdict.allowed
    assert verdict.reason == "unsafe: v1, v2 could not finish"


# --- mutex ----------------------------------------------------------------------------------
def test_mutex_deadlocks_head_on(head_on: Warehouse) -> None:
    mutex = Mutex()
    state = unloading_and_arriving(head_on)
    assert mutex.admits_move(state, "v2").allowed
    state = state.advanced("v2")
    assert mutex.admits_move(state, "v1").allowed
    state = state.advanced("v1")
    assert state.positions == {"v1": OnLane("t1", "b"), "v2": OnLane("ab", "b")}
    assert not any(mutex.admits_move(state, v).allowed for v in state.vehicles)
    assert not Oracle().is_truly_safe(state)


def test_unknown_policy_names_the_known_ones() -> None:
    with pytest.raises(ValueError, match="choose one of modified_bankers, bankers, mutex"):
        make_policy("optimistic")


@pytest.mark.parametrize("name", ["mutex", "bankers", "modified_bankers"])
def test_policies_are_made_by_their_name(name: str) -> None:
    assert make_policy(name).name == name
