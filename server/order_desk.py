"""The order desk: truck orders in from REST (or the store after a restart), stored, then told
to the core. An order is on disk before the core hears of it, so an accepted order survives a
crash; a body that cannot be read is refused with an `IntakeError` and nothing is stored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from server.core import events as ev
from server.intake import PlannedOrder, plan, read_body
from server.store import Store
from warehouse.model import Warehouse


@dataclass
class OrderInfo:
    id: str
    truck: str
    fmt: str
    added_s: float


class OrderDesk:
    def __init__(
        self,
        warehouse: Warehouse,
        store: Store,
        feed: Callable[[ev.Event], None],
        now: Callable[[], float],
    ) -> None:
        self._warehouse, self._store, self._feed, self._now = warehouse, store, feed, now
        self.orders: dict[str, OrderInfo] = {}

    def add(self, body: bytes, fmt: str, source: str) -> PlannedOrder:
        """Parse, plan, store, then tell the core. Raises IntakeError or KeyError (duplicate)."""
        sourced = read_body(body, fmt, source)
        order_id = sourced.order.id or self._new_order_id()
        if order_id in self.orders or self._store.has_order(order_id):
            raise KeyError(order_id)
        planned = plan(sourced, order_id, self._warehouse)
        now = self._now()
        self._store.add_order(order_id, fmt, body, now)
        self._accept(planned, fmt, now, frozenset())
        return planned

    def withdraw(self, order_id: str) -> None:
        self._store.withdraw_order(order_id)
        self._feed(ev.OrderWithdrawn(self._now(), order_id))

    def restore(self) -> list[str]:
        """Tell the core every stored order again (deliveries counted); returns the withdrawn
        ones, to withdraw once the vehicles holding their missions are back in the core."""
        delivered = frozenset(self._store.delivered())
        withdrawn = []
        for stored in self._store.orders():
            sourced = read_body(stored.body, stored.format, f"stored order {stored.id}")
            planned = plan(sourced, stored.id, self._warehouse)
            self._accept(planned, stored.format, self._now(), delivered)
            if stored.withdrawn:
                withdrawn.append(stored.id)
        return withdrawn

    def _new_order_id(self) -> str:
        n = len(self.orders) + 1
        while f"order-{n}" in self.orders or self._store.has_order(f"order-{n}"):
            n += 1
        return f"order-{n}"

    def _accept(
        self, planned: PlannedOrder, fmt: str, now: float, delivered: frozenset[str]
    ) -> None:
        self.orders[planned.id] = OrderInfo(planned.id, planned.truck, fmt, now)
        self._feed(ev.OrderAdded(now, planned.id, planned.groups, delivered))
