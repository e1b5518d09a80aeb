"""The kept waits-for relation equals the one computed from scratch, whatever the fleet does.

`WaitsFor.after` redoes only the changed vehicle's edges, claims and cycles; along random
sequences of moves (any physically possible one, so unsafe states and cycles come up too),
new routes and parkings, every derived relation must equal `WaitsFor.of` of the same state
(made anew, so that nothing it works out comes from the states before it either),
and its cycles, stuck vehicles and what is left of a cycle group without one of its members
must be those `bankers` finds on the plain relation.
"""

from __future__ import annotations

import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from server.core.routing import Router
from server.core.scheduling import bankers
from server.core.scheduling.fleet_state import AtStation, FleetState, node_of
from server.core.scheduling.waits_for import WaitsFor
from warehouse.synthetic import GridSpec, grid_warehouse

halls = st.builds(
    GridSpec,
    columns=st.integers(4, 5),
    rows=st.integers(3, 4),
    spacing_m=st.just(8.0),
    docks=st.integers(2, 6),
    loading=st.just(2),
    trucks=st.just(2),
    capacity=st.sampled_from([1, 2, 2]),
    drop_fraction=st.sampled_from([0.0, 0.3]),
    seed=st.integers(0, 10_000),
)


def _start(router: Router, rng: random.Random, vehicles: int) -> FleetState:
    """Every vehicle at its dock, claiming dock -> some station -> own dock."""
    warehouse = router.warehouse
    positions: dict[str, AtStation] = {}
    paths: dict[str, tuple[str, ...]] = {}
    stations = [n.id for n in warehouse.loading_stations + warehouse.trucks]
    for index, dock in enumerate(d.id for d in warehouse.docks[:vehicles]):
        positions[f"v{index}"] = AtStation(dock)
        paths[f"v{index}"] = rng.choice(router.candidates(dock, rng.choice(stations), dock))
    return FleetState.build(warehouse, positions, paths)


def _change(
    state: FleetState, router: Router, rng: random.Random, docks: dict[str, str]
) -> tuple[FleetState, str] | None:
    """One change to one vehicle: a physically possible move (most often), taking one out of
    the state, a parked one out of its dock again, or a new route for one where it is (on a
    lane too, keeping its place in the queue)."""
    movers = [v for v in state.vehicles if state.step_is_possible(v)]
    finished = [v for v in state.vehicles if state.is_finished(v)]
    # a parked vehicle comes back only into a free dock: two in one station cannot be
    taken = {p.node for p in state.positions.values() if isinstance(p, AtStation)}
    parked = sorted(v for v in set(docks) - set(state.positions) if docks[v] not in taken)
    choice = rng.random()
    if movers and choice < 0.7:
        vehicle = rng.choice(movers)
        return state.advanced(vehicle), vehicle
    if state.vehicles and (choice < 0.8 or not parked):
        # parking; anybody, not only the finished, so that a deadlocked walk goes on
        vehicle = rng.choice(finished if finished and choice < 0.78 else state.vehicles)
        return state.without(vehicle), vehicle
    if not parked and not state.vehicles:
        return None
    ahead_of_others = [v for queue in state.queues.values() for v in queue[:-1]]
    if ahead_of_others and choice > 0.95:
        vehicle = rng.choice(ahead_of_others)  # rare otherwise, and its followers wait for it
    else:
        vehicle = rng.choice(parked if choice < 0.9 and parked else state.vehicles or parked)
    position = state.positions.get(vehicle, AtStation(docks[vehicle]))
    here = node_of(position)
    goal = rng.choice(sorted(state.warehouse.nodes))
    route = rng.choice(router.candidates(here, goal, docks[vehicle]) or [(here,)])
    return state.with_path(vehicle, route, position), vehicle


def _assert_same(derived: WaitsFor, state: FleetState) -> None:
    anew = FleetState(state.warehouse, state.positions, state.paths, state.queues)  # no origin
    assert state.station_occupants == anew.station_occupants
    state = anew
    fresh = WaitsFor.of(state)
    assert derived.edges == fresh.edges
    assert derived.waiters == fresh.waiters
    assert derived.lane_users == fresh.lane_users
    assert derived.station_users == fresh.station_users
    plain = bankers.waits_for(state)
    assert derived.groups == {frozenset(g) for g in bankers.cycles(plain)}
    assert derived.stuck() == bankers.order_of(plain)[1]
    for group in derived.groups:  # asked on every relation, so remembered answers are reused
        for vehicle in sorted(group):
            rest = group - {vehicle}
            anew = bool(bankers.cycles({w: plain[w] & rest for w in rest}))
            assert derived.cyclic_without(vehicle, group) == anew


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=halls, seed=st.integers(0, 10_000))
def test_the_relation_kept_through_any_changes_equals_it_computed_anew(
    spec: GridSpec, seed: int
) -> None:
    router = Router(grid_warehouse(spec), k=3)
    rng = random.Random(seed)
    state = _start(router, rng, spec.docks)
    docks = {v: path[-1] for v, path in state.paths.items()}
    relation = WaitsFor.of(state)
    for _ in range(60):
        changed = _change(state, router, rng, docks)
        if changed is None:
            return
        state, vehicle = changed
        relation = relation.after(state, vehicle)
        _assert_same(relation, state)
