"""The run's figures read one way: the status word, clean and safe, the Table III row."""

from __future__ import annotations

import io
import json
from typing import Any

import pytest

from runrecord import table
from runrecord.result import RunResult, is_clean, is_safe, status_of
from runrecord.schema import VERSION
from runrecord.writer import RecordWriter

OK: dict[str, Any] = {
    "distance_m": 1234.4,
    "makespan_s": 411.0,
    "idle_pct": 12.5,
    "waiting_pct": 3.25,
    "pallets_delivered": 12,
    "pallets_ordered": 12,
    "collisions": 0,
    "deadlock": False,
    "order_violations": 0,
    "lower_bound_s": 300.0,
    "moves_held": 7,
    "safety_violations": [],
}


@pytest.mark.parametrize(
    ("change", "word"),
    [
        ({}, "ok"),
        ({"deadlock": True, "collisions": 1}, "DEADLOCK"),
        ({"collisions": 1}, "UNSAFE"),
        ({"safety_violations": [{"kind": "overlap"}]}, "UNSAFE"),
        ({"order_violations": 2}, "OUT OF ORDER"),
        ({"pallets_delivered": 11}, "INCOMPLETE"),
    ],
)
def test_the_status_word_names_the_worst_thing_that_happened(
    change: dict[str, Any], word: str
) -> None:
    result: Any = {**OK, **change}
    assert status_of(result) == word
    assert is_clean(result) == (word == "ok")
    assert is_safe(result) == (word in ("ok", "INCOMPLETE"))


def test_a_live_status_without_safety_violations_reads_as_none() -> None:
    live: Any = {k: v for k, v in OK.items() if k != "safety_violations"}
    assert status_of(live) == "ok"


def test_the_table_iii_row_shows_times_as_minutes_and_seconds() -> None:
    result: RunResult = {**OK}  # type: ignore[typeddict-item]
    assert table.row("s1", result) == (
        "s1", "1234 m", "6:51", "12/12", "12.50%", "3.25%", "5:00", "7", "ok"
    )  # fmt: skip
    assert table.row("s1", {**result, "lower_bound_s": None})[6] == "-"


def test_the_writer_stamps_the_version_and_makes_the_result_plain_json() -> None:
    stream = io.StringIO()
    writer = RecordWriter(stream)
    writer.header(source="warehousim", map="m.mif")
    writer.record({"t": 1.25, "event": "Tick"})
    writer.result(3.14159, {"distance_m": 1.0, "lanes": {"a"} and "one-way", "path": object})
    header, tick, last = (json.loads(line) for line in stream.getvalue().splitlines())
    assert header == {"header": "loadmaster-run", "version": VERSION, "source": "warehousim",
                      "map": "m.mif"}  # fmt: skip
    assert tick == {"t": 1.25, "event": "Tick"}
    assert last["t"] == 3.142 and last["result"]["path"] == str(object)
