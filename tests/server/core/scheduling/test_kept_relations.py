"""The Banker's policies keep the waits-for relations of recent states and derive the next
ones from them; that must never change a verdict. Checked along random walks under mutex (which
wanders into unsafe states too) with moves, new routes, parking, and states several changes
away from the last one asked about."""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from server.core.routing import Router
from server.core.scheduling import bankers
from server.core.scheduling.fleet_state import AtStation, FleetState
from server.core.scheduling.policies import Bankers, ModifiedBankers, Mutex
from warehouse.synthetic import GridSpec, grid_warehouse

maps = st.builds(
    GridSpec,
    columns=st.integers(3, 4),
    rows=st.just(3),
    spacing_m=st.just(8.0),
    docks=st.integers(2, 4),
    loading=st.just(2),
    trucks=st.just(2),
    capacity=st.integers(1, 2),
    drop_fraction=st.sampled_from([0.0, 0.2]),
    seed=st.integers(0, 10_000),
)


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
@given(spec=maps, seed=st.integers(0, 10_000), skip=st.integers(1, 3))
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


def test_a_vehicle_is_on_a_cycle_only_if_it_waits_for_itself() -> None:
    relation = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert bankers.on_a_cycle(relation, "a") and bankers.on_a_cycle(relation, "c")
    assert not bankers.on_a_cycle(relation, "d")
    assert not bankers.on_a_cycle({"a": {"b"}, "b": set()}, "a")
