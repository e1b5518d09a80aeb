"""Pipelined loading: later stop groups are fetched early, but never dropped out of order.

The unit tests drive the supervisor by hand on the star of test_supervisor_missions (depth 2,
so no later mission is kept for a busy vehicle). The property tests drive it with `Driver`,
which answers every command with the events a vehicle would report, in a random
interleaving across vehicles (any timing the lanes allow), on random grids, fleets and orders:
whatever the depth, every pallet arrives, and in loading order as an independent checker
(WAREHOUSim's `LoadingOrderChecker`, which never reads the mission book) sees it.
"""

from __future__ import annotations

import json
import random
from collections import defaultdict
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from server.core import commands as cmd
from server.core import events as ev
from server.core.config import SupervisorConfig
from server.core.phases import Phase
from server.core.recovery import restore, snapshot
from server.core.scheduling.fleet_state import AtStation
from server.core.supervisor import Supervisor
from tests.server.core.test_supervisor_missions import star
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehouse.orders.missions import Mission, plan_missions
from warehouse.orders.model import Stop, TruckOrder
from warehouse.synthetic import GridSpec, grid_warehouse
from warehousim.checkers import LoadingOrderChecker

__all__ = ["star"]


def groups_of(
    warehouse: Warehouse, order_id: str, truck: str, stops: list[dict[str, int]]
) -> tuple[tuple[Mission, ...], ...]:
    order = TruckOrder(id=order_id, truck=truck, stops=[Stop(pallets=p) for p in stops])
    return tuple(tuple(g) for g in plan_missions(order, order_id, warehouse))


class Driver:
    """Plays the vehicles: each command is answered with the events its vehicle reports, one
    vehicle's events in order, different vehicles' events in an order `rng` picks."""

    def __init__(self, supervisor: Supervisor, rng: random.Random) -> None:
        self.core, self.rng, self.now = supervisor, rng, 0.0
        self.pending: dict[str, list[ev.Event]] = defaultdict(list)
        self.delivered: list[cmd.Delivered] = []
        self.outputs: list[cmd.Output] = []
        self.entered: dict[str, list[str]] = defaultdict(list)  # stations, in order

    def feed(self, *events: ev.Event) -> None:
        for output in self.core.handle_all(events):
            self.outputs.append(output)
            self._answer(output)

    def run(self, limit: int = 20_000) -> None:
        """Until nothing is pending and no timer is armed (or `limit` events: a stall)."""
        for _ in range(limit):
            movers = sorted(v for v, queue in self.pending.items() if queue)
            deadline = self.core.next_deadline()
            if not movers and deadline is None:
                return
            self.now += 1.0
            if movers:
                event = self.pending[self.rng.choice(movers)].pop(0)
                self.feed(replace(event, time=self.now))
            else:
                self.now = max(self.now, deadline or 0.0)
                self.feed(ev.Tick(self.now))
        raise AssertionError("the fleet stalled")

    def _answer(self, output: cmd.Output) -> None:
        queue = self.pending[getattr(output, "vehicle", "")]
        match output:
            case cmd.Proceed(vehicle=v, kind="enter", to=to):
                self.entered[v].append(to)
                queue.append(ev.Arrived(0.0, v, to))
            case cmd.Proceed(vehicle=v, via=via, to=to):
                queue += [ev.Cleared(0.0, v, via), ev.InFront(0.0, v, to)]
            case cmd.Lift(vehicle=v):
                assert self.core.vehicles[v].phase is Phase.LOADING
                queue.append(ev.Lifted(0.0, v))
            case cmd.Drop(vehicle=v):
                mission = self.core.vehicles[v].mission
                assert mission is not None and self.core.book.may_drop(mission.id)
                queue.append(ev.Dropped(0.0, v))
            case cmd.Delivered():
                self.delivered.append(output)
            case _:
                pass


def pipelined(warehouse: Warehouse, depth: int, vehicles: int = 2) -> Supervisor:
    config = SupervisorConfig(planner="munkres", pipeline_depth=depth)
    supervisor = Supervisor(warehouse, config)
    docks = [d.id for d in warehouse.docks][:vehicles]
    supervisor.handle_all([ev.VehicleRegistered(0.0, f"v{i}", d) for i, d in enumerate(docks)])
    return supervisor


def test_depth_0_offers_only_the_current_group(star: Warehouse) -> None:
    supervisor = pipelined(star, depth=0)
    supervisor.handle(
        ev.OrderAdded(0.0, "T1", groups_of(star, "T1", "Truck-1", [{"A": 1}, {"B": 1}]))
    )
    held = sorted(r.mission.id for r in supervisor.vehicles.values() if r.mission)
    assert held == ["T1/s2/B/1"]


def test_a_later_groups_pallet_waits_at_its_loading_station_claiming_only_its_dock(
    star: Warehouse,
) -> None:
    supervisor = pipelined(star, depth=2)
    driver = Driver(supervisor, random.Random(0))
    driver.feed(ev.OrderAdded(0.0, "T1", groups_of(star, "T1", "Truck-1", [{"A": 1}, {"B": 1}])))
    (early,) = [r for r in supervisor.vehicles.values() if r.mission and r.mission.stop == 1]
    (first,) = [r for r in supervisor.vehicles.values() if r.mission and r.mission.stop == 2]
    while early.phase is not Phase.WAITING_TO_DROP:  # only the early vehicle moves
        driver.now += 1.0
        driver.feed(replace(driver.pending[early.id].pop(0), time=driver.now))
    assert supervisor.position_of(early.id) == AtStation("Loading-A")
    assert "Truck-1" not in supervisor.route_of(early.id)
    assert supervisor.route_of(early.id)[-1] == early.dock
    assert driver.pending[early.id] == [], "it lingers: nobody else needs Loading-A"
    driver.run()
    assert [d.mission for d in driver.delivered] == ["T1/s2/B/1", "T1/s1/A/1"]
    assert first.phase is Phase.PARKED and early.phase is Phase.PARKED
    told = [o for o in driver.outputs if isinstance(o, cmd.WaitingToDrop | cmd.DropReleased)]
    assert told == [
        cmd.WaitingToDrop(early.id, "T1/s1/A/1"),
        cmd.DropReleased(early.id, "T1/s1/A/1"),
    ]


def test_a_waiting_vehicle_waits_in_its_dock_when_another_needs_its_loading_station(
    star: Warehouse,
) -> None:
    nodes, lanes = dict(star.nodes), dict(star.lanes)
    nodes["Dock-3"] = Node("Dock-3", NodeKind.DOCK, -3.0, -3.0, name="Dock-3")  # near the hub
    lanes["to-Dock-3"] = Lane("to-Dock-3", "Dock-3", "hub", ((-3.0, -3.0), (0.0, 0.0)), 1)
    three_docks = Warehouse(nodes=nodes, lanes=lanes, name="star with three docks")
    supervisor = pipelined(three_docks, depth=3, vehicles=3)  # nothing kept for the busy
    driver = Driver(supervisor, random.Random(0))
    # loaded first: B, then one A, then another A: all three vehicles set off at once
    order = groups_of(three_docks, "T1", "Truck-1", [{"A": 1}, {"A": 1}, {"B": 1}])
    driver.feed(ev.OrderAdded(0.0, "T1", order))
    (early,) = [r for r in supervisor.vehicles.values() if r.mission and r.mission.stop == 2]
    while early.phase is not Phase.WAITING_TO_DROP:  # the vehicle for the second group
        driver.now += 1.0
        driver.feed(replace(driver.pending[early.id].pop(0), time=driver.now))
    driver.run()
    assert [d.pallet for d in driver.delivered] == ["B", "A", "A"]
    assert driver.entered[early.id] == ["Loading-A", early.dock, "Truck-1", early.dock]


def test_a_restored_vehicle_carrying_a_later_groups_pallet_is_not_sent_to_the_truck(
    star: Warehouse,
) -> None:
    supervisor = Supervisor(star, SupervisorConfig(planner="munkres", pipeline_depth=1))
    order = groups_of(star, "T1", "Truck-1", [{"A": 1}, {"B": 1}])
    supervisor.handle(ev.OrderAdded(0.0, "T1", order))
    out = supervisor.handle(
        ev.VehicleRegistered(0.0, "v1", "Dock-1", mission="T1/s1/A/1", carrying=True)
    )
    record = supervisor.vehicles["v1"]
    assert record.phase is Phase.WAITING_TO_DROP
    assert not any(isinstance(o, cmd.Drop) for o in out)
    assert "Truck-1" not in supervisor.route_of("v1")


def test_a_drop_before_the_earlier_groups_is_refused(star: Warehouse) -> None:
    supervisor = Supervisor(star, SupervisorConfig(planner="munkres", pipeline_depth=1))
    supervisor.handle(
        ev.OrderAdded(0.0, "T1", groups_of(star, "T1", "Truck-1", [{"A": 1}, {"B": 1}]))
    )
    assert not supervisor.book.may_drop("T1/s1/A/1")
    assert supervisor.book.may_drop("T1/s2/B/1")
    record = supervisor.vehicles.get("v1")
    assert record is None
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1", mission="T1/s1/A/1", carrying=True))
    with pytest.raises(ValueError, match="waiting_to_drop to unloading"):
        supervisor.vehicles["v1"].enter(Phase.UNLOADING)


@st.composite
def runs(
    draw: st.DrawFn,
) -> tuple[Warehouse, int, list[tuple[str, tuple[tuple[Mission, ...], ...]]]]:
    """A random grid, a fleet on it and one random multi-stop order per truck."""
    vehicles = draw(st.integers(1, 6))
    columns, rows = draw(st.integers(3, 5)), draw(st.integers(3, 4))
    while 2 * (columns + rows) - 4 < vehicles + 5:
        columns += 1
    spec = GridSpec(
        columns=columns,
        rows=rows,
        spacing_m=8.0,
        docks=vehicles,
        loading=3,
        trucks=2,
        capacity=draw(st.integers(1, 2)),
        drop_fraction=draw(st.sampled_from([0.0, 0.25])),
        seed=draw(st.integers(0, 10_000)),
    )
    warehouse = grid_warehouse(spec)
    kinds = sorted(n.pallet for n in warehouse.loading_stations if n.pallet is not None)
    orders = []
    for truck in warehouse.trucks:
        stops = draw(
            st.lists(
                st.dictionaries(st.sampled_from(kinds), st.integers(1, 2), min_size=1, max_size=2),
                min_size=1,
                max_size=4,
            )
        )
        order_id = f"O-{truck.id}"
        orders.append((order_id, groups_of(warehouse, order_id, truck.id, stops)))
    return warehouse, vehicles, orders


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(run=runs(), depth=st.integers(0, 3), interleaving=st.integers(0, 2**32 - 1))
def test_any_depth_any_timing_delivers_every_pallet_in_loading_order(
    run: tuple[Warehouse, int, list[tuple[str, tuple[tuple[Mission, ...], ...]]]],
    depth: int,
    interleaving: int,
) -> None:
    warehouse, vehicles, orders = run
    supervisor = pipelined(warehouse, depth, vehicles)
    driver = Driver(supervisor, random.Random(interleaving))
    checker = LoadingOrderChecker()
    for order_id, groups in orders:
        checker.add_order(order_id, groups)
    driver.feed(*(ev.OrderAdded(0.0, order_id, groups) for order_id, groups in orders))
    driver.run()
    for delivery in driver.delivered:
        checker.delivered(0.0, delivery.order_id, delivery.pallet)
    assert checker.violations == []
    assert all(d.in_order for d in driver.delivered)
    assert len(driver.delivered) == sum(len(g) for _, groups in orders for g in groups)
    assert all(r.phase is Phase.PARKED for r in supervisor.vehicles.values())


def test_a_handed_over_current_mission_goes_before_a_later_one_not_yet_lifted(
    star: Warehouse,
) -> None:
    config = SupervisorConfig(planner="munkres", pipeline_depth=2, lost_reassign_s=30.0)
    supervisor = Supervisor(star, config)
    supervisor.handle_all(
        [ev.VehicleRegistered(0.0, "v1", "Dock-1"), ev.VehicleRegistered(0.0, "v2", "Dock-2")]
    )
    supervisor.handle(
        ev.OrderAdded(0.0, "T1", groups_of(star, "T1", "Truck-1", [{"A": 1}, {"B": 1}]))
    )
    missions = {v: r.mission.id for v, r in supervisor.vehicles.items() if r.mission}
    assert sorted(missions.values()) == ["T1/s1/A/1", "T1/s2/B/1"]
    (current,) = [v for v, m in missions.items() if m == "T1/s2/B/1"]
    (later,) = [v for v in missions if v != current]
    supervisor.handle(ev.VehicleLost(1.0, current))
    supervisor.handle(ev.Tick(31.0))
    record = supervisor.vehicles[later]
    assert record.mission is not None and record.mission.id == "T1/s2/B/1"
    assert record.phase is Phase.TO_PICKUP


def test_a_negative_depth_is_refused(star: Warehouse) -> None:
    with pytest.raises(ValueError, match="pipeline_depth must be >= 0"):
        Supervisor(star, SupervisorConfig(pipeline_depth=-1))


def test_a_waiting_vehicle_survives_a_restart_still_waiting(star: Warehouse) -> None:
    supervisor = pipelined(star, depth=2)
    driver = Driver(supervisor, random.Random(0))
    order = groups_of(star, "T1", "Truck-1", [{"A": 1}, {"B": 1}])
    driver.feed(ev.OrderAdded(0.0, "T1", order))
    (early,) = [r for r in supervisor.vehicles.values() if r.mission and r.mission.stop == 1]
    while early.phase is not Phase.WAITING_TO_DROP:
        driver.now += 1.0
        driver.feed(replace(driver.pending[early.id].pop(0), time=driver.now))
    stored = json.loads(json.dumps(snapshot(supervisor)))
    after = Supervisor(star, SupervisorConfig(planner="munkres", pipeline_depth=2))
    after.handle(ev.OrderAdded(0.0, "T1", order))
    restore(after, stored)
    out = after.handle(ev.VehicleResumed(driver.now + 1.0, early.id, "A"))
    assert after.vehicles[early.id].phase is Phase.WAITING_TO_DROP
    assert not any(isinstance(o, cmd.Drop) for o in out)
    assert "Truck-1" not in after.route_of(early.id)
