"""Properties: any order survives XML, and no input makes a reader fail with anything but
OrderError."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from warehouse.errors import OrderError
from warehouse.orders import Stop, TruckOrder, order_to_xml, parse_order_json, parse_order_xml
from warehouse.orders.model import name_problem

_chars = st.characters(blacklist_categories=("Cc", "Cs"))


def names(*, allow_slash: bool) -> st.SearchStrategy[str]:
    return st.text(_chars, min_size=1, max_size=12).filter(
        lambda s: name_problem(s, allow_slash=allow_slash) is None
    )


pallets = st.dictionaries(names(allow_slash=False), st.integers(1, 50), min_size=1, max_size=4)
stops = pallets.filter(lambda p: len({k.casefold() for k in p}) == len(p)).map(
    lambda p: Stop(pallets=p)
)
orders = st.builds(
    TruckOrder,
    id=st.none() | names(allow_slash=False),
    truck=names(allow_slash=True),
    stops=st.lists(stops, min_size=1, max_size=4),
)

VALID = order_to_xml(TruckOrder(truck="Truck-1", stops=[Stop(pallets={"A": 2, "B": 1})]))


@given(orders)
def test_any_order_written_as_xml_reads_back_equal(order: TruckOrder) -> None:
    back = parse_order_xml(order_to_xml(order), "o.xml")
    assert back == order
    assert [list(s.pallets) for s in back.stops] == [list(s.pallets) for s in order.stops]


@given(orders)
def test_any_order_written_as_json_reads_back_equal(order: TruckOrder) -> None:
    assert parse_order_json(order.model_dump_json(), "o.json") == order


def _mutations() -> st.SearchStrategy[bytes]:
    def mutate(data: bytes, at: int, junk: bytes) -> bytes:
        cut = at % (len(data) + 1)
        return data[:cut] + junk + data[cut + len(junk) :]

    return st.builds(mutate, st.just(VALID), st.integers(0, len(VALID)), st.binary(max_size=8))


def _declarations() -> st.SearchStrategy[bytes]:
    """Documents declaring arbitrary encodings: Python codecs must not leak their errors."""
    names = st.text("abcdefghijklmnopqrstuvwxyz0123456789-_", min_size=1, max_size=16)
    return st.builds(
        lambda name, body: f'<?xml version="1.0" encoding="{name}"?>'.encode() + body,
        names | st.sampled_from(["utf-7", "idna", "punycode", "hex", "cp1252", "utf-32"]),
        st.just(VALID.split(b"?>", 1)[1]) | st.binary(max_size=40),
    )


@settings(max_examples=300)
@given(st.binary(max_size=300) | _mutations() | _declarations())
def test_random_bytes_never_raise_anything_but_order_error(data: bytes) -> None:
    try:
        parse_order_xml(data, "fuzz.xml")
    except OrderError as error:
        assert error.where.startswith("fuzz.xml")


@settings(max_examples=300)
@given(st.binary(max_size=300) | st.text(max_size=100))
def test_random_json_never_raises_anything_but_order_error(data: bytes | str) -> None:
    try:
        parse_order_json(data, "fuzz.json")
    except OrderError as error:
        assert error.where.startswith("fuzz.json")
