"""Read a truck order from JSON text (file or REST body) with the same checks as the XML reader.

Standard `json` with three guards: a duplicate key in one object is an error (not "last one
wins", which would silently drop pallets), nesting too deep to decode is reported as such, and
an integer too long to be any count is bounded before Python converts it (int() refuses more
than 4300 digits with a bare ValueError), so validation reports it at its JSON path.
"""

from __future__ import annotations

import json
from typing import Any

from warehouse.errors import OrderError
from warehouse.orders.model import MAX_BYTES, TruckOrder
from warehouse.orders.source import SourcedOrder, json_source
from warehouse.orders.validation import order_from_data

MAX_INTEGER_DIGITS = 20
"""An integer literal with more digits is read as +-10**20: beyond every bound the order model
checks (a count is at most MAX_PALLETS), so it is refused with the path and the model's words."""


def _integer(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INTEGER_DIGITS:
        return -(10**MAX_INTEGER_DIGITS) if text.startswith("-") else 10**MAX_INTEGER_DIGITS
    return int(text)


class _DuplicateKey(ValueError):
    pass


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise _DuplicateKey(key)
        result[key] = value
    return result


def _decode(data: bytes | str, source: str) -> object:
    if len(data) > MAX_BYTES:
        raise OrderError(source, f"the document has {len(data)} bytes, at most {MAX_BYTES}")
    try:
        return json.loads(data, object_pairs_hook=_no_duplicates, parse_int=_integer)
    except json.JSONDecodeError as error:
        where = f"{source}:{error.lineno}"
        raise OrderError(where, f"not valid JSON (column {error.colno}): {error.msg}") from None
    except _DuplicateKey as error:
        key = error.args[0]
        shown = repr(key[:40]) + ("..." if len(key) > 40 else "")
        raise OrderError(source, f"duplicate key {shown} in one JSON object") from None
    except UnicodeDecodeError as error:
        raise OrderError(source, f"not valid JSON text: {error.reason}") from None
    except RecursionError:
        raise OrderError(source, "not a truck order: JSON nested too deeply") from None


def read_order_json(data: bytes | str | dict[str, Any], source: str) -> SourcedOrder:
    """Parse an order and remember the JSON path of each part, for map checks later."""
    decoded = data if isinstance(data, dict) else _decode(data, source)
    order = order_from_data(decoded, source)
    return SourcedOrder(order, json_source(order, source))


def parse_order_json(data: bytes | str | dict[str, Any], source: str) -> TruckOrder:
    """Parse a JSON truck order (text or already-decoded); `source` names it in errors."""
    return read_order_json(data, source).order
