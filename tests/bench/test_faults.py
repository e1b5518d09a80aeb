"""Faults against the real processes: `loadmaster serve` and four agents on loopback, at 30x.

Each test injects one kind of fault into a run of scenario S1 and asks what a user would:
were all 12 pallets loaded once each, in order, with no two AGV footprints overlapping in the
agents' own pose logs.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.faults import Fault, FaultRunOutcome, run_once

pytestmark = pytest.mark.slow
SPEED = 30.0
TIMEOUT_S = 120.0


def _run(tmp_path: Path, *faults: Fault) -> FaultRunOutcome:
    result = run_once(1, "s1", SPEED, tmp_path, TIMEOUT_S, 0.0, faults)
    assert result.problems == []
    assert [f["kind"] for f in result.faults] == [f.kind for f in faults]
    return result


def _all_loaded_once_in_order_without_overlap(result: FaultRunOutcome) -> None:
    assert (result.delivered, result.expected, result.lost, result.duplicated) == (12, 12, 0, 0)
    assert result.in_order
    assert (result.lifts, result.drops) == (12, 12)
    assert result.overlaps == 0 and result.min_gap_m is not None and result.min_gap_m > 0
    assert result.complete


def test_s1_completes_after_the_supervisor_is_killed_mid_run_and_restarted(
    tmp_path: Path,
) -> None:
    result = _run(tmp_path, Fault("supervisor_kill", after_delivered=4, duration_s=0.5))
    _all_loaded_once_in_order_without_overlap(result)


def test_s1_completes_after_an_agent_is_killed_and_restarted_from_its_state_file(
    tmp_path: Path,
) -> None:
    fault = Fault("agent_kill", after_delivered=3, vehicle="agv-2", duration_s=0.5)
    result = _run(tmp_path, fault)
    _all_loaded_once_in_order_without_overlap(result)
    assert (tmp_path / "agv-2.state").exists()


def test_s1_completes_when_a_vehicle_link_goes_dark_then_garbles_lines(tmp_path: Path) -> None:
    dark = Fault("blackhole", after_delivered=2, duration_s=6.0)  # longer than lost_after_s
    garbled = Fault("garble", after_delivered=6, duration_s=5.0)
    result = _run(tmp_path, dark, garbled)
    _all_loaded_once_in_order_without_overlap(result)
