"""`loadmaster report`: plots and figures for run logs, and refusal of bad logs."""

from __future__ import annotations

import argparse
import importlib.util
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import shapely
from shapely.geometry import box

from runrecord.fold import fold
from runrecord.measures import computed_metrics, distance_from_lanes
from runrecord.reader import read_run_log
from runrecord.report import run, write_report
from server.core.config import SupervisorConfig
from server.core.supervisor import Phase
from warehouse.assets import REFERENCE_MAP
from warehouse.errors import InputError
from warehouse.floorplan import Floorplan
from warehouse.model import Warehouse
from warehouse.orders.missions import plan_missions
from warehouse.orders.model import Stop
from warehouse.orders.model import TruckOrder as OrderFile
from warehouse.synthetic import GridSpec, grid_warehouse
from warehousim.engine import Engine, SimConfig, SimOrder

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
REPO = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Bundle:
    floorplan: Floorplan
    warehouse: Warehouse


def corridor_floorplan(warehouse: Warehouse) -> Floorplan:
    """Walls everywhere but a 2 m corridor around each lane, like a real hall's racks."""
    lanes = shapely.union_all(
        [shapely.LineString(lane.geometry) for lane in warehouse.lanes.values()]
    )
    floor = box(*lanes.buffer(2.0).bounds)
    return Floorplan("synthetic", floor, floor.difference(lanes.buffer(1.0)), ())


def simulate_to_log(
    path: Path,
    warehouse: Warehouse,
    orders: list[SimOrder],
    policy: str,
    with_result: bool = True,
) -> dict[str, Any]:
    """Run WAREHOUSim and write its log as `loadmaster sim --log` does; return the result."""
    records: list[dict[str, Any]] = []
    config = SimConfig(supervisor=SupervisorConfig(policy=policy, seed=3))
    engine = Engine(warehouse, orders, [d.id for d in warehouse.docks], config, log=records.append)
    outcome = engine.run()
    metrics = engine.supervisor.metrics
    result = {
        "map": "synthetic.mif",
        "orders": [o.order_id for o in orders],
        "vehicles": len(engine.vehicles),
        "planner": config.supervisor.planner,
        "policy": policy,
        "seed": 3,
        **metrics.table_row(outcome.makespan_s, at_last_delivery=True),
        "pallets_delivered": metrics.pallets_delivered,
        "pallets_ordered": engine.supervisor.book.pallets_ordered,
    }
    header = {
        "header": "loadmaster-run",
        "source": "warehousim",
        "map": "synthetic.mif",
        "orders": result["orders"],
        "vehicles": result["vehicles"],
        "config": {},
    }
    lines = [header, *records]
    if with_result:
        lines.append({"t": outcome.end_s, "result": result})
    path.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    return result


def truck_order(
    warehouse: Warehouse, order_id: str, truck: str, stops: list[dict[str, int]]
) -> SimOrder:
    order = OrderFile(id=order_id, truck=truck, stops=[Stop(pallets=p) for p in stops])
    groups = plan_missions(order, order_id, warehouse)
    return SimOrder(order_id, tuple(tuple(g) for g in groups))


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    grid = grid_warehouse(GridSpec(columns=4, rows=3, spacing_m=8, capacity=2, seed=1))
    orders = [
        truck_order(grid, "T1", "Truck-1", [{"A": 2, "B": 3, "C": 1}]),
        truck_order(grid, "T2", "Truck-2", [{"A": 1, "B": 1}, {"A": 1, "C": 2}, {"A": 1}]),
    ]
    folder = tmp_path_factory.mktemp("logs")
    results = {
        policy: simulate_to_log(folder / f"{policy}.jsonl", grid, orders, policy)
        for policy in ("modified_bankers", "bankers")
    }
    simulate_to_log(folder / "live.jsonl", grid, orders, "modified_bankers", with_result=False)
    bundle = Bundle(corridor_floorplan(grid), grid)
    return {"folder": folder, "results": results, "bundle": bundle}


def no_map(path: Path) -> Bundle:
    raise InputError(str(path), "no such file")


def figures_in(html: str) -> dict[str, float]:
    return {k: float(v) for k, v in re.findall(r'id="(run\d+-\w+)" data-value="([^"]+)"', html)}


def images_in(html: str) -> list[str]:
    return re.findall(r'<img src="([^"]+)"', html)


def assert_png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    width = int.from_bytes(data[16:20], "big")
    height = int.from_bytes(data[20:24], "big")
    assert width >= 400 and height >= 250 and len(data) > 10_000


@pytest.fixture(scope="module")
def report(runs: dict[str, Any], tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """One report of three logs: two finished runs and one without a result line."""
    folder = runs["folder"]
    logs = [folder / "modified_bankers.jsonl", folder / "bankers.jsonl", folder / "live.jsonl"]
    out = tmp_path_factory.mktemp("report")
    page = write_report(logs, out, load_map=lambda _: runs["bundle"])
    return out, page.read_text(encoding="utf-8")


def test_report_has_every_plot_of_every_run_as_valid_png(report: tuple[Path, str]) -> None:
    out, html = report
    expected = [
        f"run{i}-{kind}.png"
        for i in range(3)
        for kind in ("gantt", "distance", "throughput", "held")
    ]
    assert sorted(images_in(html)) == sorted([*expected, "comparison.png"])
    for name in images_in(html):
        assert_png(out / name)


def test_report_figures_are_the_runs_own_metrics(
    runs: dict[str, Any], report: tuple[Path, str]
) -> None:
    _, html = report
    figures = figures_in(html)
    for index, policy in enumerate(("modified_bankers", "bankers")):
        result = runs["results"][policy]
        for key in ("distance_m", "makespan_s", "idle_pct", "waiting_pct", "pallets_delivered"):
            assert figures[f"run{index}-{key}"] == result[key]
    assert "modified_bankers" in html and "munkres_sa" in html and "synthetic.mif" in html
    assert "The records give" not in html  # records and result line agree


def test_result_line_that_disagrees_with_the_records_is_pointed_out(
    runs: dict[str, Any], tmp_path: Path
) -> None:
    lines = (runs["folder"] / "bankers.jsonl").read_text(encoding="utf-8").splitlines()
    last = json.loads(lines[-1])
    last["result"]["makespan_s"] += 5
    log = tmp_path / "tampered.jsonl"
    log.write_text("\n".join([*lines[:-1], json.dumps(last)]) + "\n", encoding="utf-8")
    html = write_report([log], tmp_path / "out", load_map=no_map).read_text(encoding="utf-8")
    assert "The records give makespan_s" in html
    assert figures_in(html)["run0-makespan_s"] == last["result"]["makespan_s"]


@pytest.mark.parametrize("policy", ["modified_bankers", "bankers"])
def test_figures_computed_from_records_equal_the_supervisors_metrics(
    runs: dict[str, Any], policy: str
) -> None:
    log = read_run_log(runs["folder"] / f"{policy}.jsonl")
    timeline = fold(log.records, log.end_s, str(log.path))
    distance = distance_from_lanes(log, timeline, runs["bundle"].warehouse)
    computed = computed_metrics(timeline, distance, log.end_s)
    result = runs["results"][policy]
    for key, value in computed.items():
        assert value == pytest.approx(result[key], abs=0.011), key


def test_gantt_phases_cover_each_vehicle_without_overlap(runs: dict[str, Any]) -> None:
    log = read_run_log(runs["folder"] / "bankers.jsonl")
    timeline = fold(log.records, log.end_s, str(log.path))
    for vehicle in timeline.vehicles:
        spans = sorted((s for s in timeline.spans if s.vehicle == vehicle), key=lambda s: s.start)
        assert spans[0].start == 0.0 and spans[-1].end == log.end_s
        assert all(a.end == b.start for a, b in zip(spans, spans[1:], strict=False))
        phases = {Phase.TO_PICKUP, Phase.LOADING, Phase.TO_DROP, Phase.UNLOADING, Phase.HOMING}
        assert phases <= {s.phase for s in spans}


def test_log_without_result_gets_computed_figures_and_says_so(
    runs: dict[str, Any], report: tuple[Path, str]
) -> None:
    _, html = report
    live = html[html.index('<section id="run2">') :]
    assert "computed from the records" in live
    result = runs["results"]["modified_bankers"]
    assert figures_in(html)["run2-makespan_s"] == pytest.approx(result["makespan_s"], abs=0.011)
    assert figures_in(html)["run2-pallets_delivered"] == 12


def test_unavailable_map_falls_back_to_poses_and_says_why(
    runs: dict[str, Any], tmp_path: Path
) -> None:
    html = write_report([runs["folder"] / "live.jsonl"], tmp_path, load_map=no_map).read_text(
        "utf-8"
    )
    assert "Map unavailable" in html and "distance from poses" in html
    assert sorted(images_in(html)) == ["run0-distance.png", "run0-gantt.png", "run0-throughput.png"]
    lanes = runs["results"]["modified_bankers"]["distance_m"]
    assert figures_in(html)["run0-distance_m"] == pytest.approx(lanes, rel=0.1)


def test_several_logs_give_a_comparison_table_row_per_log(
    runs: dict[str, Any], report: tuple[Path, str]
) -> None:
    _, html = report
    assert "<h2>Comparison</h2>" in html
    pattern = r'id="cmp-(run\d+-\w+)" data-value="([^"]+)"'
    cells = {k: float(v) for k, v in re.findall(pattern, html)}
    assert {k.split("-")[0] for k in cells} == {"run0", "run1", "run2"}
    for index, policy in enumerate(("modified_bankers", "bankers")):
        assert cells[f"run{index}-makespan_s"] == runs["results"][policy]["makespan_s"]


@pytest.mark.parametrize(
    ("text", "line", "what"),
    [
        ('{"header": "loadmaster-run"}\n{"t": 1, "event": "Arrived"\n', 2, "not JSON"),
        ('{"t": 0, "event": "Tick"}\n', 1, "not a loadmaster run log"),
        ('{"header": "loadmaster-run", "version": 99}\n', 1, "version 99"),
        ('{"header": "loadmaster-run"}\n\n{"event": "Tick"}\n', 3, "numeric time"),
        ('{"header": "loadmaster-run"}\n{"t": 1, "output": "Hold", "vehicle": "a"}\n', 2, "node"),
        ('{"header": "loadmaster-run"}\n{"t": 1, "result": {"makespan_s": 3}}\n', 2, "distance_m"),
        ('{"header": "loadmaster-run"}\n[1, 2]\n', 2, "not a JSON object"),
    ],
)
def test_bad_log_is_refused_with_file_and_line(
    tmp_path: Path, text: str, line: int, what: str
) -> None:
    log = tmp_path / "bad.jsonl"
    log.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match=what) as caught:
        write_report([log], tmp_path / "out")
    assert caught.value.where == f"{log}:{line}"


def test_missing_or_empty_log_is_refused_naming_the_file(tmp_path: Path) -> None:
    for log in (tmp_path / "absent.jsonl", tmp_path / "empty.jsonl"):
        if log.name == "empty.jsonl":
            log.write_text("\n", encoding="utf-8")
        with pytest.raises(InputError) as caught:
            write_report([log], tmp_path / "out")
        assert caught.value.where == str(log)


def test_vehicle_seen_before_it_registered_is_refused_with_the_line(tmp_path: Path) -> None:
    log = tmp_path / "orphan.jsonl"
    log.write_text(
        '{"header": "loadmaster-run"}\n{"t": 2, "event": "Lifted", "vehicle": "agv-9"}\n',
        encoding="utf-8",
    )
    with pytest.raises(InputError, match="before it registered") as caught:
        write_report([log], tmp_path / "out")
    assert caught.value.where == f"{log}:2"


needs_mapfile = pytest.mark.skipif(
    importlib.util.find_spec("warehouse.mapfile") is None,
    reason="warehouse.mapfile not written yet",
)


@needs_mapfile
def test_report_of_scenario_s1_has_every_plot_and_its_metrics(tmp_path: Path) -> None:
    from warehousim.runner import run_scenario

    log = tmp_path / "s1.jsonl"
    with log.open("w", encoding="utf-8") as sink:
        result = run_scenario("s1", log=sink)
    run(argparse.Namespace(logs=[log], out=tmp_path / "report"))
    html = (tmp_path / "report" / "report.html").read_text(encoding="utf-8")
    assert sorted(images_in(html)) == [
        "run0-distance.png",
        "run0-gantt.png",
        "run0-held.png",
        "run0-throughput.png",
    ]
    for name in images_in(html):
        assert_png(tmp_path / "report" / name)
    figures = figures_in(html)
    for key in ("distance_m", "makespan_s", "idle_pct", "waiting_pct", "pallets_delivered"):
        assert figures[f"run0-{key}"] == result[key]
    assert str(REFERENCE_MAP) in html


def test_a_lifelong_run_is_reported_with_its_throughput_over_time(tmp_path: Path) -> None:
    from warehousim.lifelong_run import run_lifelong

    log_path = tmp_path / "lifelong.jsonl"
    with log_path.open("w") as log:
        result = run_lifelong(REFERENCE_MAP, 1800.0, stream=30.0, warmup_s=300.0, log=log)
    assert result["pallets_delivered"] > 0
    html = write_report([log_path], tmp_path / "out").read_text(encoding="utf-8")
    assert "run0-throughput.png" in images_in(html)
    assert_png(tmp_path / "out" / "run0-throughput.png")
    assert f"{result['throughput_pallets_per_hour']} pallets/h" in html
