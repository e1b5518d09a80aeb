"""The paper's Table II scenarios as shipped in orders/: contents, equivalence with JSON, and
the loading order they imply."""

from __future__ import annotations

import json

import pytest

from warehouse.orders import (
    Stop,
    TruckOrder,
    load_order_file,
    parse_order_json,
    plan_missions,
)

from .conftest import ORDERS, star_warehouse

TABLE_II = {
    "s1": {
        "T1": [{"A": 2, "B": 3, "C": 1}],
        "T2": [{"A": 3, "B": 1, "C": 2}],
    },
    "s2": {
        "T1": [{"A": 2, "B": 3, "C": 1}],
        "T2": [{"A": 1, "B": 1}, {"A": 1, "C": 2}, {"A": 1}],
    },
    "s3": {
        "T1": [{"A": 1, "B": 1, "C": 1}, {"A": 1, "B": 1}, {"B": 1}],
        "T2": [{"A": 1, "B": 1}, {"A": 1, "C": 2}, {"A": 1}],
    },
}
CASES = [(s, t) for s, trucks in TABLE_II.items() for t in trucks]

pytestmark = pytest.mark.skipif(not ORDERS.is_dir(), reason="orders/ folder absent")


def expected(scenario: str, truck: str) -> TruckOrder:
    stops = [Stop(pallets=p) for p in TABLE_II[scenario][truck]]
    return TruckOrder(id=f"{scenario.upper()}-{truck}", truck=f"Truck-{truck[1]}", stops=stops)


@pytest.mark.parametrize(("scenario", "truck"), CASES)
def test_scenario_file_holds_table_ii(scenario: str, truck: str) -> None:
    assert load_order_file(ORDERS / scenario / f"{truck}.xml") == expected(scenario, truck)


@pytest.mark.parametrize("scenario", TABLE_II)
def test_every_scenario_has_twelve_pallets(scenario: str) -> None:
    orders = [load_order_file(ORDERS / scenario / f"{t}.xml") for t in ("T1", "T2")]
    assert sum(order.pallet_count for order in orders) == 12


@pytest.mark.parametrize(("scenario", "truck"), CASES)
def test_scenario_as_json_equals_scenario_as_xml(scenario: str, truck: str) -> None:
    xml_order = load_order_file(ORDERS / scenario / f"{truck}.xml")
    text = xml_order.model_dump_json()
    assert parse_order_json(text, "x.json") == xml_order
    assert parse_order_json(json.loads(text), "x.json") == xml_order


def test_example_json_file_equals_s2_t2_xml() -> None:
    assert load_order_file(ORDERS / "examples" / "S2-T2.json") == load_order_file(
        ORDERS / "s2" / "T2.xml"
    )


def test_s2_t2_is_loaded_a_then_acc_then_ab() -> None:
    groups = plan_missions(load_order_file(ORDERS / "s2" / "T2.xml"), "S2-T2", star_warehouse())
    assert [[m.pallet for m in group] for group in groups] == [["A"], ["A", "C", "C"], ["A", "B"]]
    assert [{m.stop for m in group} for group in groups] == [{3}, {2}, {1}]
    assert [{m.rank for m in group} for group in groups] == [{0}, {1}, {2}]


def test_single_stop_order_is_one_group() -> None:
    groups = plan_missions(load_order_file(ORDERS / "s1" / "T1.xml"), "S1-T1", star_warehouse())
    assert [sorted(m.pallet for m in group) for group in groups] == [list("AABBBC")]
