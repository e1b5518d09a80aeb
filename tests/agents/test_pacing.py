"""Pacing: simulated time follows the wall clock at the speed-up, and never jumps."""

from __future__ import annotations

import pytest

from agents.pacing import Pacing


def test_simulated_time_runs_scale_times_the_wall_clock_from_the_base() -> None:
    pacing = Pacing(scale=10.0, sim_base=5.0, wall_base=100.0)
    assert pacing.target(5.0, 100.03) == pytest.approx(5.0 + 10.0 * 0.03)


def test_physics_that_fell_too_far_behind_goes_on_by_one_tick_from_where_it_is() -> None:
    pacing = Pacing(scale=10.0, max_lag_s=0.5, tick_s=0.02, sim_base=0.0, wall_base=0.0)
    assert pacing.target(1.0, 2.0) == pytest.approx(1.0 + 10.0 * 0.02)  # 19 s behind: no burst
    assert (pacing.sim_base, pacing.wall_base) == (1.0, 2.0)
    assert pacing.dropped_s == pytest.approx(19.0)
    assert pacing.target(1.2, 2.02) == pytest.approx(1.0 + 10.0 * 0.02)


def test_a_new_scale_counts_from_the_rebase() -> None:
    pacing = Pacing(scale=1.0)
    pacing.rebase(3.0, 50.0, scale=25.0)
    assert pacing.target(3.0, 50.1) == pytest.approx(3.0 + 2.5)
