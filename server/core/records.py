"""Core events and outputs as JSON-ready dicts, for the --log file and the event stream.

Shapes match WAREHOUSim's log: {"t": ..., "event": name, ...fields} and
{"t": ..., "output": name, ...fields}, so one reader (replay, report, web page) serves both.
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass
from typing import Any

from warehouse.orders.missions import Mission


def fields_of(obj: object) -> dict[str, Any]:
    """The dataclass's fields without `time`, with tuples, sets and positions made JSON-ready."""
    data: dict[str, Any] = {}
    for item in fields(obj):  # type: ignore[arg-type]
        if item.name == "time":
            continue
        data[item.name] = _plain(getattr(obj, item.name))
    return data


def _plain(value: object) -> Any:
    """JSON-ready: a mission by its id (an order's groups become lists of ids), tuples as
    lists, sets sorted, positions as {"OnLane": {...}}."""
    if isinstance(value, Mission):
        return value.id
    if isinstance(value, frozenset):
        return sorted(value)
    if isinstance(value, tuple):
        return [_plain(item) for item in value]
    if is_dataclass(value) and not isinstance(value, type):
        return {type(value).__name__: vars(value)}
    return value


def event_record(t: float, event: object) -> dict[str, Any]:
    return {"t": round(t, 3), "event": type(event).__name__, **fields_of(event)}


def output_record(t: float, output: object) -> dict[str, Any]:
    return {"t": round(t, 3), "output": type(output).__name__, **fields_of(output)}
