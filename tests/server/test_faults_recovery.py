"""Recovery under repeated faults: a supervisor killed again before the fleet came back."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from protocol import GoTo, Hello, Lift, Pose
from protocol.messages import Command
from server.runtime import Service


class _Link:
    def __init__(self) -> None:
        self.commands: list[tuple[int, Command]] = []

    def send(self, command: Command) -> int:
        self.commands.append((len(self.commands) + 1, command))
        return len(self.commands)

    def close(self, reason: str) -> None:
        pass


def _carry_a_pallet(service: Service) -> None:
    """agv-1 joins at its dock, takes a mission, drives to the loading station and lifts."""
    link, x, y, load = _Link(), *service.warehouse.nodes["Dock-1"].position, None
    service.admit(Hello("agv-1"))
    service.connected("agv-1", link)
    service.pose("agv-1", Pose(0.0, x, y, 0.0, None, None))
    t, done = 0.0, 0
    while load is None and done < len(link.commands):
        seq, command = link.commands[done]
        done += 1
        if isinstance(command, GoTo):
            x, y = command.waypoints[-1]
        elif isinstance(command, Lift):
            mission = service.core.vehicles["agv-1"].mission
            load = mission.pallet if mission is not None else None
        t += 0.1
        service.pose("agv-1", Pose(t, x, y, 0.0, None, load))
        service.done("agv-1", seq)
    assert service.core.vehicles["agv-1"].carrying == "B"  # stop 2 is loaded first


def test_a_supervisor_killed_again_while_it_waits_for_the_fleet_still_knows_the_fleet(
    db_path: Path, make_service: Callable[..., Service], order_xml: bytes
) -> None:
    first = make_service(db_path)
    first.add_order(order_xml, "xml", "test")
    _carry_a_pallet(first)
    first.store.close()  # killed: nothing more is written

    second = make_service(db_path)  # restored; no vehicle has come back yet
    assert second.core.recovering == {"agv-1"}
    second.store.close()  # killed again, before any vehicle reconnected

    third = make_service(db_path)
    assert set(third.core.vehicles) == {"agv-1"}
    assert third.core.vehicles["agv-1"].carrying == "B"
    assert third.core.recovering == {"agv-1"}
    third.store.close()
