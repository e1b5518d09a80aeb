"""Recovery under repeated faults: a supervisor killed again before the fleet came back."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from protocol import GoTo, Hello, Lift, Pose
from protocol.messages import Command
from server.core.motion.marks import MarkKind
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
    service.goto.admit(Hello("agv-1"))
    service.goto.connected("agv-1", link)
    service.goto.pose("agv-1", Pose(0.0, x, y, 0.0, None, None))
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
        service.goto.pose("agv-1", Pose(t, x, y, 0.0, None, load))
        service.goto.done("agv-1", seq)
    assert service.core.vehicles["agv-1"].carrying == "B"  # stop 2 is loaded first


def test_a_supervisor_killed_again_while_it_waits_for_the_fleet_still_knows_the_fleet(
    db_path: Path, make_service: Callable[..., Service], order_xml: bytes
) -> None:
    first = make_service(db_path)
    first.desk.add(order_xml, "xml", "test")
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


def _drive_past_an_approach_point(service: Service, link: _Link) -> tuple[float, float]:
    """Play agv-1 from its dock until it is sent the leg whose DONE says it is in front of a
    node; instead of finishing it, stop 2 cm short of the stop point and return that pose."""
    x, y = service.warehouse.nodes["Dock-1"].position
    t, played = 0.0, 0
    while played < len(link.commands):
        seq, command = link.commands[played]
        played += 1
        leg = service.goto.states["agv-1"].by_seq.get(seq)
        track = service.goto.releases.tracks.get("agv-1")
        marks = getattr(leg, "marks", [])
        if any(kind is MarkKind.IN_FRONT for kind, _ in marks) and track is not None:
            geometry = track.geometry
            if geometry.stop_s - geometry.approach_s > 0.1:
                return geometry.point_at(geometry.stop_s - 0.02)
        if isinstance(command, GoTo):
            x, y = command.waypoints[-1]
        load = None
        if isinstance(command, Lift):
            mission = service.core.vehicles["agv-1"].mission
            load = mission.pallet if mission is not None else None
        t += 0.1
        service.goto.pose("agv-1", Pose(t, x, y, 0.0, None, load))
        service.goto.done("agv-1", seq)
    raise AssertionError("agv-1 was never sent onto a lane with room past its approach point")


def test_a_resumed_vehicle_finishes_its_lane_before_it_is_sent_onto_the_next(
    db_path: Path, make_service: Callable[..., Service], order_xml: bytes
) -> None:
    first = make_service(db_path)
    first.desk.add(order_xml, "xml", "test")
    link = _Link()
    first.goto.admit(Hello("agv-1"))
    first.goto.connected("agv-1", link)
    x, y = first.warehouse.nodes["Dock-1"].position
    first.goto.pose("agv-1", Pose(0.0, x, y, 0.0, None, None))
    sx, sy = _drive_past_an_approach_point(first, link)
    first.store.close()  # killed before the vehicle's report that it is in front of the node

    second = make_service(db_path)
    again = _Link()
    second.goto.admit(Hello("agv-1"))
    second.goto.connected("agv-1", again)
    second.goto.pose("agv-1", Pose(0.0, sx, sy, 0.0, None, None))
    gotos = [c for _, c in again.commands if isinstance(c, GoTo)]
    assert len(gotos) >= 2  # the 2 cm left of its lane, then the next lane it is granted
    ex, ey = gotos[0].waypoints[-1]
    assert ((ex - sx) ** 2 + (ey - sy) ** 2) ** 0.5 < 0.05
    later = [p for goto in gotos[1:] for p in goto.waypoints]
    assert all(((px - sx) ** 2 + (py - sy) ** 2) ** 0.5 > 0.05 for px, py in later)
    second.store.close()
