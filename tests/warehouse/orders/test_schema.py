"""orders/truck-order.xsd agrees with the reader (checked only where xmlschema is installed;
it is not a project dependency)."""

from __future__ import annotations

from typing import Any

import pytest

from warehouse.errors import OrderError
from warehouse.orders import TruckOrder, parse_order_xml

from .conftest import ORDERS

xmlschema = pytest.importorskip("xmlschema")

CASES = [
    '<truck-order truck="T" id="x"><stop><pallet type="A" count=" 2 "/></stop></truck-order>',
    '<truck-order truck="T"><stop><pallet type="A" count="0"/></stop></truck-order>',
    '<truck-order truck="T"><stop><pallet type="A" count="+2"/></stop></truck-order>',
    '<truck-order truck="T"><stop><pallet type="A/B"/></stop></truck-order>',
    '<truck-order truck=" T"><stop><pallet type="A"/></stop></truck-order>',
    '<truck-order truck="T"><stop/></truck-order>',
    '<truck-order truck="T"/>',
    '<truck-order truck="T"><stop><pallet type="A" n="1"/></stop></truck-order>',
]


@pytest.fixture(scope="module")
def schema() -> Any:
    return xmlschema.XMLSchema(str(ORDERS / "truck-order.xsd"))


@pytest.mark.parametrize("scenario", ["s1", "s2", "s3"])
def test_scenario_files_are_valid_against_the_schema(schema: Any, scenario: str) -> None:
    for path in sorted((ORDERS / scenario).glob("*.xml")):
        schema.validate(str(path))


@pytest.mark.parametrize("text", CASES)
def test_reader_accepts_exactly_what_the_schema_accepts(schema: Any, text: str) -> None:
    try:
        accepted = isinstance(parse_order_xml(text.encode(), "o.xml"), TruckOrder)
    except OrderError:
        accepted = False
    assert accepted == schema.is_valid(text)
