"""Time at the drop gate of pipelined loading is measured apart from the scheduler's holds."""

from __future__ import annotations

import io
from dataclasses import replace

from runrecord.fold import fold
from runrecord.measures import computed_metrics, distance_from_lanes
from runrecord.reader import parse_run_log
from server.core.settings import Settings
from warehouse.assets import REFERENCE_MAP
from warehouse.mapfile import load_map
from warehousim.runner import run_scenario


def test_the_core_and_the_records_agree_on_the_time_at_the_drop_gate(tmp_path) -> None:
    log = io.StringIO()
    result = run_scenario("s2", log=log)
    path = tmp_path / "s2.jsonl"
    run = parse_run_log(log.getvalue().splitlines(), path)
    timeline = fold(run.records, run.end_s, str(path))
    warehouse = load_map(REFERENCE_MAP, Settings().layout.lanes).warehouse
    measured = computed_metrics(timeline, distance_from_lanes(run, timeline, warehouse), run.end_s)
    assert result["drop_gate_pct"] > 0.0  # S2's pipelined vehicles do wait at the gate
    assert measured["drop_gate_pct"] == result["drop_gate_pct"]
    assert measured["waiting_pct"] == result["waiting_pct"]


def test_strict_stop_groups_never_wait_at_a_drop_gate() -> None:
    tree = Settings()
    strict = replace(tree, supervisor=replace(tree.supervisor, pipeline_depth=0))
    assert run_scenario("s2", settings=strict)["drop_gate_pct"] == 0.0
