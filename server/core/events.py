"""What the supervisor core is told: events, each stamped with simulation time in seconds.

Shells translate the outside world into these: WAREHOUSim from its virtual vehicles, the live
service from protocol lines and HTTP requests. The core never asks; it is only told.
"""

from __future__ import annotations

from dataclasses import dataclass

from server.core.scheduling.fleet_state import Position
from warehouse.orders.missions import Mission


@dataclass(frozen=True)
class OrderAdded:
    time: float
    order_id: str
    groups: tuple[tuple[Mission, ...], ...]  # loading order: group 0 is loaded first
    delivered: frozenset[str] = frozenset()  # mission ids already delivered (after a restart)


@dataclass(frozen=True)
class OrderWithdrawn:
    """Withdraw what has not started; missions already assigned finish safely."""

    time: float
    order_id: str


@dataclass(frozen=True)
class VehicleRegistered:
    """A vehicle joins. `position` None means parked in its dock (the usual start);
    otherwise where it stands (a restarted supervisor learning it from the vehicle's pose),
    possibly with the mission it was doing, restored from the supervisor's database."""

    time: float
    vehicle: str
    dock: str
    position: Position | None = None
    mission: str | None = None  # a mission it had before a supervisor restart
    carrying: bool = False  # it holds that mission's pallet


@dataclass(frozen=True)
class InFront:
    """The vehicle is at the front of its lane, close to `node`, and asks to move on."""

    time: float
    vehicle: str
    node: str


@dataclass(frozen=True)
class Cleared:
    """The vehicle's body has left `node` and the lane behind it: both are free again."""

    time: float
    vehicle: str
    node: str


@dataclass(frozen=True)
class Arrived:
    """The vehicle stands at `station` (it was told to enter it)."""

    time: float
    vehicle: str
    station: str


@dataclass(frozen=True)
class Lifted:
    time: float
    vehicle: str


@dataclass(frozen=True)
class Dropped:
    time: float
    vehicle: str


@dataclass(frozen=True)
class VehicleLost:
    """Silent for too long. It still stands somewhere, so its lanes stay reserved."""

    time: float
    vehicle: str


@dataclass(frozen=True)
class VehicleBack:
    time: float
    vehicle: str


@dataclass(frozen=True)
class VehicleResumed:
    """A vehicle on a new connection whose reported pose fits what the core holds for it (the
    shell checked it). `load` is the pallet it reports on board (None: empty): the core settles
    a lift or drop that finished while nobody listened, and asks again for one still owed."""

    time: float
    vehicle: str
    load: str | None


@dataclass(frozen=True)
class VehicleMisplaced:
    """A vehicle's reported pose contradicts its claim (two vehicles facing each other on a
    lane, a follower ahead of its leader, a vehicle off its lanes). It keeps everything it
    holds and is granted nothing until it resumes where it should be."""

    time: float
    vehicle: str
    reason: str


@dataclass(frozen=True)
class Tick:
    """Time passed; lets timers (pallet respawn, lost-vehicle hand-over) fire."""

    time: float


Event = (
    OrderAdded
    | OrderWithdrawn
    | VehicleRegistered
    | InFront
    | Cleared
    | Arrived
    | Lifted
    | Dropped
    | VehicleLost
    | VehicleBack
    | VehicleResumed
    | VehicleMisplaced
    | Tick
)
