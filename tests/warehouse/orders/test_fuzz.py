"""Damaged truck orders (orders/s1..s3 as XML and as JSON, orders/examples: bytes flipped,
numbers and strings replaced, lines cut or repeated, JSON values swapped for huge integers,
deep nesting or the wrong type) give an order or an OrderError, also once planned on a map."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from bench.mutations import mutate, mutate_json_tree
from warehouse.errors import OrderError
from warehouse.orders import parse_order_xml, plan_missions, read_order_json, read_order_xml

from .conftest import ORDERS, star_warehouse

XML = [path.read_bytes() for path in sorted(ORDERS.glob("s[123]/*.xml"))]
JSON = [parse_order_xml(data, "o.xml").model_dump_json(indent=1).encode() for data in XML]
JSON += [path.read_bytes() for path in sorted((ORDERS / "examples").glob("*.json"))]
WAREHOUSE = star_warehouse()
FEW = settings(max_examples=150, deadline=None)


@FEW
@given(st.randoms(use_true_random=False), st.sampled_from(XML))
def test_damaged_xml_order_reads_and_plans_or_gives_an_order_error(
    rng: random.Random, data: bytes
) -> None:
    try:
        sourced = read_order_xml(mutate(rng, data).data, "o.xml")
        plan_missions(sourced.order, "o", WAREHOUSE, sourced.source)
    except OrderError as error:
        assert error.where.startswith("o.xml")
        assert str(error).isprintable()


@FEW
@given(st.randoms(use_true_random=False), st.sampled_from(JSON), st.booleans())
def test_damaged_json_order_reads_and_plans_or_gives_an_order_error(
    rng: random.Random, data: bytes, as_tree: bool
) -> None:
    mutant = mutate_json_tree(rng, data) if as_tree else mutate(rng, data)
    try:
        sourced = read_order_json(mutant.data, "o.json")
        plan_missions(sourced.order, "o", WAREHOUSE, sourced.source)
    except OrderError as error:
        assert error.where.startswith("o.json")
        assert str(error).isprintable()
