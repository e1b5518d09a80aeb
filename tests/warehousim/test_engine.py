"""WAREHOUSim end to end on synthetic warehouses: what the checkers see."""

import math
from dataclasses import replace

import pytest

from server.core.config import SupervisorConfig
from server.core.settings import Settings, SimSettings
from warehouse.agv import Turns
from warehouse.arc_turn import turn_between
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehousim.engine import Engine, SimConfig
from warehousim.runner import run_scenario


def simulate(warehouse, orders, policy="modified_bankers", log=None):
    config = SimConfig(supervisor=SupervisorConfig(policy=policy))
    engine = Engine(warehouse, orders, [d.id for d in warehouse.docks], config, log=log)
    return engine, engine.run()


@pytest.mark.parametrize("policy", ["modified_bankers", "bankers"])
def test_every_pallet_is_delivered_in_order_without_collision(grid, scenario_s2_orders, policy):
    engine, outcome = simulate(grid, scenario_s2_orders, policy)
    assert outcome.finished and not outcome.deadlock
    assert outcome.violations == []
    assert engine.supervisor.metrics.pallets_delivered == 12
    assert engine.supervisor.metrics.order_violations == 0
    assert outcome.makespan_s > 0


def test_mutex_is_caught_deadlocking(grid, scenario_s2_orders):
    _, outcome = simulate(grid, scenario_s2_orders, "mutex")
    assert outcome.deadlock
    assert "could" in outcome.deadlock_detail or "taken" in outcome.deadlock_detail


def test_a_run_cut_by_the_time_limit_is_not_a_deadlock(grid, scenario_s2_orders):
    """A fleet still delivering when `max_time_s` comes is unfinished, not deadlocked
    (bench.decision_latency's 500 vehicles were reported deadlocked so)."""
    config = SimConfig(sim=SimSettings(max_time_s=60.0))
    engine = Engine(grid, scenario_s2_orders, [d.id for d in grid.docks], config)
    outcome = engine.run()
    assert outcome.time_limit and not outcome.deadlock and not outcome.finished
    assert engine.supervisor.metrics.pallets_delivered < 12
    assert outcome.deadlock_detail.startswith("time limit reached")
    _, whole = simulate(grid, scenario_s2_orders)
    assert whole.finished and not whole.time_limit and not whole.deadlock


def ring_warehouse() -> Warehouse:
    """A loop that vehicles drive one way: docks -> loading -> truck -> back the other side."""
    spots = {"n0": (0, 0), "n1": (24, 0), "n2": (24, 24), "n3": (0, 20)}
    # n0's radius keeps two AGVs waiting on its docks' access lanes (53 degrees apart) clear
    nodes = {k: Node(k, NodeKind.INTERSECTION, x, y, radius_m=1.2) for k, (x, y) in spots.items()}
    stations = [
        ("Dock-1", NodeKind.DOCK, None, (-4, -3), "n0"),
        ("Dock-2", NodeKind.DOCK, None, (-4, 3), "n0"),
        ("Loading-A", NodeKind.LOADING, "A", (21, -4), "n1"),
        ("Loading-B", NodeKind.LOADING, "B", (27, -4), "n1"),
        ("Truck-1", NodeKind.UNLOADING, None, (28, 21), "n2"),
        ("Truck-2", NodeKind.UNLOADING, None, (28, 27), "n2"),
    ]
    lanes = {}
    for a, b in (("n0", "n1"), ("n1", "n2"), ("n2", "n3"), ("n3", "n0")):
        lanes[f"{a}{b}"] = Lane(f"{a}{b}", a, b, (spots[a], spots[b]), capacity=3)
    for name, kind, pallet, xy, anchor in stations:
        nodes[name] = Node(name, kind, *xy, name=name, pallet=pallet)
        lanes[name] = Lane(name, name, anchor, (xy, spots[anchor]), capacity=1)
    return Warehouse(nodes=nodes, lanes=lanes)


def test_followers_share_a_lane_a_slot_behind(make_order):
    ring = ring_warehouse()
    orders = [
        make_order(ring, "T1", "Truck-1", [{"A": 3}]),
        make_order(ring, "T2", "Truck-2", [{"B": 3}]),
    ]
    engine, outcome = simulate(ring, orders)
    assert outcome.finished and outcome.violations == []
    assert max(engine.occupancy.peak.values()) == 2  # two AGVs drove one lane at once
    assert outcome.min_center_distance_m >= 0.762


def test_same_inputs_give_the_same_run(grid, scenario_s2_orders):
    first, second = [], []
    simulate(grid, scenario_s2_orders, log=first.append)
    simulate(grid, scenario_s2_orders, log=second.append)
    assert first == second


def test_log_records_events_outputs_and_poses(grid, scenario_s2_orders):
    records = []
    simulate(grid, scenario_s2_orders, log=records.append)
    kinds = {
        r.get("event") or r.get("output") or ("poses" if "poses" in r else "?") for r in records
    }
    assert {
        "InFront",
        "Cleared",
        "Arrived",
        "Lifted",
        "Dropped",
        "Proceed",
        "Delivered",
        "poses",
    } <= kinds
    times = [r["t"] for r in records]
    assert times == sorted(times)


def test_s1_with_arcs_delivers_everything_in_order_without_collision() -> None:
    base = Settings()
    settings = replace(base, timing=replace(base.timing, turns=Turns.ARC))
    seen: dict[str, Engine] = {}
    result = run_scenario("s1", settings=settings, inspect=lambda e: seen.setdefault("e", e))
    assert result["pallets_delivered"] == result["pallets_ordered"] == 12
    assert result["order_violations"] == 0 and result["collisions"] == 0
    assert not result["deadlock"]
    tracks = [v.track for v in seen["e"].vehicles.values()]
    assert sum(len(t.arcs) for t in tracks) > 100
    # what is left of spot turns is turning round at stations
    for track in tracks:
        for incoming, outgoing in track.spot_turns.values():
            assert abs(turn_between(incoming, outgoing)) > math.radians(150)
