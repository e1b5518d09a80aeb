"""Turn plain data (a JSON document, a REST body) into a TruckOrder, or one readable OrderError.

pydantic reports every problem with a location tuple; the user needs the first one as a JSON
path and a sentence, e.g. "stops[1].pallets.A: count must be a positive integer".
"""

from __future__ import annotations

from pydantic import ValidationError
from pydantic_core import ErrorDetails

from warehouse.errors import OrderError
from warehouse.orders.model import TruckOrder
from warehouse.orders.source import json_path

_MESSAGES = {
    "missing": "required field is missing",
    "extra_forbidden": "unknown field",
    "string_type": "must be a string",
    "dict_type": "must be an object",
    "list_type": "must be a list",
    "model_type": "must be an object",
}


def describe(error: ErrorDetails) -> str:
    """One error as "path: what is wrong"; a bad dict key is reported at the key itself."""
    loc = tuple(error["loc"])
    if loc and loc[-1] == "[key]":
        loc = loc[:-1]
    what = _MESSAGES.get(error["type"], error["msg"])
    return f"{json_path(loc)}: {what}"


def order_from_data(data: object, source: str) -> TruckOrder:
    """Validate already-decoded data; `source` names the file or request in the error."""
    try:
        return TruckOrder.model_validate(data)
    except ValidationError as error:
        problems = error.errors(include_url=False)
        more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
        raise OrderError(source, describe(problems[0]) + more) from None
