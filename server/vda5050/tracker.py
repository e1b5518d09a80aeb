"""One vehicle's VDA 5050 messages as core events: a pure state machine (sans-I/O).

`receive(subtopic, payload, now)` takes the raw payload of one of the vehicle's topics and
returns what follows for the core, in the order it happened:
- progress: a released node with a milestone (see `OrderBook`) counts as reached once the
  state's `lastNodeSequenceId` is at or past it and it is gone from `nodeStates`; its marks
  become `Cleared`, `InFront` and `Arrived`, oldest first, each exactly once, even when
  several are reached between two states or a state arrives late;
- actions: a pick or drop we sent that is FINISHED becomes `Lifted` or `Dropped`; FAILED
  becomes a `Fault` with the vehicle's reason;
- errors the vehicle reports (an order it rejected, say) become a `Fault` when they appear;
- `connection` OFFLINE or CONNECTIONBROKEN (the vehicle's last will) becomes `VehicleLost`,
  ONLINE after that `VehicleBack`;
- a payload that cannot be read becomes `Unreadable` with the reason, and changes nothing.
A state whose headerId is not above the last one read is a duplicate or came out of order
and is skipped; an ONLINE connection (a vehicle that restarted counts from 0 again) starts
the count anew. States about orders this book did not issue carry no
progress (an order from before a supervisor restart, say).
"""

from __future__ import annotations

from dataclasses import dataclass

from protocol.vda5050 import Connection, DecodeError, State, decode
from protocol.vda5050.messages import Error
from server.core import events as ev
from server.core.motion.marks import mark_event
from server.vda5050.order_book import OrderBook


@dataclass(frozen=True)
class Fault:
    """Notice: the vehicle failed an action or rejected an order; it stays where it is."""

    time: float
    vehicle: str
    reason: str


@dataclass(frozen=True)
class Unreadable:
    """Notice: a message from the vehicle could not be read (it is ignored)."""

    time: float
    vehicle: str
    subtopic: str
    reason: str


CoreEvent = ev.Cleared | ev.InFront | ev.Arrived | ev.Lifted | ev.Dropped
Output = CoreEvent | ev.VehicleLost | ev.VehicleBack | Fault | Unreadable


class StateTracker:
    def __init__(self, book: OrderBook) -> None:
        self.book = book
        self.vehicle = book.vehicle
        self.state: State | None = None
        """The latest state read (its pose, battery, loads are there for views)."""
        self.online: bool | None = None
        self.skipped = 0
        """Messages skipped as duplicates or out of order."""
        self._last_header: dict[str, int] = {}
        self._errors: set[Error] = set()

    def receive(self, subtopic: str, payload: bytes, now: float) -> list[Output]:
        try:
            message = decode(subtopic, payload)
        except DecodeError as error:
            return [Unreadable(now, self.vehicle, subtopic, error.reason)]
        agv = self.book.agv
        if (message.manufacturer, message.serial_number) != (agv.manufacturer, agv.serial_number):
            reason = f"sent by {message.manufacturer}/{message.serial_number}, not by this vehicle"
            return [Unreadable(now, self.vehicle, subtopic, reason)]
        if isinstance(message, Connection):
            return self.connection(message, now)
        if not self._fresh(subtopic, message.header_id):
            return []
        if isinstance(message, State):
            return self.progress(message, now)
        return []

    def connection(self, message: Connection, now: float) -> list[Output]:
        """Connection changes are idempotent, so they need no headerId check (a restarted
        vehicle counts its headerIds from 0 again, and its first word is ONLINE)."""
        online = message.connection_state == "ONLINE"
        was = self.online
        self.online = online
        if online:
            self._last_header.pop("state", None)
            return [ev.VehicleBack(now, self.vehicle)] if was is False else []
        return [ev.VehicleLost(now, self.vehicle)] if was is not False else []

    def progress(self, state: State, now: float) -> list[Output]:
        """Events from one state message (already found fresh)."""
        self.state = state
        self.book.vehicle_at(state.last_node_id, state.last_node_sequence_id, not state.driving)
        out: list[Output] = []
        if state.order_id in self.book.order_ids:
            out += self._milestones(state, now)
        out += self._actions(state, now)
        out += self._new_errors(state, now)
        return out

    def _milestones(self, state: State, now: float) -> list[Output]:
        waiting = {n.sequence_id for n in state.node_states}
        out: list[Output] = []
        reached = -1
        for seq in sorted(self.book.milestones):
            if seq > state.last_node_sequence_id or seq in waiting:
                break
            reached = seq
            out += (mark_event(now, self.vehicle, m) for m in self.book.milestones[seq].marks)
        if reached >= 0:
            self.book.passed(reached)
        return out

    def _actions(self, state: State, now: float) -> list[Output]:
        out: list[Output] = []
        for action in state.action_states:
            if action.action_status not in ("FINISHED", "FAILED"):
                continue
            ours = self.book.settled(action.action_id)
            if ours is None:
                continue
            if action.action_status == "FINISHED":
                done = ev.Lifted if ours.kind == "lift" else ev.Dropped
                out.append(done(now, self.vehicle))
            else:
                why = action.result_description or "no reason given"
                verb = "pick" if ours.kind == "lift" else "drop"
                out.append(Fault(now, self.vehicle, f"{verb} at {ours.station} failed: {why}"))
        return out

    def _new_errors(self, state: State, now: float) -> list[Output]:
        current = set(state.errors)
        new = [e for e in state.errors if e not in self._errors]
        self._errors = current
        return [Fault(now, self.vehicle, _describe(e)) for e in new]

    def _fresh(self, subtopic: str, header_id: int) -> bool:
        last = self._last_header.get(subtopic)
        if last is not None and header_id <= last:
            self.skipped += 1
            return False
        self._last_header[subtopic] = header_id
        return True


def _describe(error: Error) -> str:
    refs = ", ".join(f"{r.reference_key}={r.reference_value}" for r in error.error_references)
    text = f"{error.error_level} {error.error_type}: {error.error_description or 'no description'}"
    return f"{text} ({refs})" if refs else text
