"""The pose-log checker: footprints compared at common wall times, from the agents' logs only."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from bench.pose_log_check import check_files


def _log(path: Path, poses: list[tuple[float, float, float, str | None]]) -> Path:
    """Write (wall, x, y, load) poses heading along +x, as an agent's pose log."""
    lines = [
        json.dumps({"wall": w, "t": w, "x": x, "y": y, "theta": 0.0, "load": load})
        for w, x, y, load in poses
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_two_vehicles_crossing_one_spot_at_different_times_do_not_overlap(
    tmp_path: Path,
) -> None:
    a = _log(tmp_path / "agv-1.poses.jsonl", [(0, 0, 0, None), (10, 10, 0, None)])
    b = _log(tmp_path / "agv-2.poses.jsonl", [(0, 5, 3, None), (20, 5, 3, None), (30, 5, 0, None)])
    report = check_files([a, b], period_s=0.1)
    assert report.overlaps == []
    # footprint_gap's lower bound when far apart: centre distance less the two half-diagonals
    assert report.min_gap_m == pytest.approx(3 - math.hypot(0.762, 0.635), abs=0.01)
    assert report.min_gap_pair == ("agv-1", "agv-2")


def test_a_follower_that_drives_into_its_leader_is_one_overlap_with_its_depth(
    tmp_path: Path,
) -> None:
    leader = _log(tmp_path / "agv-1.poses.jsonl", [(0, 5, 0, None), (10, 5, 0, None)])
    follower = _log(
        tmp_path / "agv-2.poses.jsonl", [(0, 0, 0, None), (5, 4.5, 0, None), (10, 0, 0, None)]
    )
    report = check_files([leader, follower], period_s=0.05)
    assert len(report.overlaps) == 1
    (overlap,) = report.overlaps
    assert overlap.pair == ("agv-1", "agv-2")
    assert overlap.depth_m == pytest.approx(0.762 - 0.5, abs=0.01)
    assert overlap.start_wall < 5 < overlap.end_wall
    assert report.min_gap_m < 0


def test_a_vehicle_counts_only_from_its_first_pose_and_then_holds_its_last(
    tmp_path: Path,
) -> None:
    early = _log(tmp_path / "agv-1.poses.jsonl", [(0, 5, 0, None), (1, 5, 0, None)])
    late = _log(tmp_path / "agv-2.poses.jsonl", [(2, 5, 0, None), (3, 9, 0, None)])
    report = check_files([early, late], period_s=0.1)
    assert len(report.overlaps) == 1  # agv-1 still stands at (5, 0) when agv-2 appears there
    assert report.overlaps[0].start_wall == pytest.approx(2, abs=0.1)
    before = _log(tmp_path / "agv-3.poses.jsonl", [(0, 9, 0, None), (1, 9, 0, None)])
    gone = _log(tmp_path / "agv-4.poses.jsonl", [(2, 9, 5, None)])
    gap = check_files([before, gone], period_s=0.1).min_gap_m
    assert gap == pytest.approx(5 - math.hypot(0.762, 0.635))


def test_lifts_and_drops_are_counted_from_the_logged_load(tmp_path: Path) -> None:
    poses = [(0, 0, 0, None), (1, 0, 0, "A"), (2, 1, 0, "A"), (3, 1, 0, None), (4, 0, 0, "B")]
    report = check_files([_log(tmp_path / "agv-1.poses.jsonl", poses)], period_s=0.5)
    assert (report.lifts, report.drops) == (2, 1)
    assert math.isinf(report.min_gap_m) and report.as_json()["min_gap_m"] is None
