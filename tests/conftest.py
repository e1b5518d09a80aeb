"""Fixtures shared across packages: a small WAREHOUSim run log, read by the run record's tests
and replayed by the browser tests."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from runrecord.writer import RecordWriter
from warehouse.orders.missions import Mission
from warehouse.synthetic import GridSpec, grid_warehouse
from warehousim.engine import Engine, SimOrder


def make_run_log(folder: Path) -> Path:
    """A WAREHOUSim run on a 4x3 grid (4 AGVs, two trucks), its map saved as GeoJSON."""
    warehouse = grid_warehouse(GridSpec(columns=4, rows=3, seed=1))
    map_path = folder / "grid.geojson"
    map_path.write_text(json.dumps(warehouse.to_geojson()), encoding="utf-8")

    def mission(order: str, truck: str, stop: int, rank: int, pallet: str) -> Mission:
        station = warehouse.loading_station_for(pallet)
        assert station is not None
        return Mission(f"{order}/s{stop}/{pallet}/1", order, truck, stop, rank, pallet, station.id)

    orders = [
        SimOrder(
            "T1",
            (
                (mission("T1", "Truck-1", 2, 0, "A"), mission("T1", "Truck-1", 2, 0, "B")),
                (mission("T1", "Truck-1", 1, 1, "C"),),
            ),
        ),
        SimOrder("T2", ((mission("T2", "Truck-2", 1, 0, "A"),),)),
    ]
    log_path = folder / "run.jsonl"
    with log_path.open("w", encoding="utf-8") as out:
        writer = RecordWriter(out)
        writer.header(source="warehousim", map="grid.geojson")
        engine = Engine(warehouse, orders, [d.id for d in warehouse.docks], log=writer.record)
        assert engine.run().finished
    return log_path


@pytest.fixture(scope="session")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_run_log(tmp_path_factory.mktemp("replay"))
