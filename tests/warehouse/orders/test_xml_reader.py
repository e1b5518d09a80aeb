"""The XML reader: what it accepts, and that every bad document gets file, line and reason."""

from __future__ import annotations

import pytest

from warehouse.errors import OrderError
from warehouse.orders import MAX_BYTES, MAX_PALLETS, Stop, TruckOrder, parse_order_xml

ONE_STOP_C = '<stop><pallet type="C"/></stop>'
ONE_PALLET = '<truck-order truck="{truck}"><stop><pallet type="A"/></stop></truck-order>'


def doc(body: str, root: str = '<truck-order truck="Truck-1" id="o1">') -> bytes:
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{root}\n{body}\n</truck-order>\n'.encode()


def error_of(data: bytes) -> OrderError:
    with pytest.raises(OrderError) as caught:
        parse_order_xml(data, "order.xml")
    return caught.value


def test_order_with_stops_is_read_in_file_order() -> None:
    order = parse_order_xml(
        doc('<stop><pallet type="B" count="3"/><pallet type="A"/></stop>\n' + ONE_STOP_C),
        "order.xml",
    )
    assert order == TruckOrder(
        id="o1", truck="Truck-1", stops=[Stop(pallets={"B": 3, "A": 1}), Stop(pallets={"C": 1})]
    )
    assert list(order.stops[0].pallets) == ["B", "A"]


def test_order_id_is_optional() -> None:
    order = parse_order_xml(doc('<stop><pallet type="A"/></stop>', '<truck-order truck="T">'), "o")
    assert order.id is None


def test_xsi_attributes_and_comments_are_ignored() -> None:
    root = (
        '<truck-order xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
        'xsi:noNamespaceSchemaLocation="truck-order.xsd" truck="Truck-1">'
    )
    order = parse_order_xml(doc('<!-- hi --><stop><pallet type="A"/></stop>', root), "o")
    assert order.truck == "Truck-1"


def test_count_with_surrounding_blanks_is_accepted() -> None:
    order = parse_order_xml(doc('<stop><pallet type="A" count=" 2 "/></stop>'), "o")
    assert order.stops[0].pallets == {"A": 2}


def test_not_well_formed_xml_names_line_and_column() -> None:
    error = error_of(doc('<stop><pallet type="A"></stop>'))
    assert error.where == "order.xml:3"
    assert "not well-formed XML (column" in error.what
    assert "mismatched tag" in error.what


def test_empty_document_is_not_well_formed() -> None:
    assert "not well-formed" in error_of(b"").what


def test_wrong_root_element_is_rejected_with_line() -> None:
    error = error_of(b'<?xml version="1.0"?>\n<order truck="T"/>')
    assert error.where == "order.xml:2"
    assert error.what == "root element is <order>, expected <truck-order>"


def test_unknown_element_is_rejected_with_line() -> None:
    error = error_of(doc('<stop>\n<pallet type="A"/>\n<crate type="A"/></stop>'))
    assert error.where == "order.xml:5"
    assert "unknown element <crate> in <stop>, expected <pallet>" in error.what


def test_element_inside_pallet_is_rejected() -> None:
    error = error_of(doc('<stop><pallet type="A"><x/></pallet></stop>'))
    assert "unknown element <x> in <pallet>" in error.what


def test_namespaced_element_is_rejected() -> None:
    error = error_of(b'<t:truck-order xmlns:t="urn:x" truck="T"/>')
    assert "no namespace" in error.what


def test_unknown_attribute_is_rejected_with_line() -> None:
    error = error_of(doc('<stop>\n<pallet type="A" colour="red"/></stop>'))
    assert error.where == "order.xml:4"
    assert error.what == "unknown attribute 'colour' on <pallet>"


def test_missing_truck_attribute_is_rejected() -> None:
    error = error_of(doc('<stop><pallet type="A"/></stop>', "<truck-order>"))
    assert error.where == "order.xml:2"
    assert error.what == "<truck-order> needs a 'truck' attribute"


def test_missing_pallet_type_is_rejected() -> None:
    assert "needs a 'type' attribute" in error_of(doc('<stop><pallet count="2"/></stop>')).what


@pytest.mark.parametrize("count", ["0", "-1", "two", "1.5", "+3", "", "\u0663"])
def test_count_that_is_not_a_positive_integer_is_rejected_with_line(count: str) -> None:
    error = error_of(doc(f'<stop>\n<pallet type="A" count="{count}"/></stop>'))
    assert error.where == "order.xml:4"
    assert "count must be a positive integer" in error.what


def test_huge_count_is_rejected_without_converting_it() -> None:
    error = error_of(doc(f'<stop><pallet type="A" count="{"9" * 5000}"/></stop>'))
    assert f"count must be at most {MAX_PALLETS}" in error.what


def test_stop_with_no_pallets_is_rejected_at_the_stop() -> None:
    error = error_of(doc('<stop><pallet type="A"/></stop>\n<stop>\n</stop>'))
    assert error.where == "order.xml:4"
    assert error.what == "a stop needs at least one <pallet>"


def test_order_with_no_stops_is_rejected_at_the_root() -> None:
    error = error_of(doc(""))
    assert error.where == "order.xml:2"
    assert error.what == "an order needs at least one <stop>"


def test_pallet_type_listed_twice_in_one_stop_is_rejected() -> None:
    error = error_of(doc('<stop>\n<pallet type="A"/>\n<pallet type="a"/></stop>'))
    assert error.where == "order.xml:5"
    assert "listed twice" in error.what and "line 4" in error.what


def test_same_pallet_type_in_two_stops_is_fine() -> None:
    order = parse_order_xml(
        doc('<stop><pallet type="A"/></stop><stop><pallet type="A"/></stop>'), "o"
    )
    assert len(order.stops) == 2


def test_text_inside_elements_is_rejected() -> None:
    error = error_of(doc('<stop>A, B<pallet type="A"/></stop>'))
    assert "unexpected text 'A, B' in <stop>" in error.what


@pytest.mark.parametrize(
    ("root", "problem"),
    [
        ('<truck-order truck=" Truck-1">', "must not start or end with whitespace"),
        ('<truck-order truck="">', "must not be empty"),
        ('<truck-order truck="T" id="a/b">', "must not contain '/'"),
        ('<truck-order truck="T&#1;">', "not well-formed"),
    ],
)
def test_bad_names_are_rejected(root: str, problem: str) -> None:
    assert problem in error_of(doc('<stop><pallet type="A"/></stop>', root)).what


def test_pallet_type_with_slash_is_rejected() -> None:
    assert "must not contain '/'" in error_of(doc('<stop><pallet type="A/B"/></stop>')).what


def test_too_many_pallets_in_total_is_rejected_with_line() -> None:
    stops = "\n".join(
        f'<stop><pallet type="A" count="{MAX_PALLETS // 2}"/></stop>' for _ in range(3)
    )
    error = error_of(doc(stops))
    assert error.where == "order.xml:5"
    assert f"more than {MAX_PALLETS} pallets" in error.what


def test_document_over_the_size_limit_is_rejected_before_parsing() -> None:
    error = error_of(doc(" " * MAX_BYTES))
    assert error.where == "order.xml"
    assert "at most" in error.what


def test_utf16_document_is_read() -> None:
    text = '<?xml version="1.0" encoding="UTF-16"?>' + ONE_PALLET.format(truck="Trück")
    assert parse_order_xml(text.encode("utf-16"), "o").truck == "Trück"


@pytest.mark.parametrize("encoding", ["utf-7", "shift_jis", "foo", "rot13", "idna", "punycode"])
def test_unsupported_encoding_declaration_is_an_order_error(encoding: str) -> None:
    data = f'<?xml version="1.0" encoding="{encoding}"?>\n<truck-order truck="T\u00e9"/>'
    error = error_of(data.encode("latin-1"))
    assert error.where.startswith("order.xml")
    assert "encoding" in error.what


def test_single_byte_encoding_declaration_is_honoured() -> None:
    text = '<?xml version="1.0" encoding="cp1252"?>' + ONE_PALLET.format(truck="Tr\u00fcck")
    assert parse_order_xml(text.encode("cp1252"), "o").truck == "Tr\u00fcck"
