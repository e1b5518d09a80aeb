"""Whole-fleet properties in WAREHOUSim: Banker's policies always finish, mutex can deadlock.

Maps are generated grids, regular or irregular (lanes dropped), narrow (capacity 1) or not,
with stations as leaves; 1..12 vehicles, each with its own dock; random truck orders of up
to 12 pallets. The simulator's checkers watch the physical vehicles independently of the
scheduler, so "no violation" is a check of the scheduler, not of its own bookkeeping.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from server.core.config import SupervisorConfig
from warehouse.lanegraph import build_warehouse
from warehouse.mif import read_floorplan
from warehouse.synthetic import GridSpec, grid_warehouse
from warehousim.engine import Engine, SimConfig, SimOrder, SimOutcome

LOADING, TRUCKS = 3, 2
VMAC_MAP = Path(__file__).resolve().parents[4] / "maps" / "vmac2011.mif"


@st.composite
def fleets(draw: st.DrawFn) -> tuple[GridSpec, int]:
    """A grid big enough for the docks on its border, and how many vehicles drive on it."""
    vehicles = draw(st.integers(1, 12))
    columns = draw(st.integers(3, 6))
    rows = draw(st.integers(3, 5))
    while 2 * (columns + rows) - 4 < vehicles + LOADING + TRUCKS:
        columns += 1
    spec = GridSpec(
        columns=columns,
        rows=rows,
        spacing_m=8.0,
        docks=vehicles,
        loading=LOADING,
        trucks=TRUCKS,
        capacity=draw(st.integers(1, 2)),
        drop_fraction=draw(st.sampled_from([0.0, 0.25, 0.5])),
        seed=draw(st.integers(0, 10_000)),
    )
    return spec, vehicles


def simulate(spec: GridSpec, orders: list[SimOrder], policy: str) -> SimOutcome:
    warehouse = grid_warehouse(spec)
    config = SimConfig(supervisor=SupervisorConfig(policy=policy))
    engine = Engine(warehouse, orders, [d.id for d in warehouse.docks], config)
    outcome = engine.run()
    pallets = sum(len(g) for order in orders for g in order.groups)
    assert engine.supervisor.metrics.pallets_delivered == pallets, outcome.deadlock_detail
    return outcome


@pytest.mark.parametrize("policy", ["bankers", "modified_bankers"])
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(fleet=fleets(), order_seed=st.integers(0, 10_000))
def test_bankers_policies_deliver_every_pallet_without_violation_or_deadlock(
    make_orders: Callable[..., list[SimOrder]],
    policy: str,
    fleet: tuple[GridSpec, int],
    order_seed: int,
) -> None:
    spec, _ = fleet
    orders = make_orders(grid_warehouse(spec), random.Random(order_seed), 12)
    outcome = simulate(spec, orders, policy)
    assert outcome.finished, outcome.deadlock_detail
    assert not outcome.deadlock
    assert outcome.violations == []


def test_mutex_is_caught_deadlocking(make_orders: Callable[..., list[SimOrder]]) -> None:
    """Search layouts in a fixed order until mutex deadlocks, and show the checkers saw it."""
    for seed in range(50):
        spec = GridSpec(columns=4, rows=3, docks=4, capacity=1, drop_fraction=0.25, seed=seed)
        orders = make_orders(grid_warehouse(spec), random.Random(seed), 12)
        outcome = simulate_quietly(spec, orders, "mutex")
        if outcome.deadlock:
            assert not outcome.finished
            assert "no vehicle can move" in outcome.deadlock_detail
            safe = simulate(spec, orders, "modified_bankers")
            assert safe.finished and safe.violations == []
            return
    pytest.fail("mutex never deadlocked on 50 narrow layouts")


def simulate_quietly(spec: GridSpec, orders: list[SimOrder], policy: str) -> SimOutcome:
    """Like `simulate`, without insisting that every pallet arrives."""
    warehouse = grid_warehouse(spec)
    config = SimConfig(supervisor=SupervisorConfig(policy=policy))
    return Engine(warehouse, orders, [d.id for d in warehouse.docks], config).run()


def test_a_vehicle_waiting_in_front_of_a_node_is_clear_of_one_crossing_it_on_vmac2011(
    make_orders: Callable[..., list[SimOrder]],
) -> None:
    if not VMAC_MAP.exists():
        pytest.skip(f"{VMAC_MAP} is absent")
    warehouse = build_warehouse(read_floorplan(VMAC_MAP))
    orders = make_orders(warehouse, random.Random(22), 12)
    config = SimConfig(supervisor=SupervisorConfig(policy="modified_bankers"))
    outcome = Engine(warehouse, orders, [d.id for d in warehouse.docks][:2], config).run()
    assert outcome.finished
    assert outcome.violations == []
