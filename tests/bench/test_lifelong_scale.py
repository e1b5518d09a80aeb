"""bench.lifelong_scale on a small fleet: the grid fits the fleet and the run is whole."""

from __future__ import annotations

import pytest

from bench.lifelong_scale import grid_for, run_one


@pytest.mark.parametrize("vehicles", [4, 100, 500])
def test_the_grid_border_holds_a_dock_per_vehicle_and_the_stations(vehicles):
    spec = grid_for(vehicles)
    assert 2 * (spec.columns + spec.rows) - 4 >= vehicles + spec.loading + spec.trucks
    assert spec.docks == vehicles


def test_a_short_run_reports_throughput_against_what_was_offered():
    run = run_one(6, horizon_s=600.0, stream=120.0, seed=3)
    assert run["collisions"] == 0 and not run["deadlock"] and run["order_violations"] == 0
    assert run["pallets_delivered"] > 0
    assert run["throughput_pallets_per_hour"] > 0
    assert run["offered_pallets_per_hour"] > 0
