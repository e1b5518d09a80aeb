"""The GoTo adapter: vehicles that speak the GoTo line protocol (server/fleet.py is its TCP).

A grant becomes GOTO legs (`server.releases`) whose DONEs are core events (the marks of
`server.core.motion`); lifts and drops are LIFT and DROP. Each vehicle has one link at a time,
and a new link starts with nothing released: what the old one was told is dropped, never
resent, and the vehicle's first POSE decides what it gets: a known vehicle resumes (its pose
checked against its claim, its load settled, the rest of its grant released from where it
stands), an unknown one joins where it stands.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Protocol

from protocol import Dock, Hello, Lift, Pose, ProtocolError, Stop
from protocol import Drop as DropCommand
from protocol.messages import REFUSED, Command, gotos
from server.core import commands as cmd
from server.core import events as ev
from server.core.motion.legs import Leg
from server.core.motion.marks import MarkKind, mark_event
from server.core.scheduling.fleet_state import AtStation, OnLane
from server.docks import DockRefused
from server.liveness import Liveness
from server.pose_fix import PoseFixer
from server.recorder import Note
from server.releases import Claim, Foreign, HeldLane, Misplaced, Outcome, Releases

if TYPE_CHECKING:
    from server.runtime import Service


class Link(Protocol):
    """A connected vehicle's command channel (a TCP connection in `server.fleet`)."""

    def send(self, command: Command) -> int: ...

    def close(self, reason: str) -> None: ...


class MemoryLink:
    """A link in memory that keeps what it was sent (seqs from 1): the supervisor driven
    without sockets, by tests or by a simulator playing the vehicle."""

    def __init__(self) -> None:
        self.commands: list[Command] = []

    def send(self, command: Command) -> int:
        self.commands.append(command)
        return len(self.commands)

    def close(self, reason: str) -> None:
        self.commands.clear()


class Action(StrEnum):
    LIFT = "lift"
    DROP = "drop"


Item = Leg | Action
"""What a vehicle was told and has not finished: a GOTO leg, a lift or a drop."""


@dataclass
class LinkState:
    link: Link | None = None
    undone: list[Item] = field(default_factory=list)
    by_seq: dict[int, Item] = field(default_factory=dict)
    contacts: int = 0
    # a new connection: the vehicle has forgotten what it was released, and its first POSE
    # says where it really is
    awaiting_pose: bool = False


class GoToLinks:
    name = "goto"

    def __init__(self, service: Service) -> None:
        self._service = service
        self.releases = Releases(service.warehouse, service.agv)
        self._pose_fixer = PoseFixer(service.warehouse, self.releases.geometry)
        self.states: dict[str, LinkState] = {}
        self.liveness = Liveness(service.settings.live.lost_after_s)

    # --- the adapter interface -------------------------------------------------------------
    async def start(self) -> None:
        pass  # the TCP server (server.fleet) is started beside the service

    async def stop(self) -> None:
        pass

    def owns(self, vehicle: str) -> bool:
        return vehicle in self.states

    def is_linked(self, vehicle: str) -> bool:
        state = self.states.get(vehicle)
        return state is not None and state.link is not None

    @property
    def linked_count(self) -> int:
        return sum(1 for s in self.states.values() if s.link is not None)

    @property
    def known(self) -> set[str]:
        return set(self.states)

    def execute(self, output: cmd.Output) -> None:
        match output:
            case cmd.Proceed():
                for leg in self.releases.grant(output):
                    self._queue(output.vehicle, leg)
            case cmd.Lift():
                self._queue(output.vehicle, Action.LIFT)
            case cmd.Drop():
                self._queue(output.vehicle, Action.DROP)
            case cmd.Parked():
                self.releases.forget(output.vehicle)
            case _:
                pass

    def observe_foreign(self, vehicle: str, happening: Foreign) -> None:
        match happening:
            case cmd.Proceed():
                self.releases.foreign_granted(happening)
            case ev.Cleared():
                self._apply(
                    self.releases.foreign_passed(vehicle, (MarkKind.CLEARED, happening.node))
                )
            case ev.Arrived():
                self._apply(
                    self.releases.foreign_passed(vehicle, (MarkKind.ARRIVED, happening.station))
                )
            case Pose():
                self._apply(self.releases.leader_moved(vehicle, happening.x, happening.y))

    def restored(self) -> None:
        core = self._service.core
        self.releases.restore(core.tails, core.fleet.queues)

    def check_silence(self, wall: float) -> None:
        service = self._service
        for vehicle in self.liveness.silent(wall):
            if vehicle in service.core.vehicles:
                service.vehicle_lost(vehicle)

    def halt(self) -> None:
        for state in self.states.values():
            if state.link is not None:
                state.link.send(Stop(0))

    def resume(self) -> None:
        for state in self.states.values():
            state.undone, state.by_seq, state.awaiting_pose = [], {}, state.link is not None

    def lanes_of(self, vehicle: str) -> list[HeldLane]:
        return self.releases.lanes_of(vehicle)

    def close(self, reason: str) -> None:
        for state in self.states.values():
            if state.link is not None:
                state.link.close(reason)

    # --- connections -----------------------------------------------------------------------
    def admit(self, hello: Hello) -> Dock:
        """Decide a connecting vehicle's dock; refuse a duplicate id or a taken dock."""
        vehicle = hello.vehicle_id
        state = self.states.get(vehicle)
        if state is not None and state.link is not None:
            raise ProtocolError(REFUSED, f"HELLO: {vehicle} is connected already")
        try:
            dock = self._service.docks.claim(vehicle, hello.dock)
        except DockRefused as refused:
            raise ProtocolError(REFUSED, f"HELLO: {refused}") from None
        return Dock(dock, self._service.warehouse.station_pose(dock))

    def connected(self, vehicle: str, link: Link) -> None:
        """A new connection starts with nothing released: what the old one was told is
        dropped, never resent; the vehicle's first POSE decides what it gets."""
        state = self.states.setdefault(vehicle, LinkState())
        state.link, state.by_seq = link, {}
        state.undone, state.awaiting_pose = [], True
        self.liveness.heard(vehicle, self._service.wall())
        self._service.connections_changed()

    def disconnected(self, vehicle: str, link: Link) -> None:
        state = self.states.get(vehicle)
        if state is None or state.link is not link:
            return
        state.link, state.by_seq = None, {}
        service = self._service
        service.connections_changed()
        if vehicle not in service.core.vehicles:
            service.docks.owners.pop(vehicle, None)  # it never joined: its claim goes
            del self.states[vehicle]
            self.liveness.forget(vehicle)
        else:
            service.vehicle_lost(vehicle)

    def heard(self, vehicle: str) -> None:
        state = self.states.get(vehicle)
        if state is None:
            return
        self.liveness.heard(vehicle, self._service.wall())
        if not state.awaiting_pose:
            self._service.vehicle_back(vehicle)

    # --- messages --------------------------------------------------------------------------
    def pose(self, vehicle: str, pose: Pose) -> None:
        state = self.states[vehicle]
        self.heard(vehicle)
        service = self._service
        if state.awaiting_pose:
            state.awaiting_pose = False
            if vehicle in service.core.vehicles:
                self._resume(vehicle, pose)
            else:
                self._register(vehicle, pose)
        if vehicle not in service.core.vehicles:
            return
        service.observe_pose(vehicle, pose)
        self._apply(self.releases.leader_moved(vehicle, pose.x, pose.y))

    def done(self, vehicle: str, seq: int) -> None:
        self.heard(vehicle)
        state = self.states[vehicle]
        item = state.by_seq.pop(seq, None)
        if item is None or item not in state.undone:
            return
        index = state.undone.index(item)
        finished = [item]
        if isinstance(item, Leg):  # motion is sequential: earlier legs were passed too
            finished = [i for i in state.undone[: index + 1] if isinstance(i, Leg)]
        for each in finished:
            state.undone.remove(each)
            self._finished(vehicle, each)

    def failed(self, vehicle: str, seq: int, reason: str) -> None:
        self.heard(vehicle)
        service = self._service
        service.recorder.note(Note.FAIL, service.now(), vehicle=vehicle, seq=seq, reason=reason)

    def contact(self, vehicle: str, count: int) -> None:
        self.heard(vehicle)
        self.states[vehicle].contacts = max(self.states[vehicle].contacts, count)

    def protocol_error(self, vehicle: str | None, code: str, detail: str) -> None:
        service = self._service
        service.recorder.note(
            Note.PROTOCOL_ERROR, service.now(), vehicle=vehicle, code=code, detail=detail
        )

    @property
    def wall_contacts(self) -> int:
        return sum(s.contacts for s in self.states.values())

    # --- joining and resuming --------------------------------------------------------------
    def _register(self, vehicle: str, pose: Pose) -> None:
        """First pose of a vehicle the core does not know: it joins where it stands, which must
        be a place a vehicle can be at rest (its dock, a station, a stop point), and its dock
        claim is stored only now that it is a real member of the fleet."""
        service = self._service
        dock = service.docks.owners[vehicle]
        position = self._pose_fixer.position(pose.x, pose.y)
        at_dock = position == AtStation(dock)
        try:
            service.feed(
                ev.VehicleRegistered(service.now(), vehicle, dock, None if at_dock else position)
            )
        except ValueError as error:  # it must reconnect from a place where it can join
            service.alarm(vehicle, f"not registered: {error}")
            return
        service.docks.keep(vehicle)
        if isinstance(position, OnLane):
            self.releases.place(vehicle, position.lane, position.toward)
            service.feed(ev.InFront(service.now(), vehicle, position.toward))

    def _resume(self, vehicle: str, pose: Pose) -> None:
        """A known vehicle on a new connection: check its pose against its claim, settle its
        load, release the rest of its grant from where it stands."""
        service = self._service
        core = service.core
        position = core.position_of(vehicle)
        tail = core.tails.get(vehicle)
        entering = tail is not None and isinstance(position, AtStation)
        claim = Claim(
            position,
            clearing=tail is not None or vehicle in core.node_locks.values(),
            tail_lane=tail[0] if tail is not None and entering else None,
        )
        dock = core.vehicles[vehicle].dock
        try:
            outcome = self.releases.resume(vehicle, claim, (pose.x, pose.y), dock)
        except Misplaced as misplaced:
            service.alarm(vehicle, str(misplaced))
            service.feed(ev.VehicleMisplaced(service.now(), vehicle, str(misplaced)))
            return
        service.lost.discard(vehicle)
        service.feed(ev.VehicleResumed(service.now(), vehicle, pose.load))
        self._apply(outcome)

    # --- legs ------------------------------------------------------------------------------
    def _finished(self, vehicle: str, item: Item) -> None:
        service = self._service
        service.progressed()
        if item is Action.LIFT:
            service.feed(ev.Lifted(service.now(), vehicle))
        elif item is Action.DROP:
            service.feed(ev.Dropped(service.now(), vehicle))
        else:
            self._apply(self.releases.done(vehicle, item))

    def _apply(self, outcome: Outcome) -> None:
        """Send the outcome's legs, then report its marks: a mark may get the vehicle its next
        grant at once, whose legs must follow the rest of the lane it is on, never precede it
        (a vehicle sent onto its next lane and then back to its old stop point turns round)."""
        for vehicle, leg in outcome.releases:
            self._queue(vehicle, leg)
        service = self._service
        for vehicle, mark in outcome.marks:
            service.feed(mark_event(service.now(), vehicle, mark))

    def _queue(self, vehicle: str, item: Item) -> None:
        state = self.states.setdefault(vehicle, LinkState())
        state.undone.append(item)
        self._send(vehicle, item)

    def _send(self, vehicle: str, item: Item) -> None:
        state = self.states[vehicle]
        if state.link is None or self._service.halted is not None:
            return  # a reconnect or the end of the halt releases it again
        if isinstance(item, Leg):  # a long leg takes several lines; the last one's DONE ends it
            commands: list[Command] = list(gotos(item.waypoints))
        else:
            commands = [Lift(0) if item is Action.LIFT else DropCommand(0)]
        for command in commands:
            seq = state.link.send(command)
        state.by_seq[seq] = item
