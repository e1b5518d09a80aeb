"""What the supervisor core answers: commands for vehicles and notices for logs and views.

`Proceed` is the scheduler's grant. Its `kind` says which manoeuvre it releases:
- "depart": leave station `via` along `lane` and stop in front of `to`;
- "cross": cross intersection `via` onto `lane` and stop in front of `to`;
- "enter": drive from the front of the access lane into station `to` (`via` == `to`).
A vehicle never drives further than its last Proceed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal


@dataclass(frozen=True)
class Proceed:
    vehicle: str
    kind: Literal["depart", "cross", "enter"]
    via: str
    lane: str | None
    to: str
    # why the scheduler granted it (e.g. which vehicle's advance makes the state safe): a
    # record for logs, not part of what the vehicle is told
    reason: str = field(default="granted", compare=False)


@dataclass(frozen=True)
class Lift:
    vehicle: str
    station: str


@dataclass(frozen=True)
class Drop:
    vehicle: str
    station: str


@dataclass(frozen=True)
class Hold:
    """Notice: the vehicle's next move is denied for `reason` (it waits where it is)."""

    vehicle: str
    node: str
    reason: str


@dataclass(frozen=True)
class MissionAssigned:
    vehicle: str
    mission: str
    route: tuple[str, ...]


@dataclass(frozen=True)
class Rerouted:
    vehicle: str
    route: tuple[str, ...]


@dataclass(frozen=True)
class Delivered:
    vehicle: str
    mission: str
    order_id: str
    truck: str
    pallet: str
    stop: int
    sequence: int  # 1-based position of this pallet in the truck's loading sequence
    in_order: bool


@dataclass(frozen=True)
class WaitingToDrop:
    """Notice: the vehicle carries `mission`'s pallet, but an earlier stop group of its truck
    is still out; it waits (at its loading station, else in its dock) until `DropReleased`."""

    vehicle: str
    mission: str


@dataclass(frozen=True)
class DropReleased:
    """Notice: the earlier groups are in (or the last is being dropped); the vehicle now
    heads for the truck with `mission`'s pallet."""

    vehicle: str
    mission: str


@dataclass(frozen=True)
class OrderCompleted:
    order_id: str


@dataclass(frozen=True)
class Parked:
    vehicle: str
    dock: str


Command = Proceed | Lift | Drop
Notice = (
    Hold
    | MissionAssigned
    | Rerouted
    | Delivered
    | WaitingToDrop
    | DropReleased
    | OrderCompleted
    | Parked
)
Output = Command | Notice
