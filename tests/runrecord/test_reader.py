"""The one run-log reader: header and version, time order, the result line, refusals."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from runrecord.reader import parse_run_log, read_run_log
from runrecord.schema import VERSION
from warehouse.errors import InputError

HEADER = json.dumps({"header": "loadmaster-run", "version": VERSION, "map": "m.geojson"})


def write(path: Path, *records: dict[str, Any]) -> Path:
    path.write_text(
        HEADER + "\n" + "".join(json.dumps(r) + "\n" for r in records), encoding="utf-8"
    )
    return path


def test_records_come_sorted_by_time_keeping_the_written_order_of_equal_times(
    tmp_path: Path,
) -> None:
    log = read_run_log(
        write(
            tmp_path / "run.jsonl",
            {"t": 2.0, "event": "Tick", "n": 1},
            {"t": 1.0, "event": "Tick", "n": 2},
            {"t": 2.0, "output": "Parked", "vehicle": "a", "n": 3},
            {"t": 1.0, "note": "alarm", "n": 4},
        )
    )
    assert [r.data["n"] for r in log.records] == [2, 4, 1, 3]
    assert [r.line for r in log.records] == [3, 5, 2, 4]
    assert log.end_s == 2.0


def test_the_result_line_is_the_result_not_a_record(tmp_path: Path) -> None:
    figures = {"distance_m": 1.5, "makespan_s": 9, "idle_pct": 0, "waiting_pct": 2.5}
    log = read_run_log(
        write(
            tmp_path / "run.jsonl",
            {"t": 1.0, "event": "Tick"},
            {"t": 4.0, "result": {**figures, "pallets_delivered": 3, "planner": "x"}},
        )
    )
    assert [r.kind for r in log.records] == ["Tick"]
    assert log.result is not None and log.result["pallets_delivered"] == 3
    assert log.result["planner"] == "x"  # keys beyond Table III are kept as written
    assert log.end_s == 1.0


def test_a_log_without_a_result_line_has_none(tmp_path: Path) -> None:
    log = read_run_log(write(tmp_path / "run.jsonl", {"t": 1.0, "event": "Tick"}))
    assert log.result is None and log.header["map"] == "m.geojson"


def test_a_header_without_a_version_is_the_first_version() -> None:
    log = parse_run_log(['{"header": "loadmaster-run"}', '{"t": 0, "poses": {}}'], Path("x"))
    assert [r.kind for r in log.records] == ["poses"]


@pytest.mark.parametrize(
    ("lines", "line", "what"),
    [
        (['{"header": "loadmaster-run"}', '{"t": 1, oops'], 2, "not JSON"),
        (['{"t": 0, "event": "Tick"}'], 1, "not a loadmaster run log"),
        (['{"header": "loadmaster-run", "version": 2}'], 1, "version 2"),
        (['{"header": "loadmaster-run", "version": "1"}'], 1, "version '1'"),
        (['{"header": "loadmaster-run"}', "", '{"event": "Tick"}'], 3, "numeric time"),
        (['{"header": "loadmaster-run"}', '{"t": true, "event": "Tick"}'], 2, "numeric time"),
        (['{"header": "loadmaster-run"}', '{"result": {}}'], 2, "numeric time"),
        (['{"header": "loadmaster-run"}', '{"t": 1, "result": []}'], 2, "must be an object"),
        (['{"header": "loadmaster-run"}', '{"t": 1, "result": {"makespan_s": 3}}'], 2, "idle_pct"),
        (['{"header": "loadmaster-run"}', '{"t": 1, "output": "Hold", "vehicle": "a"}'], 2, "node"),
        (['{"header": "loadmaster-run"}', '{"t": 1, "poses": {"a": [1, 2]}}'], 2, "pose of a"),
        (['{"header": "loadmaster-run"}', '{"t": 1, "poses": [1]}'], 2, "poses must be"),
        (['{"header": "loadmaster-run"}', "[1, 2]"], 2, "not a JSON object"),
    ],
)
def test_a_bad_line_is_refused_with_file_and_line(lines: list[str], line: int, what: str) -> None:
    with pytest.raises(InputError, match=what) as caught:
        parse_run_log(lines, Path("run.jsonl"))
    assert caught.value.where == f"run.jsonl:{line}"


def test_a_missing_or_empty_file_is_refused_naming_it(tmp_path: Path) -> None:
    empty = tmp_path / "empty.jsonl"
    empty.write_text("\n\n", encoding="utf-8")
    for path in (tmp_path / "absent.jsonl", empty):
        with pytest.raises(InputError) as caught:
            read_run_log(path)
        assert caught.value.where == str(path)
