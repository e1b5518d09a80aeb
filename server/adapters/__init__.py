"""Vehicle adapters: how the service talks to one kind of vehicle, chosen by name.

An adapter turns the core's outputs for its vehicles into that kind's messages, and the
messages into core events (through the service's `feed`). The GoTo line protocol over TCP is
`goto`, VDA 5050 over MQTT is `vda5050`; each adapter owns the vehicles that connected
through it. Everything shared by all
kinds (the core, docks, poses, the safety monitor, lost vehicles, halts) stays in the service.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

from server.adapters.goto import GoToLinks
from server.adapters.vda5050 import VdaVehicles
from server.core import commands as cmd
from server.releases import Foreign, HeldLane

if TYPE_CHECKING:
    from server.runtime import Service


class VehicleAdapter(Protocol):
    name: str

    async def start(self) -> None:
        """Open what the adapter talks through (a broker connection); the service's start."""
        ...

    async def stop(self) -> None: ...

    def owns(self, vehicle: str) -> bool:
        """The vehicle connected through this adapter (now or last time)."""
        ...

    def is_linked(self, vehicle: str) -> bool:
        """The vehicle is connected through this adapter right now."""
        ...

    @property
    def linked_count(self) -> int:
        """How many of its vehicles are connected."""
        ...

    @property
    def known(self) -> set[str]:
        """Every vehicle it has heard of, registered with the core or not."""
        ...

    @property
    def wall_contacts(self) -> int:
        """Wall contacts its vehicles report."""
        ...

    def execute(self, output: cmd.Output) -> None:
        """A core output about one of this adapter's vehicles (a grant, a lift, a notice)."""
        ...

    def observe_foreign(self, vehicle: str, happening: Foreign) -> None:
        """Another adapter's vehicle was granted a lane, cleared a node, entered a station or
        reported a pose: an adapter whose followers go by their leader's pose must see leaders
        of every kind (a GoTo vehicle behind a VDA 5050 one on a shared lane)."""
        ...

    def restored(self) -> None:
        """The core was restored from the store: rebuild what this adapter derives from it."""
        ...

    def check_silence(self, wall: float) -> None:
        """Housekeeping, a few times a second: declare silent vehicles lost."""
        ...

    def halt(self) -> None:
        """Stop every vehicle now."""
        ...

    def resume(self) -> None:
        """After a halt: release every vehicle's grant again."""
        ...

    def lanes_of(self, vehicle: str) -> list[HeldLane]:
        """The lanes the vehicle holds physically, tail first (for the views)."""
        ...

    def close(self, reason: str) -> None:
        """The service is shutting down."""
        ...


ADAPTERS: dict[str, Callable[[Service], VehicleAdapter]] = {
    "goto": GoToLinks,
    "vda5050": VdaVehicles,
}
"""Adapter name -> factory; `ServiceSettings.adapters` names the ones a service runs."""


def make_adapter(name: str, service: Service) -> VehicleAdapter:
    if name not in ADAPTERS:
        raise ValueError(f"unknown vehicle adapter {name!r}; known: {', '.join(sorted(ADAPTERS))}")
    return ADAPTERS[name](service)
