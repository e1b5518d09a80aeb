"""Which vehicle parks in which dock: every vehicle owns one, and nobody else ever enters it.

A claim is held in memory from admission and written to the store only once the vehicle joins
the fleet, so a connection that never becomes a vehicle (a bogus HELLO) holds no dock once it
is gone; an operator frees a stored claim with `release`.
"""

from __future__ import annotations

import math

from server.store import Store
from warehouse.model import NodeKind, Warehouse


class DockRefused(ValueError):
    """A dock cannot be given; the message says why."""


class DockRegistry:
    def __init__(self, warehouse: Warehouse, store: Store) -> None:
        self._warehouse, self._store = warehouse, store
        self.owners: dict[str, str] = store.docks()  # vehicle -> dock

    def claim(self, vehicle: str, wanted: str | None = None) -> str:
        """The vehicle's dock: the one it owns, else the one it asks for, else the first free."""
        dock = self.owners.get(vehicle) or wanted or self._first_free(vehicle)
        if wanted is not None and wanted != dock:
            raise DockRefused(f"{vehicle} parks in {dock}, not {wanted}")
        node = self._warehouse.nodes.get(dock)
        if node is None or node.kind != NodeKind.DOCK:
            raise DockRefused(f"{dock} is not a dock on this map")
        owner = next((v for v, d in self.owners.items() if d == dock and v != vehicle), None)
        if owner is not None:
            raise DockRefused(f"dock {dock} belongs to {owner}")
        self.owners[vehicle] = dock
        return dock

    def nearest_free(self, vehicle: str, x: float, y: float) -> str:
        """For a vehicle that says where it stands rather than which dock it wants."""
        if vehicle in self.owners:
            return self.owners[vehicle]
        taken = set(self.owners.values())
        free = [n for n in self._warehouse.docks if n.id not in taken]
        if not free:
            raise DockRefused(f"no free dock for {vehicle}")
        nearest = min(free, key=lambda n: math.hypot(n.x - x, n.y - y))
        return self.claim(vehicle, nearest.id)

    def keep(self, vehicle: str) -> None:
        """The vehicle joined the fleet: its claim outlives a restart."""
        self._store.set_dock(vehicle, self.owners[vehicle])

    def release(self, vehicle: str) -> str:
        """Forget the vehicle's claim; KeyError if it has none."""
        dock = self.owners.pop(vehicle)
        self._store.release_dock(vehicle)
        return dock

    def _first_free(self, vehicle: str) -> str:
        taken = set(self.owners.values())
        for node in self._warehouse.docks:
            if node.id not in taken:
                return node.id
        raise DockRefused(f"no free dock for {vehicle}")
