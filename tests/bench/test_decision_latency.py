"""bench.decision_latency: a short run prints the figures it promises, from questions it timed."""

from __future__ import annotations

import json

import pytest

from bench import decision_latency


def test_a_capped_run_reports_latency_spread_and_run_times(
    capsys: pytest.CaptureFixture[str],
) -> None:
    decision_latency.main(["--fleets", "4", "--max-calls", "40"])
    (case,) = json.loads(capsys.readouterr().out)["cases"]
    assert case["vehicles"] == 4 and case["admits_move_calls"] == 40
    assert 0 < case["p50_us"] <= case["p99_us"] <= case["max_us"]
    run = case["simulation"]
    assert case["admits_move_cpu_s"] <= run["cpu_s"] and {"wall_s", "stopped_at_s"} <= set(run)


def test_a_whole_run_says_how_it_ended(capsys: pytest.CaptureFixture[str]) -> None:
    """Finished, deadlocked or cut by the time limit are told apart (the 500-vehicle run was
    cut by the time limit and reported as a deadlock)."""
    decision_latency.main(["--fleets", "4"])
    (case,) = json.loads(capsys.readouterr().out)["cases"]
    run = case["simulation"]
    assert run["finished"] and not run["deadlock"] and not run["time_limit"]
    assert run["pallets_delivered"] == run["pallets_ordered"] == 8 and "stopped" not in run
    assert run["collisions"] == 0 and run["end_s"] >= run["makespan_s"] > 0
