"""A supervisor killed mid-run and started again on the same database finishes the order:
every pallet delivered once, in loading order, the vehicle registered where it stands."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from protocol import GoTo, Hello, Lift, Pose
from protocol.messages import Command
from server.runtime import Service


class MemoryLink:
    """An in-memory vehicle link: commands queue up and the test plays the vehicle."""

    def __init__(self) -> None:
        self.commands: list[tuple[int, Command]] = []
        self._seq = 0

    def send(self, command: Command) -> int:
        self._seq += 1
        self.commands.append((self._seq, command))
        return self._seq

    def close(self, reason: str) -> None:
        self.commands.clear()


class Vehicle:
    def __init__(self, service: Service, pose: tuple[float, float], load: str | None) -> None:
        self.service, self.link = service, MemoryLink()
        self.x, self.y, self.load, self.t = pose[0], pose[1], load, 0.0
        service.goto.admit(Hello("agv-1"))
        service.goto.connected("agv-1", self.link)
        self.report()

    def report(self) -> None:
        self.t += 0.1
        self.service.goto.pose("agv-1", Pose(self.t, self.x, self.y, 0.0, None, self.load))

    def step(self) -> bool:
        if not self.link.commands:
            return False
        seq, command = self.link.commands.pop(0)
        if isinstance(command, GoTo):
            self.x, self.y = command.waypoints[-1]
        elif isinstance(command, Lift):
            mission = self.service.core.vehicles["agv-1"].mission
            self.load = mission.pallet if mission is not None else None
        else:
            self.load = None
        self.report()
        self.service.goto.done("agv-1", seq)
        return True


async def test_restarted_supervisor_finishes_the_order_once_and_in_order(
    db_path: Path, make_service: Callable[..., Service], order_xml: bytes
) -> None:
    first = make_service(db_path)
    dock = first.warehouse.nodes["Dock-1"]
    vehicle = Vehicle(first, dock.position, None)
    first.desk.add(order_xml, "xml", "test")
    moves_while_carrying_a = 0
    while moves_while_carrying_a < 2 and vehicle.step():
        if vehicle.load == "A":
            moves_while_carrying_a += 1
    assert first.core.book.pallets_delivered == 1 and vehicle.load == "A"
    await first.stop()

    second = make_service(db_path)
    assert second.core.book.orders["T1"].delivered == ["T1/s2/B/1"]
    again = Vehicle(second, (vehicle.x, vehicle.y), vehicle.load)
    record = second.core.vehicles["agv-1"]
    assert record.mission is not None and record.mission.id == "T1/s1/A/1"
    assert record.carrying == "A"
    for _ in range(200):
        if not again.step():
            break
    assert second.core.book.orders["T1"].delivered == ["T1/s2/B/1", "T1/s1/A/1"]
    assert second.core.metrics.order_violations == 0
    assert str(record.phase) == "parked"
    await second.stop()
