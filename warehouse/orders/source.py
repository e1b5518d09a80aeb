"""Where each part of an order came from, so an error found later (against a map) can still
point at the file and line, or the JSON path, the user has to fix."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field

from warehouse.errors import OrderError
from warehouse.orders.model import TruckOrder


@dataclass(frozen=True)
class Place:
    """`where` is the error's location ("file:line" or "file"); `context` prefixes its text
    (a JSON path such as "stops[1].pallets.A", or "stop 2")."""

    where: str
    context: str = ""

    def error(self, what: str) -> OrderError:
        return OrderError(self.where, f"{self.context}: {what}" if self.context else what)


@dataclass(frozen=True)
class OrderSource:
    """Places of the truck name and of each (0-based stop index, pallet type) of one order."""

    truck: Place
    pallets: Mapping[tuple[int, str], Place] = field(default_factory=dict)

    def pallet(self, stop_index: int, pallet: str) -> Place:
        fallback = Place(self.truck.where, f"stop {stop_index + 1}")
        return self.pallets.get((stop_index, pallet), fallback)


@dataclass(frozen=True)
class SourcedOrder:
    """An order together with where it was read from."""

    order: TruckOrder
    source: OrderSource


_KEY_SHOWN = 40
"""Longest key shown in a path; a longer one is cut, so an error stays one short line."""


def json_path(loc: tuple[int | str, ...]) -> str:
    """A pydantic error location as a JSON path: ("stops", 1, "pallets", "A") -> stops[1].pallets.A
    (indices are 0-based, as in JSON). A key that is long or holds spaces, dots, brackets,
    quotes or unprintable characters is shown quoted and escaped: stops[0].pallets["A\\n"]."""
    path = ""
    for part in loc:
        if isinstance(part, int):
            path += f"[{part}]"
        elif _plain(part):
            path += f".{part}" if path else part
        else:
            cut = "..." if len(part) > _KEY_SHOWN else ""
            path += f"[{json.dumps(part[:_KEY_SHOWN])}{cut}]"
    return path or "(top level)"


def _plain(key: str) -> bool:
    return 0 < len(key) <= _KEY_SHOWN and key.isprintable() and not any(c in key for c in ' .[]"')


def json_source(order: TruckOrder, source: str) -> OrderSource:
    """Places for an order read from JSON: the file plus the JSON path of each part."""
    pallets = {
        (i, pallet): Place(source, json_path(("stops", i, "pallets", pallet)))
        for i, stop in enumerate(order.stops)
        for pallet in stop.pallets
    }
    return OrderSource(truck=Place(source, "truck"), pallets=pallets)
