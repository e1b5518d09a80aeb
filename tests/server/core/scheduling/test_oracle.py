"""The exhaustive oracle, and the policies' soundness measured against it.

Soundness: whatever move or route a Banker's policy admits, the state it leads to is truly
safe (some schedule still finishes every route). Checked on random reachable states of small
generated maps (up to 4 vehicles, about 20 lanes), reached by random moves under mutex (which
wanders into unsafe states too) and under modified Banker's. The policies keep the waits-for
relations of recent states and derive the next ones from them; that must never change a
verdict, checked against fresh policies along random changes (moves, new routes, parking,
states several changes from the last one asked about).
"""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from server.core.routing import Router
from server.core.scheduling.fleet_state import AtStation, FleetState, OnLane
from server.core.scheduling.oracle import Oracle, state_key
from server.core.scheduling.policies import Bankers, ModifiedBankers, Mutex, physical_verdict
from warehouse.model import NodeKind, Warehouse
from warehouse.synthetic import GridSpec, grid_warehouse

SOUND = (Bankers(), ModifiedBankers())

MapBuilder = Callable[..., Warehouse]


def test_an_empty_fleet_is_safe(make_map: MapBuilder) -> None:
    hall = make_map([("d1", "Dock-1", "a", 1)], {"Dock-1": NodeKind.DOCK})
    assert Oracle().is_truly_safe(FleetState.build(hall, {}, {}))


def test_a_fleet_that_has_finished_is_safe(make_map: MapBuilder) -> None:
    hall = make_map(
        [("d1", "Dock-1", "a", 1), ("d2", "Dock-2", "a", 1)],
        {"Dock-1": NodeKind.DOCK, "Dock-2": NodeKind.DOCK},
    )
    state = FleetState.build(
        hall,
        {"v1": AtStation("Dock-1"), "v2": AtStation("Dock-2")},
        {"v1": ("Dock-1",), "v2": ("Dock-2",)},
    )
    assert Oracle().is_truly_safe(state)


def test_a_head_on_deadlock_is_unsafe(make_map: MapBuilder) -> None:
    hall = make_map(
        [("d1", "Dock-1", "a", 1), ("ab", "a", "b", 1), ("d2", "Dock-2", "b", 1)],
        {"Dock-1": NodeKind.DOCK, "Dock-2": NodeKind.DOCK},
    )
    state = FleetState.build(
        hall,
        {"v1": OnLane("d1", "a"), "v2": OnLane("ab", "a")},
        {"v1": ("a", "b", "Dock-2"), "v2": ("a", "Dock-1")},
    )
    assert not Oracle().is_truly_safe(state)


def test_an_occupied_station_both_need_is_unsafe(make_map: MapBuilder) -> None:
    hall = make_map(
        [("d1", "Dock-1", "a", 1), ("t1", "Truck-1", "a", 1), ("d2", "Dock-2", "a", 1)],
        {"Dock-1": NodeKind.DOCK, "Dock-2": NodeKind.DOCK, "Truck-1": NodeKind.UNLOADING},
    )
    state = FleetState.build(
        hall,
        {"v1": AtStation("Truck-1"), "v2": OnLane("t1", "Truck-1")},
        {"v1": ("Truck-1", "a", "Dock-1"), "v2": ("Truck-1", "a", "Dock-2")},
    )
    assert not Oracle().is_truly_safe(state)


def test_the_oracle_remembers_what_it_decided(make_map: MapBuilder) -> None:
    hall = make_map(
        [("d1", "Dock-1", "a", 1), ("d2", "Dock-2", "a", 1)],
        {"Dock-1": NodeKind.DOCK, "Dock-2": NodeKind.DOCK},
    )
    state = FleetState.build(
        hall, {"v1": AtStation("Dock-1")}, {"v1": ("Dock-1", "a", "Dock-2", "a", "Dock-1")}
    )
    oracle = Oracle()
    assert oracle.is_truly_safe(state)
    assert state_key(state) in oracle._known
    assert oracle.is_truly_safe(state)


small_maps = st.builds(
    GridSpec,
    columns=st.integers(3, 4),
    rows=st.just(3),
    spacing_m=st.just(8.0),
    docks=st.integers(2, 4),
    loading=st.just(2),
    trucks=st.just(2),
    capacity=st.integers(1, 2),
    drop_fraction=st.sampled_from([0.0, 0.2, 0.4]),
    seed=st.integers(0, 10_000),
)


def _new_route(state: FleetState, router: Router, vehicle: str, rng: random.Random) -> FleetState:
    """`vehicle` keeps its place but claims a new route: head -> some station -> own dock."""
    position = state.positions[vehicle]
    head = position.node if isinstance(position, AtStation) else position.toward
    dock = state.paths[vehicle][-1]
    goal = rng.choice([n for n in state.warehouse.nodes.values() if n.kind != NodeKind.DOCK]).id
    route = rng.choice(router.candidates(head, goal, dock))
    return state.with_path(vehicle, route, position)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=small_maps, seed=st.integers(0, 10_000), wander=st.booleans())
def test_every_move_or_route_a_bankers_policy_admits_is_truly_safe(
    make_walk: Callable[..., Any], spec: GridSpec, seed: int, wander: bool
) -> None:
    warehouse = grid_warehouse(spec)
    walk = make_walk(warehouse, seed, spec.docks, 30, Mutex() if wander else ModifiedBankers())
    oracle = Oracle()
    router = Router(warehouse)
    rng = random.Random(seed)
    for state in walk.states:
        for vehicle in state.vehicles:
            admitted = [p.name for p in SOUND if p.admits_move(state, vehicle).allowed]
            if admitted:
                assert physical_verdict(state, vehicle).allowed
                assert oracle.is_truly_safe(state.advanced(vehicle)), (admitted, vehicle, state)
            if "bankers" in admitted:
                assert "modified_bankers" in admitted
            if state.is_finished(vehicle):
                continue
            rerouted = _new_route(state, router, vehicle, rng)
            for policy in SOUND:
                if policy.admits_state(rerouted, vehicle).allowed:
                    assert oracle.is_truly_safe(rerouted), (policy.name, vehicle, rerouted)


def _changed(state: FleetState, router: Router, rng: random.Random) -> FleetState | None:
    """One change: a possible move, a new route for a vehicle at a station, or parking."""
    vehicles = [v for v in state.vehicles if state.step_is_possible(v)]
    choice = rng.random()
    if vehicles and choice < 0.7:
        return state.advanced(rng.choice(vehicles))
    finished = [v for v in state.vehicles if state.is_finished(v)]
    if finished and choice < 0.85:
        return state.without(rng.choice(finished))
    standing = [v for v in state.vehicles if isinstance(state.positions[v], AtStation)]
    if not standing:
        return None
    vehicle = rng.choice(standing)
    here, dock = state.paths[vehicle][0], state.paths[vehicle][-1]
    goal = rng.choice(sorted(state.warehouse.nodes))
    candidates = router.candidates(here, goal, dock)
    if not candidates:
        return None
    return state.with_path(vehicle, rng.choice(candidates), state.positions[vehicle])


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=small_maps, seed=st.integers(0, 10_000), skip=st.integers(1, 3))
def test_kept_relations_give_the_verdicts_of_a_fresh_policy(
    make_walk: Callable[..., Any], spec: GridSpec, seed: int, skip: int
) -> None:
    warehouse = grid_warehouse(spec)
    router = Router(warehouse, k=3)
    rng = random.Random(seed)
    state = make_walk(warehouse, seed, spec.docks, 0, Mutex()).states[0]
    kept = {"bankers": Bankers(), "modified_bankers": ModifiedBankers()}
    for step in range(40):
        for _ in range(skip if step % 3 == 0 else 1):  # sometimes several changes unseen
            changed = _changed(state, router, rng)
            if changed is None:
                return
            state = changed
        for name, policy in kept.items():
            fresh = Bankers() if name == "bankers" else ModifiedBankers()
            for vehicle in state.vehicles:
                assert policy.admits_move(state, vehicle) == fresh.admits_move(state, vehicle)
                assert policy.admits_state(state, vehicle) == fresh.admits_state(state, vehicle)
