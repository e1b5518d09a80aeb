"""Lifelong WAREHOUSim: orders released over time, trucks coming and going, a horizon."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from server.core.config import SupervisorConfig
from server.core.settings import SimSettings
from warehousim.arrivals import Arrival, all_at_start, random_stream, read_arrivals
from warehousim.engine import Engine, SimConfig
from warehousim.lifelong import FleetTotals, TruckLine, WindowStats, percentile
from warehousim.lifelong_run import run_lifelong

REPO = Path(__file__).resolve().parents[2]
VMAC = REPO / "maps" / "vmac2011.mif"


def run_stream(warehouse, arrivals, horizon_s, warmup_s=0.0, log=None):
    config = SimConfig(supervisor=SupervisorConfig(seed=3))
    docks = [d.id for d in warehouse.docks]
    engine = Engine(warehouse, [], docks, config, log, arrivals, horizon_s, warmup_s)
    return engine, engine.run()


def test_random_stream_is_seeded_and_within_the_horizon(grid):
    first = random_stream(grid, 20, 3600, seed=7)
    again = random_stream(grid, 20, 3600, seed=7)
    other = random_stream(grid, 20, 3600, seed=8)
    assert first == again and first != other
    assert all(0 <= a.at < 3600 for a in first)
    assert [a.at for a in first] == sorted(a.at for a in first)
    assert {a.truck for a in first} <= {t.id for t in grid.trucks}
    assert len({a.order.order_id for a in first}) == len(first)


def test_every_released_order_is_loaded_in_order_or_still_open(grid):
    arrivals = random_stream(grid, 30, 1800, seed=2)
    engine, outcome = run_stream(grid, arrivals, horizon_s=1800)
    assert not outcome.deadlock and outcome.violations == []
    line = engine.line
    assert set(line.arrived) == {a.order.order_id for a in arrivals}
    assert line.completed, "a half-hour stream loads some trucks"
    book = engine.supervisor.book
    for order_id in line.arrived:
        progress = book.orders.get(order_id)
        if order_id in line.completed:
            assert progress is not None and progress.done
        else:
            assert progress is None or not progress.done  # open, or its truck still queued
    assert engine.supervisor.metrics.order_violations == 0
    assert all(line.completed[o] - line.arrived[o] >= 0 for o in line.completed)


def test_the_next_truck_takes_the_station_only_when_the_last_one_is_loaded(grid, make_order):
    first = make_order(grid, "first", "Truck-1", [{"A": 2}])
    second = make_order(grid, "second", "Truck-1", [{"B": 1}])
    records: list[dict] = []
    engine, outcome = run_stream(
        grid, [Arrival(0.0, first), Arrival(0.0, second)], horizon_s=3600, log=records.append
    )
    assert not outcome.deadlock and outcome.violations == []
    added = {r["order_id"]: r["t"] for r in records if r.get("event") == "OrderAdded"}
    done = {r["order_id"]: r["t"] for r in records if r.get("output") == "OrderCompleted"}
    assert added["first"] == 0.0
    assert added["second"] == done["first"]
    assert engine.line.completed["second"] - engine.line.arrived["second"] > done["first"]


def test_orders_due_at_one_time_reach_the_core_at_that_time(grid, make_order):
    orders = [
        make_order(grid, "a", "Truck-1", [{"A": 1}]),
        make_order(grid, "b", "Truck-2", [{"B": 1}]),
    ]
    records: list[dict] = []
    arrivals = [Arrival(60.0, o) for o in orders]
    run_stream(grid, arrivals, horizon_s=900, log=records.append)
    added = [r for r in records if r.get("event") == "OrderAdded"]
    assert [(r["order_id"], r["t"]) for r in added] == [("a", 60.0), ("b", 60.0)]


def test_an_idle_fleet_waiting_for_orders_is_not_a_deadlock(grid, make_order):
    late = make_order(grid, "late", "Truck-1", [{"A": 1}])
    config = SimConfig(sim=SimSettings(stall_s=100.0))
    docks = [d.id for d in grid.docks]
    engine = Engine(grid, [], docks, config, None, [Arrival(500.0, late)], 1500.0)
    outcome = engine.run()
    assert not outcome.deadlock
    assert "late" in engine.line.completed


def test_same_seed_gives_the_same_lifelong_result():
    first = run_lifelong(VMAC, 1200, stream=12, warmup_s=300, seed=5)
    again = run_lifelong(VMAC, 1200, stream=12, warmup_s=300, seed=5)
    for result in (first, again):
        result.pop("wall_s")
    assert first == again
    assert first["collisions"] == 0 and not first["deadlock"]
    assert first["lead_time_p50_s"] is None or first["lead_time_p50_s"] >= 0
    assert first["orders_released"] == first["orders_loaded"] + first["orders_open_at_horizon"]


def test_arrivals_file_names_files_and_inline_orders(tmp_path):
    (tmp_path / "t1.json").write_text(
        json.dumps({"truck": "Truck-1", "stops": [{"pallets": {"A": 1}}]})
    )
    listing = [
        {"at": 30, "order": {"id": "inline", "truck": "Truck-2", "stops": [{"pallets": {"B": 1}}]}},
        {"at": 0, "order": "t1.json"},
    ]
    path = tmp_path / "arrivals.json"
    path.write_text(json.dumps(listing))
    from warehouse.mapfile import load_map

    arrivals = read_arrivals(path, load_map(VMAC).warehouse)
    assert [(a.at, a.order.order_id) for a in arrivals] == [(0.0, "t1"), (30.0, "inline")]


@pytest.mark.parametrize(
    "listing",
    [{"at": 0}, [{"at": -1, "order": "x.json"}], [{"at": 0, "order": 3}], [{"when": 0}]],
)
def test_bad_arrivals_files_are_input_errors(tmp_path, listing):
    from warehouse.errors import InputError
    from warehouse.mapfile import load_map

    path = tmp_path / "arrivals.json"
    path.write_text(json.dumps(listing))
    with pytest.raises(InputError):
        read_arrivals(path, load_map(VMAC).warehouse)


def test_truck_line_queues_a_second_truck_for_the_same_station(grid, make_order):
    line = TruckLine()
    one = Arrival(0.0, make_order(grid, "one", "Truck-1", [{"A": 1}]))
    two = Arrival(5.0, make_order(grid, "two", "Truck-1", [{"A": 1}]))
    assert line.arrive(one) and not line.arrive(two)
    assert line.complete("one", 40.0) == two
    assert line.complete("two", 90.0) is None
    assert line.open_orders == 0


def test_window_counts_only_what_happened_after_the_warm_up(grid, make_order):
    line = TruckLine()
    for name, at in (("early", 0.0), ("late", 150.0)):
        line.arrive(Arrival(at, make_order(grid, name, "Truck-1", [{"A": 1}])))
    line.completed = {"early": 50.0, "late": 250.0}
    stats = WindowStats(
        FleetTotals(100.0, 0.0, 0.0, 0.0),
        FleetTotals(400.0, 300.0, 60.0, 10.0),
        2,
        [50.0, 250.0],
        line,
    ).as_dict()
    assert stats["pallets_in_window"] == 1
    assert stats["throughput_pallets_per_hour"] == 12.0
    assert stats["lead_time_p50_s"] == 100.0
    assert stats["idle_pct"] == 50.0 and stats["utilisation_pct"] == 50.0
    assert stats["waiting_pct"] == 10.0


def test_percentile_interpolates():
    assert percentile([], 50) is None
    assert percentile([1.0, 2.0, 3.0, 4.0], 50) == 2.5
    assert percentile([5.0], 95) == 5.0


def test_all_at_start_is_a_source_too(grid, scenario_s2_orders):
    engine, outcome = run_stream(grid, all_at_start(scenario_s2_orders), horizon_s=4000)
    assert not outcome.deadlock and outcome.violations == []
    assert set(engine.line.completed) == {"T1", "T2"}


def test_cli_prints_lifelong_json():
    command = [sys.executable, "-m", "loadmaster", "sim", "--map", str(VMAC), "--vehicles", "2"]
    command += ["--stream", "6", "--horizon", "900", "--seed", "1", "--json"]
    done = subprocess.run(command, capture_output=True, text=True, cwd=REPO, check=False)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    for key in ("throughput_pallets_per_hour", "lead_time_p50_s", "lead_time_p95_s"):
        assert key in result
