"""bench.fleet_scaling's orders and its reading of a run log."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.fleet_scaling import between_stops, held_by_cause, write_orders
from runrecord.fold import fold
from runrecord.reader import read_run_log
from warehouse.assets import REFERENCE_MAP
from warehouse.orders import read_order_file
from warehousim.runner import run_scenario


@pytest.mark.parametrize("stops", [1, 3])
def test_every_truck_gets_twelve_pallets_in_equal_stops(tmp_path: Path, stops: int) -> None:
    paths = write_orders(REFERENCE_MAP, 0, tmp_path, stops)
    assert len(paths) == 2  # vmac2011 has two trucks
    for path in paths:
        order = read_order_file(path).order
        assert [sum(s.pallets.values()) for s in order.stops] == [12 // stops] * stops

    def drawn(seed: int) -> list[object]:
        return [
            read_order_file(p).order.stops
            for p in write_orders(REFERENCE_MAP, seed, tmp_path, stops)
        ]

    assert drawn(0) == drawn(0) != drawn(1)  # the seed decides the pallet types


def test_held_time_by_cause_adds_up_to_the_timelines_held_time(tmp_path: Path) -> None:
    path = tmp_path / "s3.jsonl"
    with open(path, "w", encoding="utf-8") as log:
        run_scenario("s3", log=log)
    run_log = read_run_log(path)
    causes = held_by_cause(run_log)
    assert causes and all("agv-" not in cause for cause in causes)
    held = sum(fold(run_log.records, run_log.end_s).held_at_node.values())
    assert sum(causes.values()) == pytest.approx(held, abs=0.1 * len(causes))
    gaps = between_stops(run_log)
    assert {truck: len(g) for truck, g in gaps.items()} == {"Truck-1": 2, "Truck-2": 2}
    assert all(gap > 0 for g in gaps.values() for gap in g)
