"""A supervisor restored from its stored state grants nothing until the fleet is confirmed.

Map: the star of test_supervisor_missions (docks, loading stations and a truck around a hub).
"""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from server.core import commands as cmd
from server.core import events as ev
from server.core.recovery import restore, snapshot
from server.core.supervisor import Phase, Supervisor
from tests.server.core.test_supervisor_missions import STRICT, fleet, order_added, star
from warehouse.model import Warehouse

__all__ = ["star"]


def _under_way(warehouse: Warehouse) -> Supervisor:
    """v1 has left its dock for Loading-A and stands in front of the hub."""
    supervisor = fleet(warehouse)
    supervisor.handle(order_added(warehouse, [{"A": 1}, {"B": 1}]))
    for record in list(supervisor.vehicles.values()):
        if record.mission is not None:
            supervisor.handle(ev.InFront(1.0, record.id, "hub"))
            supervisor.handle(ev.Cleared(2.0, record.id, record.dock))
    return supervisor


def _restored(warehouse: Warehouse, before: Supervisor) -> Supervisor:
    stored = json.loads(json.dumps(snapshot(before)))  # through JSON, as the store keeps it
    after = Supervisor(warehouse, STRICT)
    after.handle(order_added(warehouse, [{"A": 1}, {"B": 1}], at=0.0))
    restore(after, stored)
    return after


def _proceeds(outputs: list[cmd.Output]) -> list[cmd.Proceed]:
    return [o for o in outputs if isinstance(o, cmd.Proceed)]


def test_the_restored_state_is_the_stored_one(star: Warehouse) -> None:
    before = _under_way(star)
    after = _restored(star, before)
    assert after.fleet.positions == before.fleet.positions
    assert after.fleet.queues == before.fleet.queues
    assert after.node_locks == before.node_locks and after.tails == before.tails
    for vehicle, record in before.vehicles.items():
        restored = after.vehicles[vehicle]
        assert (restored.phase, restored.mission, restored.carrying) == (
            record.phase,
            record.mission,
            record.carrying,
        )
    assert snapshot(after) == snapshot(before) | {"now": after.now}


def test_nothing_is_granted_until_every_vehicle_on_the_floor_has_resumed(
    star: Warehouse,
) -> None:
    before = _under_way(star)
    after = _restored(star, before)
    out_on_the_floor = sorted(before.fleet.positions)
    assert after.recovering == set(out_on_the_floor)
    (mover,) = out_on_the_floor
    head = after.fleet.head(mover)
    assert after.vehicles[mover].lost_since is not None
    after.handle(ev.Cleared(3.0, mover, "hub"))
    assert _proceeds(after.handle(ev.InFront(3.0, mover, head))) == []
    out = after.handle(ev.VehicleResumed(3.1, mover, None))
    assert after.recovering == set()
    assert [(p.kind, p.to) for p in _proceeds(out)] == [("enter", head)]


def test_a_vehicle_that_never_comes_back_is_declared_lost_and_keeps_its_lanes(
    star: Warehouse,
) -> None:
    after = _restored(star, _under_way(star))
    (mover,) = after.recovering
    held = after.fleet.positions[mover]
    after.handle(ev.VehicleLost(20.0, mover))
    assert after.recovering == set()
    assert after.fleet.positions[mover] == held
    assert after.vehicles[mover].mission is not None


def test_a_misplaced_vehicle_is_held_with_the_reason_and_the_rest_go_on(star: Warehouse) -> None:
    after = _restored(star, _under_way(star))
    (mover,) = after.recovering
    out = after.handle(ev.VehicleMisplaced(3.0, mover, "stands 4 m off its lane"))
    assert after.recovering == set()
    head = after.fleet.head(mover)
    assert cmd.Hold(mover, head, "stands 4 m off its lane") in out
    after.handle(ev.Cleared(3.2, mover, "hub"))
    assert _proceeds(after.handle(ev.InFront(3.5, mover, head))) == []


@pytest.mark.parametrize("load", [None, "A"])
def test_an_owed_lift_is_asked_for_again_or_counted_done(star: Warehouse, load: str | None) -> None:
    supervisor = fleet(star)
    supervisor.handle(order_added(star, [{"A": 1}]))
    (record,) = [r for r in supervisor.vehicles.values() if r.mission]
    supervisor.handle(ev.InFront(1.0, record.id, "hub"))
    supervisor.handle(ev.Cleared(2.0, record.id, record.dock))
    supervisor.handle(ev.Cleared(3.0, record.id, "hub"))
    supervisor.handle(ev.InFront(4.0, record.id, "Loading-A"))
    out = supervisor.handle(ev.Arrived(5.0, record.id, "Loading-A"))
    assert cmd.Lift(record.id, "Loading-A") in out
    after = _restored_single(star, supervisor)
    out = after.handle(ev.VehicleResumed(6.0, record.id, load))
    restored = after.vehicles[record.id]
    if load is None:
        assert cmd.Lift(record.id, "Loading-A") in out and restored.phase == Phase.LOADING
    else:
        assert restored.phase == Phase.TO_DROP and restored.carrying == "A"


def _restored_single(warehouse: Warehouse, before: Supervisor) -> Supervisor:
    after = Supervisor(warehouse, STRICT)
    after.handle(order_added(warehouse, [{"A": 1}]))
    restore(after, json.loads(json.dumps(snapshot(before))))
    return after


def test_a_carried_pallet_stays_with_its_lost_vehicle(star: Warehouse) -> None:
    supervisor = fleet(star, replace(STRICT, lost_reassign_s=1.0))
    supervisor.handle(order_added(star, [{"A": 1}]))
    (record,) = [r for r in supervisor.vehicles.values() if r.mission]
    for event in (
        ev.InFront(1.0, record.id, "hub"),
        ev.Cleared(2.0, record.id, record.dock),
        ev.Cleared(3.0, record.id, "hub"),
        ev.InFront(4.0, record.id, "Loading-A"),
        ev.Arrived(5.0, record.id, "Loading-A"),
        ev.Lifted(15.0, record.id),
        ev.VehicleLost(16.0, record.id),
        ev.Tick(30.0),
    ):
        supervisor.handle(event)
    assert record.mission is not None and record.carrying == "A"
    assert supervisor.metrics.missions_handed_over == 0
