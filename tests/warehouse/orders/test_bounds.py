"""Numbers and keys no order could mean: bounded before Python converts them, and reported at
their JSON path or file:line in one short line, never as a traceback or a 500."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from loadmaster.cli import main
from warehouse.errors import OrderError
from warehouse.orders import MAX_PALLETS, parse_order_json, parse_order_xml

from .conftest import REPO

HUGE = "1" * 5000  # int() refuses more than 4300 digits


def json_order(count: str, truck: str = '"Truck-1"') -> str:
    """An order's JSON text with `count` and `truck` spliced in as they are (not encoded)."""
    return '{"truck": TRUCK, "stops": [{"pallets": {"A": COUNT}}]}'.replace("TRUCK", truck).replace(
        "COUNT", count
    )


def json_error(text: str) -> OrderError:
    with pytest.raises(OrderError) as caught:
        parse_order_json(text, "o.json")
    return caught.value


def xml_error(text: str) -> OrderError:
    with pytest.raises(OrderError) as caught:
        parse_order_xml(text.encode(), "o.xml")
    return caught.value


def xml_order(*stops: str) -> str:
    body = "".join(f"\n<stop>{pallets}</stop>" for pallets in stops)
    return f'<truck-order truck="Truck-1">{body}\n</truck-order>'


@pytest.mark.parametrize(
    ("count", "what"),
    [
        (HUGE, f"count must be at most {MAX_PALLETS}"),
        ("-" + HUGE, "count must be a positive integer"),
        ("1" + "0" * 20, f"count must be at most {MAX_PALLETS}"),
    ],
)
def test_json_count_with_thousands_of_digits_names_its_path(count: str, what: str) -> None:
    error = json_error(json_order(count))
    assert (error.where, error.what) == ("o.json", f"stops[0].pallets.A: {what}")


def test_json_huge_integer_where_a_name_belongs_is_not_a_string() -> None:
    error = json_error(json_order("1", truck=HUGE))
    assert error.what == "truck: must be a string"


def test_xml_count_with_thousands_of_digits_is_cut_in_the_message() -> None:
    error = xml_error(xml_order(f'<pallet type="A" count="{HUGE}"/>'))
    assert error.where == "o.xml:2"
    assert error.what == f"count '{'1' * 20}'...: count must be at most {MAX_PALLETS}"


def test_xml_count_with_thousands_of_leading_zeros_is_its_value() -> None:
    order = parse_order_xml(xml_order(f'<pallet type="A" count="{"0" * 5000}7"/>').encode(), "o")
    assert order.stops[0].pallets == {"A": 7}


def test_stops_are_bounded_by_the_pallets_each_needs() -> None:
    stops = [{"pallets": {"A": 1}}] * (MAX_PALLETS + 1)
    error = json_error(json.dumps({"truck": "Truck-1", "stops": stops}))
    assert error.what == f"stops: the order asks for {MAX_PALLETS + 1} pallets, at most 10000"
    error = xml_error(xml_order(*['<pallet type="A"/>'] * (MAX_PALLETS + 1)))
    assert error.where == f"o.xml:{MAX_PALLETS + 2}"
    assert error.what == f"the order asks for more than {MAX_PALLETS} pallets"


@pytest.mark.parametrize(
    ("key", "shown"),
    [
        ("A\nB", r'["A\nB"]'),
        ("A" * 200, '["' + "A" * 40 + '"...]'),
        ("", '[""]'),
        ("A.B ", '["A.B "]'),
    ],
)
def test_odd_json_keys_are_quoted_and_cut_in_the_path(key: str, shown: str) -> None:
    data = {"truck": "Truck-1", "stops": [{"pallets": {key: 1}}]}
    error = json_error(json.dumps(data))
    assert error.what.startswith(f"stops[0].pallets{shown}: pallet type ")
    assert "\n" not in str(error)


def test_loadmaster_orders_exits_2_with_one_line_for_a_huge_count(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "huge.json"
    path.write_text(json_order(HUGE))
    vmac = REPO / "maps" / "vmac2011.mif"
    assert main(["orders", str(path), "--map", str(vmac)]) == 2
    err = capsys.readouterr().err
    assert err == f"loadmaster orders: {path}: stops[0].pallets.A: count must be at most 10000\n"
