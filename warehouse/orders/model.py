"""A truck order as data: the truck and its stops in delivery order, each stop's pallet counts.

This is the one shape every reader (XML file, JSON file, REST body) produces, so the checks that
do not need a map live here and apply to all of them. JSON spells it
`{"id": "S2-T2", "truck": "Truck-2", "stops": [{"pallets": {"A": 1, "B": 1}}, ...]}`;
`id` is optional (the caller then chooses one). Pallet types keep their file order.
"""

from __future__ import annotations

import unicodedata
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field
from pydantic_core import PydanticCustomError

MAX_PALLETS = 10_000
"""Most pallets one order may ask for; a bigger file is a mistake or an attack."""

MAX_BYTES = 1 << 20
"""Largest order document accepted (1 MiB): far above any real order, small enough to parse."""

MAX_NAME_CHARS = 128


def name_problem(value: str, *, allow_slash: bool) -> str | None:
    """Why `value` cannot be a truck, order id or pallet type name, or None if it can.

    Names must survive a round trip through XML and a log line: no control characters, no
    surrogates or non-characters, no surrounding whitespace. Order ids and pallet types become
    parts of mission ids joined by "/", so they may not contain one.
    """
    if not value:
        return "must not be empty"
    if len(value) > MAX_NAME_CHARS:
        return f"must be at most {MAX_NAME_CHARS} characters"
    if value != value.strip():
        return "must not start or end with whitespace"
    if not allow_slash and "/" in value:
        return "must not contain '/'"
    for char in value:
        if unicodedata.category(char) in ("Cc", "Cs") or char in "\ufffe\uffff":
            return f"must not contain the character U+{ord(char):04X}"
    return None


def count_problem(value: object) -> str | None:
    """Why `value` cannot be a pallet count, or None if it can (bools are not counts)."""
    if type(value) is not int or value < 1:
        return "count must be a positive integer"
    if value > MAX_PALLETS:
        return f"count must be at most {MAX_PALLETS}"
    return None


def _name_checker(kind: str, *, allow_slash: bool) -> Any:
    def check(value: str) -> str:
        problem = name_problem(value, allow_slash=allow_slash)
        if problem is not None:
            raise PydanticCustomError("order_name", f"{kind} {problem}")
        return value

    return check


def _check_count(value: object) -> object:
    problem = count_problem(value)
    if problem is not None:
        raise PydanticCustomError("pallet_count", problem)
    return value


def _check_pallets(pallets: dict[str, int]) -> dict[str, int]:
    if not pallets:
        raise PydanticCustomError("empty_stop", "a stop needs at least one pallet")
    seen: dict[str, str] = {}
    for pallet in pallets:
        key = pallet.casefold()
        if key in seen:
            raise PydanticCustomError(
                "duplicate_pallet",
                f"pallet type {pallet!r} is listed twice in one stop (also as {seen[key]!r})",
            )
        seen[key] = pallet
    return pallets


def _check_stops(stops: list[Stop]) -> list[Stop]:
    if not stops:
        raise PydanticCustomError("no_stops", "an order needs at least one stop")
    total = sum(stop.pallet_count for stop in stops)
    if total > MAX_PALLETS:
        raise PydanticCustomError(
            "too_many_pallets", f"the order asks for {total} pallets, at most {MAX_PALLETS}"
        )
    return stops


PalletType = Annotated[str, AfterValidator(_name_checker("pallet type", allow_slash=False))]
PalletCount = Annotated[int, Field(ge=1, le=MAX_PALLETS), BeforeValidator(_check_count)]
TruckName = Annotated[str, AfterValidator(_name_checker("truck name", allow_slash=True))]
OrderId = Annotated[str, AfterValidator(_name_checker("order id", allow_slash=False))]


class Stop(BaseModel):
    """One delivery stop: pallet type -> how many. Within a stop pallets load in any order."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    pallets: Annotated[
        dict[PalletType, PalletCount],
        AfterValidator(_check_pallets),
        Field(json_schema_extra={"minProperties": 1}),
    ]

    @property
    def pallet_count(self) -> int:
        return sum(self.pallets.values())


class TruckOrder(BaseModel):
    """The pallets one truck takes, stops in delivery order (stop 1 is delivered first, so it
    is loaded last). `truck` names an unloading station; matching it is the map's business."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: OrderId | None = None
    truck: TruckName
    stops: Annotated[
        list[Stop], AfterValidator(_check_stops), Field(json_schema_extra={"minItems": 1})
    ]

    @property
    def pallet_count(self) -> int:
        return sum(stop.pallet_count for stop in self.stops)
