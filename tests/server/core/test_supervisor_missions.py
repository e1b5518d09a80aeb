"""The supervisor's mission flow, driven by hand: loading order, withdrawals, lost vehicles.

Map: a star. Dock-1, Dock-2, Loading-A, Loading-B and Truck-1 hang off one hub node.
"""

from __future__ import annotations

import pytest

from server.core import commands as cmd
from server.core import events as ev
from server.core.config import SupervisorConfig
from server.core.supervisor import Phase, Supervisor, TimerKind
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehouse.orders.missions import Mission, plan_missions
from warehouse.orders.model import Stop, TruckOrder


@pytest.fixture
def star() -> Warehouse:
    nodes = {"hub": Node("hub", NodeKind.INTERSECTION, 0.0, 0.0, radius_m=1.0)}
    spokes = {
        "Dock-1": (NodeKind.DOCK, None, (-8.0, 0.0)),
        "Dock-2": (NodeKind.DOCK, None, (0.0, -8.0)),
        "Loading-A": (NodeKind.LOADING, "A", (8.0, 0.0)),
        "Loading-B": (NodeKind.LOADING, "B", (6.0, 6.0)),
        "Truck-1": (NodeKind.UNLOADING, None, (0.0, 8.0)),
    }
    lanes = {}
    for name, (kind, pallet, xy) in spokes.items():
        nodes[name] = Node(name, kind, *xy, name=name, pallet=pallet)
        lanes[f"to-{name}"] = Lane(f"to-{name}", name, "hub", (xy, (0.0, 0.0)), 1)
    return Warehouse(nodes=nodes, lanes=lanes, name="star")


def order_added(
    warehouse: Warehouse, stops: list[dict[str, int]], at: float = 0.0
) -> ev.OrderAdded:
    order = TruckOrder(id="T1", truck="Truck-1", stops=[Stop(pallets=p) for p in stops])
    groups = plan_missions(order, "T1", warehouse)
    return ev.OrderAdded(at, "T1", tuple(tuple(g) for g in groups))


def assigned(outputs: list[cmd.Output]) -> dict[str, str]:
    return {o.vehicle: o.mission for o in outputs if isinstance(o, cmd.MissionAssigned)}


STRICT = SupervisorConfig(planner="munkres", pipeline_depth=0)
"""The paper's strict stop groups: only a truck's current group is fetched."""


def fleet(warehouse: Warehouse, config: SupervisorConfig | None = None) -> Supervisor:
    supervisor = Supervisor(warehouse, config or STRICT)
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1"))
    supervisor.handle(ev.VehicleRegistered(0.0, "v2", "Dock-2"))
    return supervisor


def test_only_the_last_stop_is_active_until_it_is_delivered(star: Warehouse) -> None:
    supervisor = fleet(star)
    out = supervisor.handle(order_added(star, [{"A": 1}, {"B": 1}]))
    # stop 2 (B) is loaded first; stop 1's A waits although a vehicle is idle
    assert list(assigned(out).values()) == ["T1/s2/B/1"]


def test_withdrawn_order_keeps_the_started_mission_and_drops_the_rest(star: Warehouse) -> None:
    supervisor = fleet(star)
    supervisor.handle(order_added(star, [{"A": 3}]))
    supervisor.handle(ev.OrderWithdrawn(1.0, "T1"))
    progress = supervisor.book.orders["T1"]
    started = {r.mission.id for r in supervisor.vehicles.values() if r.mission}
    assert len(started) == 2
    assert progress.withdrawn == {"T1/s1/A/1", "T1/s1/A/2", "T1/s1/A/3"} - started
    assert supervisor.book.pallets_ordered == 2


def test_a_lost_vehicles_mission_goes_to_another_vehicle_after_the_timeout(star: Warehouse) -> None:
    config = SupervisorConfig(planner="munkres", lost_reassign_s=30.0)
    supervisor = Supervisor(star, config)
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1"))
    out = supervisor.handle(order_added(star, [{"A": 1}]))
    assert assigned(out) == {"v1": "T1/s1/A/1"}
    supervisor.handle(ev.VehicleLost(1.0, "v1"))
    supervisor.handle(ev.VehicleRegistered(2.0, "v2", "Dock-2"))
    assert supervisor.vehicles["v2"].mission is None  # v1 may still come back
    out = supervisor.handle(ev.Tick(31.0))
    assert assigned(out) == {"v2": "T1/s1/A/1"}
    assert supervisor.vehicles["v1"].mission is None
    assert supervisor.metrics.missions_handed_over == 1


def test_a_vehicle_back_in_time_keeps_its_mission(star: Warehouse) -> None:
    supervisor = fleet(star, SupervisorConfig(planner="munkres", lost_reassign_s=30.0))
    supervisor.handle(order_added(star, [{"A": 1}]))
    (holder,) = [r.id for r in supervisor.vehicles.values() if r.mission]
    supervisor.handle(ev.VehicleLost(1.0, holder))
    supervisor.handle(ev.VehicleBack(10.0, holder))
    supervisor.handle(ev.Tick(31.0))
    assert supervisor.vehicles[holder].mission is not None
    assert supervisor.metrics.missions_handed_over == 0


def test_no_grant_before_the_previous_node_is_cleared(star: Warehouse) -> None:
    supervisor = fleet(star)
    supervisor.handle(order_added(star, [{"A": 1}]))
    (record,) = [r for r in supervisor.vehicles.values() if r.mission]
    out = supervisor.handle(ev.InFront(1.0, record.id, "hub"))  # early: still in its dock zone
    assert not any(isinstance(o, cmd.Proceed) for o in out)
    out = supervisor.handle(ev.Cleared(2.0, record.id, record.dock))
    assert [o.kind for o in out if isinstance(o, cmd.Proceed)] == ["cross"]


def test_a_waiting_vehicle_lifts_when_the_next_pallet_appears(star: Warehouse) -> None:
    supervisor = fleet(star, SupervisorConfig(planner="munkres", pallet_respawn_s=5.0))
    supervisor.pallet_ready["Loading-A"] = False
    supervisor.start_timer(7.0, TimerKind.PALLET, "Loading-A")
    supervisor.handle(order_added(star, [{"A": 1}]))
    (record,) = [r for r in supervisor.vehicles.values() if r.mission]
    supervisor.handle(ev.InFront(1.0, record.id, "hub"))
    supervisor.handle(ev.Cleared(2.0, record.id, record.dock))
    supervisor.handle(ev.Cleared(3.0, record.id, "hub"))
    out = supervisor.handle(ev.InFront(4.0, record.id, "Loading-A"))
    assert any(isinstance(o, cmd.Proceed) and o.kind == "enter" for o in out)
    out = supervisor.handle(ev.Arrived(5.0, record.id, "Loading-A"))
    assert not any(isinstance(o, cmd.Lift) for o in out)
    assert record.phase == Phase.LOADING
    out = supervisor.handle(ev.Tick(7.0))
    assert cmd.Lift(record.id, "Loading-A") in out


def test_orders_handled_together_are_planned_together(star: Warehouse) -> None:
    one_by_one = fleet(star)
    first = one_by_one.handle(order_added(star, [{"A": 1}]))
    assert len(assigned(first)) == 1
    together = fleet(star)
    out = together.handle_all(
        [order_added(star, [{"A": 1}]), ev.OrderAdded(0.0, "T2", _second_order(star))]
    )
    assert len(assigned(out)) == 2, "both vehicles get work in the first plan"


def _second_order(warehouse: Warehouse) -> tuple[tuple[Mission, ...], ...]:
    order = TruckOrder(id="T2", truck="Truck-1", stops=[Stop(pallets={"B": 1})])
    return tuple(tuple(g) for g in plan_missions(order, "T2", warehouse))


def test_a_new_order_takes_a_vehicle_off_a_pallet_it_has_not_lifted_where_that_drives_less(
    star: Warehouse,
) -> None:
    supervisor = Supervisor(star, SupervisorConfig(planner="munkres"))
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1"))
    out = supervisor.handle(order_added(star, [{"B": 1}]))
    assert assigned(out) == {"v1": "T1/s1/B/1"}
    supervisor.handle(ev.InFront(1.0, "v1", "hub"))
    # T2's A pallet is on a shorter way from the hub to the truck than T1's B
    out = supervisor.handle(ev.OrderAdded(2.0, "T2", _order(star, "T2", "A")))
    assert supervisor.vehicles["v1"].mission is not None
    assert supervisor.vehicles["v1"].mission.id == "T2/s1/A/1"
    assert assigned(out) == {"v1": "T2/s1/A/1"}
    assert supervisor.book.missions_at_lead(0)[0].id == "T1/s1/B/1"  # back in the pool


def test_a_new_order_leaves_a_vehicle_its_mission_where_that_is_the_shorter_drive(
    star: Warehouse,
) -> None:
    supervisor = Supervisor(star, SupervisorConfig(planner="munkres"))
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1"))
    supervisor.handle(order_added(star, [{"A": 1}]))
    out = supervisor.handle(ev.OrderAdded(2.0, "T2", _order(star, "T2", "B")))
    assert assigned(out) == {}
    assert supervisor.vehicles["v1"].mission is not None
    assert supervisor.vehicles["v1"].mission.id == "T1/s1/A/1"


def test_a_new_order_never_takes_a_lifted_pallet_away(star: Warehouse) -> None:
    supervisor = Supervisor(star, SupervisorConfig(planner="munkres"))
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1", mission=None))
    supervisor.handle(order_added(star, [{"B": 1}]))
    for event in (
        ev.InFront(1.0, "v1", "hub"),
        ev.Cleared(2.0, "v1", "Dock-1"),
        ev.Cleared(3.0, "v1", "hub"),
        ev.InFront(4.0, "v1", "Loading-B"),
        ev.Arrived(5.0, "v1", "Loading-B"),
    ):
        supervisor.handle(event)
    assert supervisor.vehicles["v1"].phase == Phase.LOADING
    supervisor.handle(ev.OrderAdded(6.0, "T2", _order(star, "T2", "A")))
    assert supervisor.vehicles["v1"].mission is not None
    assert supervisor.vehicles["v1"].mission.id == "T1/s1/B/1"


def _order(warehouse: Warehouse, order_id: str, pallet: str) -> tuple[tuple[Mission, ...], ...]:
    order = TruckOrder(id=order_id, truck="Truck-1", stops=[Stop(pallets={pallet: 1})])
    return tuple(tuple(g) for g in plan_missions(order, order_id, warehouse))


def test_lifelong_figures_count_the_last_hour_and_time_orders_from_arrival_to_loaded() -> None:
    from server.core.metrics import FleetMetrics

    metrics = FleetMetrics()
    assert metrics.lifelong(0.0)["throughput_pallets_per_hour"] is None
    metrics.order_arrived("A", 100.0)
    metrics.order_arrived("B", 200.0)
    for t in (300.0, 400.0):
        metrics.delivered(t, in_order=True)
    metrics.order_completed("A", 400.0)
    early = metrics.lifelong(400.0)  # less than an hour since the first order: since then
    assert early["throughput_pallets_per_hour"] == round(3600.0 * 2 / 300.0, 2)
    metrics.delivered(4000.0, in_order=True)
    figures = metrics.lifelong(4300.0)
    # the window is the last hour, [700, 4300]: one delivery in it
    assert figures["throughput_pallets_per_hour"] == 1.0
    assert figures["lead_time_p50_s"] == figures["lead_time_p95_s"] == 300.0
    assert figures["orders_loaded"] == 1 and figures["orders_open"] == 1


@pytest.mark.parametrize(("queue_m", "second_goes_to"), [(0.0, "A"), (20.0, "B")])
def test_a_vehicle_already_bound_for_a_station_sends_the_next_one_elsewhere(
    star: Warehouse, queue_m: float, second_goes_to: str
) -> None:
    # through A the mission is 32 m from either dock, through B 33 m: distance alone sends both
    # to A, where the second would queue behind the first
    config = SupervisorConfig(planner="munkres", planner_params={"station_queue_m": queue_m})
    supervisor = Supervisor(star, config)
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1"))
    first = assigned(supervisor.handle(order_added(star, [{"A": 2, "B": 2}])))
    assert first == {"v1": "T1/s1/A/1"}
    second = assigned(supervisor.handle(ev.VehicleRegistered(1.0, "v2", "Dock-2")))
    assert second["v2"].split("/")[2] == second_goes_to
