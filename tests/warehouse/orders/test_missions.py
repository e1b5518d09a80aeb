"""Missions: one per pallet, grouped last stop first, with ids and stations from the map."""

from __future__ import annotations

import pytest

from warehouse.errors import OrderError
from warehouse.model import Warehouse
from warehouse.orders import (
    Mission,
    Stop,
    TruckOrder,
    plan_missions,
    read_order_json,
    read_order_xml,
)


def order(truck: str = "Truck-2", *stops: dict[str, int]) -> TruckOrder:
    return TruckOrder(truck=truck, stops=[Stop(pallets=p) for p in stops or ({"A": 1},)])


def test_each_pallet_becomes_a_mission_from_its_loading_station(warehouse: Warehouse) -> None:
    groups = plan_missions(order("Truck-2", {"B": 1}, {"A": 2}), "o7", warehouse)
    assert groups == [
        [
            Mission("o7/s2/A/1", "o7", "Truck-2", 2, 0, "A", "Loading-A"),
            Mission("o7/s2/A/2", "o7", "Truck-2", 2, 0, "A", "Loading-A"),
        ],
        [Mission("o7/s1/B/1", "o7", "Truck-2", 1, 1, "B", "Loading-B")],
    ]


def test_mission_ids_are_unique_and_deterministic(warehouse: Warehouse) -> None:
    planned = order("Truck-1", {"A": 3, "B": 2}, {"A": 2, "C": 1}, {"A": 1})
    first = [m.id for g in plan_missions(planned, "o", warehouse) for m in g]
    again = [m.id for g in plan_missions(planned, "o", warehouse) for m in g]
    assert first == again
    assert len(set(first)) == len(first) == planned.pallet_count


def test_truck_and_pallet_names_match_the_map_case_insensitively(warehouse: Warehouse) -> None:
    (group,) = plan_missions(order("truck-1", {"c": 1}), "o", warehouse)
    assert group[0].truck == "Truck-1"
    assert group[0].pallet == "C"
    assert group[0].loading_station == "Loading-C"


def test_unknown_truck_is_an_order_error_naming_the_order(warehouse: Warehouse) -> None:
    with pytest.raises(OrderError) as caught:
        plan_missions(order("Truck-9"), "o1", warehouse)
    assert caught.value.where == "order o1"
    assert "unknown truck 'Truck-9'" in caught.value.what
    assert "Truck-1, Truck-2" in caught.value.what


def test_loading_station_is_not_a_truck(warehouse: Warehouse) -> None:
    with pytest.raises(OrderError, match="unknown truck"):
        plan_missions(order("Loading-A"), "o1", warehouse)


def test_pallet_type_no_station_produces_is_an_order_error(warehouse: Warehouse) -> None:
    with pytest.raises(OrderError) as caught:
        plan_missions(order("Truck-1", {"A": 1}, {"D": 1}), "o1", warehouse)
    assert str(caught.value) == (
        "order o1: stop 2: no loading station produces pallet type 'D' (this map produces: A, B, C)"
    )


def test_map_errors_for_an_xml_order_point_at_its_line(warehouse: Warehouse) -> None:
    data = (
        b'<truck-order truck="Truck-1">\n<stop>\n<pallet type="A"/>\n<pallet type="Z"/>\n'
        b"</stop>\n</truck-order>"
    )
    sourced = read_order_xml(data, "t.xml")
    with pytest.raises(OrderError) as caught:
        plan_missions(sourced.order, "t", warehouse, sourced.source)
    assert caught.value.where == "t.xml:4"
    assert caught.value.what.startswith("stop 1: no loading station produces pallet type 'Z'")


def test_unknown_truck_in_an_xml_order_points_at_the_root_line(warehouse: Warehouse) -> None:
    sourced = read_order_xml(
        b'\n<truck-order truck="Lorry"><stop><pallet type="A"/></stop></truck-order>', "t.xml"
    )
    with pytest.raises(OrderError) as caught:
        plan_missions(sourced.order, "t", warehouse, sourced.source)
    assert caught.value.where == "t.xml:2"


def test_map_errors_for_a_json_order_give_the_json_path(warehouse: Warehouse) -> None:
    sourced = read_order_json(
        {"truck": "Truck-1", "stops": [{"pallets": {"A": 1}}, {"pallets": {"Q": 1}}]}, "o.json"
    )
    with pytest.raises(OrderError) as caught:
        plan_missions(sourced.order, "o", warehouse, sourced.source)
    assert str(caught.value).startswith("o.json: stops[1].pallets.Q: no loading station")
