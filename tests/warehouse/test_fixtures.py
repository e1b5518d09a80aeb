"""Ordinary floorplans nobody on the project drew for the builder, one per layout class, in both
conventions and several units: each builds, keeps every separation rule and drives cleanly."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import networkx as nx
import pytest

from runrecord.result import is_clean
from warehouse.floorplan import Floorplan
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.orders import Stop, TruckOrder, order_to_xml
from warehouse.quality import all_reachable
from warehousim.runner import run_simulation

FIXTURES = Path(__file__).resolve().parent / "fixtures"
Problems = Callable[[Warehouse, Floorplan], list[str]]
PLANS = sorted(FIXTURES.glob("*.mif"))


def _orders(warehouse: Warehouse, directory: Path) -> list[Path]:
    """Every truck loads one pallet of every type, in two stops."""
    pallets = [node.pallet for node in warehouse.loading_stations if node.pallet]
    paths = []
    for number, truck in enumerate(warehouse.trucks, start=1):
        stops = [Stop(pallets={p: 1}) for p in pallets[:1]] + [
            Stop(pallets=dict.fromkeys(pallets, 1))
        ]
        path = directory / f"order-{number}.xml"
        path.write_bytes(order_to_xml(TruckOrder(id=f"T{number}", truck=truck.id, stops=stops)))
        paths.append(path)
    return paths


def test_every_layout_class_has_fixtures_in_both_conventions() -> None:
    classes = {p.stem.rsplit("-", 2)[0] for p in PLANS}
    assert classes == {
        "dock-row", "tight-row", "wall-corner", "dead-end", "on-lane", "one-way", "two-rooms",
    }  # fmt: skip
    for name in classes:
        assert {p.stem.rsplit("-", 2)[1] for p in PLANS if p.stem.startswith(name)} == {
            "nist",
            "ours",
        }


@pytest.mark.parametrize("plan", PLANS, ids=[p.stem for p in PLANS])
def test_fixture_builds_separated_and_drives_cleanly(
    plan: Path, tmp_path: Path, layout_problems: Problems
) -> None:
    bundle = load_map(plan)
    warehouse = bundle.warehouse
    assert layout_problems(warehouse, bundle.floorplan) == []
    assert nx.is_connected(warehouse.graph) and all_reachable(warehouse)
    result = run_simulation(plan, _orders(warehouse, tmp_path), vehicles=len(warehouse.docks))
    assert is_clean(result), (result["deadlock_detail"], result["safety_violations"][:3])


def test_docks_side_by_side_each_get_a_square_bay_of_their_own() -> None:
    warehouse = load_map(FIXTURES / "dock-row-ours-cm.mif").warehouse
    junctions = set()
    for dock in warehouse.docks:
        lane = warehouse.access_lane(dock.id)
        (x0, _), (x1, _) = lane.geometry[0], lane.geometry[-1]
        junctions.add(lane.other_end(dock.id))
        assert lane.length_m < 2.6 and abs(x1 - x0) < 0.5
    assert len(junctions) == len(warehouse.docks)


def test_a_station_drawn_on_a_lane_stays_a_leaf_where_it_was_drawn() -> None:
    warehouse = load_map(FIXTURES / "on-lane-nist-m.mif").warehouse
    assert warehouse.nodes["Truck-1"].position == (25.0, 6.0)
    assert warehouse.graph.degree("Truck-1") == 1
    assert warehouse.access_lane("Truck-1").length_m < 3.2


def test_the_same_hall_in_other_units_builds_the_same_lane_graph() -> None:
    metres = load_map(FIXTURES / "dead-end-nist-cm.mif").warehouse
    millimetres = load_map(FIXTURES / "dead-end-ours-mm.mif").warehouse
    assert sorted(metres.nodes) == sorted(millimetres.nodes)
    assert metres.total_lane_length_m == pytest.approx(millimetres.total_lane_length_m, abs=0.01)
