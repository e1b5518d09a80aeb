"""JSON orders: the same content as XML, with errors that give the JSON path."""

from __future__ import annotations

import json

import pytest

from warehouse.errors import OrderError
from warehouse.orders import MAX_PALLETS, Stop, TruckOrder, parse_order_json

GOOD = {"id": "o1", "truck": "Truck-1", "stops": [{"pallets": {"B": 3, "A": 1}}]}


def error_of(data: object) -> OrderError:
    with pytest.raises(OrderError) as caught:
        parse_order_json(data if isinstance(data, str) else json.dumps(data), "order.json")
    return caught.value


def with_stops(*stops: object) -> dict[str, object]:
    return {"truck": "Truck-1", "stops": list(stops)}


@pytest.mark.parametrize("form", ["text", "bytes", "dict"])
def test_text_bytes_and_decoded_dicts_give_the_same_order(form: str) -> None:
    text = json.dumps(GOOD)
    data = {"text": text, "bytes": text.encode(), "dict": GOOD}[form]
    order = parse_order_json(data, "order.json")  # type: ignore[arg-type]
    assert order == TruckOrder(id="o1", truck="Truck-1", stops=[Stop(pallets={"B": 3, "A": 1})])
    assert list(order.stops[0].pallets) == ["B", "A"]


@pytest.mark.parametrize("count", [0, -2, 1.5, 2.0, "2", True, None])
def test_count_that_is_not_a_positive_integer_names_its_path(count: object) -> None:
    error = error_of(with_stops({"pallets": {"A": 1}}, {"pallets": {"B": 1, "A": count}}))
    assert error.where == "order.json"
    assert error.what == "stops[1].pallets.A: count must be a positive integer"


def test_order_with_no_stops_is_rejected() -> None:
    assert error_of(with_stops()).what == "stops: an order needs at least one stop"


def test_stop_with_no_pallets_is_rejected() -> None:
    error = error_of(with_stops({"pallets": {}}))
    assert error.what == "stops[0].pallets: a stop needs at least one pallet"


def test_unknown_field_is_rejected() -> None:
    error = error_of({**GOOD, "priority": 1})
    assert error.what == "priority: unknown field"


def test_missing_truck_is_rejected() -> None:
    assert error_of({"stops": GOOD["stops"]}).what == "truck: required field is missing"


def test_pallet_type_with_slash_is_rejected_at_its_key() -> None:
    error = error_of(with_stops({"pallets": {"A/B": 1}}))
    assert error.what == "stops[0].pallets.A/B: pallet type must not contain '/'"


def test_pallet_types_differing_only_in_case_are_duplicates() -> None:
    assert "listed twice" in error_of(with_stops({"pallets": {"A": 1, "a": 1}})).what


def test_duplicate_json_key_is_rejected_instead_of_dropping_pallets() -> None:
    error = error_of('{"truck": "T", "stops": [{"pallets": {"A": 1, "A": 2}}]}')
    assert error.what == "duplicate key 'A' in one JSON object"


def test_invalid_json_names_line_and_column() -> None:
    error = error_of('{\n  "truck": "T",\n  "stops": [\n}')
    assert error.where == "order.json:4"
    assert error.what.startswith("not valid JSON (column 1)")


def test_top_level_array_is_rejected() -> None:
    assert error_of("[1, 2]").what == "(top level): must be an object"


def test_deeply_nested_json_is_rejected() -> None:
    assert "nested too deeply" in error_of("[" * 200_000).what


def test_undecodable_bytes_are_rejected() -> None:
    with pytest.raises(OrderError, match="not valid JSON"):
        parse_order_json(b'{"truck": "\xff"}', "order.json")


def test_too_many_pallets_in_total_is_rejected() -> None:
    error = error_of(with_stops(*[{"pallets": {"A": MAX_PALLETS // 2}}] * 3))
    assert error.what.startswith("stops: the order asks for")


def test_several_problems_report_the_first_and_how_many_more() -> None:
    error = error_of({"truck": 5, "stops": [{"pallets": {"A": 0}}]})
    assert error.what == "truck: must be a string (and 1 more problems)"
