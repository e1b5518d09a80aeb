"""An order request body -> a planned truck order, or an error that says where and what.

Syntax and schema problems are the client's document (400); a truck or pallet type the map
does not have is a well-formed order this warehouse cannot serve (422).
"""

from __future__ import annotations

from dataclasses import dataclass

from warehouse.errors import OrderError
from warehouse.model import Warehouse
from warehouse.orders import Mission, SourcedOrder, plan_missions, read_order_json, read_order_xml

XML_TYPES = frozenset({"application/xml", "text/xml"})
JSON_TYPES = frozenset({"application/json"})


class IntakeError(Exception):
    def __init__(self, status: int, error: OrderError) -> None:
        super().__init__(str(error))
        self.status = status
        self.error = error


@dataclass(frozen=True)
class PlannedOrder:
    id: str
    truck: str
    groups: tuple[tuple[Mission, ...], ...]


def body_format(content_type: str) -> str | None:
    """ "xml" or "json" for a request's Content-Type (parameters ignored), None otherwise."""
    media = content_type.split(";", 1)[0].strip().lower()
    if media in XML_TYPES or media.endswith("+xml"):
        return "xml"
    if media in JSON_TYPES or media.endswith("+json"):
        return "json"
    return None


def read_body(body: bytes, fmt: str, source: str) -> SourcedOrder:
    try:
        return read_order_xml(body, source) if fmt == "xml" else read_order_json(body, source)
    except OrderError as error:
        raise IntakeError(400, error) from None


def plan(sourced: SourcedOrder, order_id: str, warehouse: Warehouse) -> PlannedOrder:
    try:
        groups = plan_missions(sourced.order, order_id, warehouse, sourced.source)
    except OrderError as error:
        raise IntakeError(422, error) from None
    truck = groups[0][0].truck if groups and groups[0] else sourced.order.truck
    return PlannedOrder(order_id, truck, tuple(tuple(g) for g in groups))
