"""The mission book: which missions exist, which are active, which are delivered, in what order.

A truck's active group is its first stop group not yet delivered in full. Paper policy
(pipeline depth 0): only the active group's missions are offered, so the loading order holds by
itself. Pipelined loading also offers the groups up to `depth` behind it (`missions_at_lead`),
but a pallet may go onto the truck only when every earlier group is delivered (`may_drop`): the
drop order stays strict. The book still checks each delivery and counts violations, so a bug
elsewhere cannot hide.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from warehouse.orders.missions import Mission


@dataclass
class OrderProgress:
    order_id: str
    groups: tuple[tuple[Mission, ...], ...]
    delivered: list[str] = field(default_factory=list)  # mission ids in delivery order
    withdrawn: set[str] = field(default_factory=set)  # mission ids dropped before they started
    active: int = 0  # index of the active group

    @property
    def truck(self) -> str:
        return self.groups[0][0].truck

    @property
    def done(self) -> bool:
        return self.active >= len(self.groups)

    def advance_past_completed_groups(self) -> None:
        finished = set(self.delivered) | self.withdrawn
        while not self.done and all(m.id in finished for m in self.groups[self.active]):
            self.active += 1

    @property
    def total(self) -> int:
        return sum(len(g) for g in self.groups) - len(self.withdrawn)


@dataclass(frozen=True)
class DeliveryRecord:
    mission: str
    in_order: bool
    sequence: int
    order_done: bool


class MissionBook:
    def __init__(self) -> None:
        self.orders: dict[str, OrderProgress] = {}
        self._missions: dict[str, Mission] = {}
        self._group: dict[str, int] = {}  # mission id -> index of its group in its order

    def add(
        self, order_id: str, groups: tuple[tuple[Mission, ...], ...], delivered: frozenset[str]
    ) -> None:
        if order_id in self.orders:
            raise ValueError(f"order {order_id} exists already")
        groups = tuple(g for g in groups if g)
        progress = OrderProgress(order_id, groups)
        for index, group in enumerate(groups):
            for mission in group:
                self._missions[mission.id] = mission
                self._group[mission.id] = index
                if mission.id in delivered:
                    progress.delivered.append(mission.id)
        progress.advance_past_completed_groups()
        self.orders[order_id] = progress

    def mission(self, mission_id: str) -> Mission:
        return self._missions[mission_id]

    def missions_at_lead(self, lead: int) -> list[Mission]:
        """Missions of the group `lead` behind every order's active group (0: the active
        group) not yet delivered or withdrawn."""
        result: list[Mission] = []
        for progress in self.orders.values():
            index = progress.active + lead
            if index >= len(progress.groups):
                continue
            finished = set(progress.delivered) | progress.withdrawn
            result.extend(m for m in progress.groups[index] if m.id not in finished)
        return result

    def lead(self, mission_id: str) -> int:
        """How many groups the mission's group is behind its order's active group."""
        mission = self._missions[mission_id]
        return self._group[mission_id] - self.orders[mission.order_id].active

    def earlier_open(self, mission_id: str) -> set[str]:
        """Missions of the earlier groups of the mission's order not yet delivered."""
        progress = self.orders[self._missions[mission_id].order_id]
        finished = set(progress.delivered) | progress.withdrawn
        return {
            m.id
            for group in progress.groups[progress.active : self._group[mission_id]]
            for m in group
            if m.id not in finished
        }

    def may_drop(self, mission_id: str) -> bool:
        """The pallet may go onto the truck: every earlier group of its order is delivered."""
        return self.lead(mission_id) <= 0

    def withdraw(self, order_id: str, started: set[str]) -> list[str]:
        """Withdraw the order's missions that have not started; returns their ids."""
        progress = self.orders[order_id]
        dropped = [
            m.id
            for group in progress.groups
            for m in group
            if m.id not in started and m.id not in progress.delivered
        ]
        progress.withdrawn.update(dropped)
        progress.advance_past_completed_groups()
        return dropped

    def deliver(self, mission_id: str) -> DeliveryRecord:
        mission = self._missions[mission_id]
        progress = self.orders[mission.order_id]
        in_order = not progress.done and self._group[mission_id] == progress.active
        progress.delivered.append(mission_id)
        progress.advance_past_completed_groups()
        return DeliveryRecord(
            mission=mission_id,
            in_order=in_order,
            sequence=len(progress.delivered),
            order_done=progress.done,
        )

    @property
    def pallets_ordered(self) -> int:
        return sum(p.total for p in self.orders.values())

    @property
    def pallets_delivered(self) -> int:
        return sum(len(p.delivered) for p in self.orders.values())

    @property
    def all_done(self) -> bool:
        return all(p.done for p in self.orders.values())
