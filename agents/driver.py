"""Turns GoTo commands into a SimulatedVehicle's actions and its motion into vehicle messages.

Sans-I/O and clock-free like the protocol sessions: `accept(command)` takes a command the
session has ACKed, `advance(until_s)` steps the physics towards that simulated time (stopping
early after a step that finishes a command) and returns the POSE, DONE, FAIL and CONTACT
messages it produced, in the order they happened. Whoever owns the
driver (the agent's TCP client, a test) decides when simulated time moves and where messages go.

Commands run in the order they came: a GOTO is released at once (it extends the path being
driven) unless a LIFT or DROP is waiting before it; a LIFT or DROP starts once the vehicle has
come to rest, and one that is done already (a LIFT with a pallet on board, a DROP without) is
DONE at once. STOP acts at once and cancels everything not yet started, answering FAIL for it.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from agents.vehicle import ActionRefused, SimulatedVehicle
from protocol.messages import (
    Command,
    Contact,
    Done,
    Drop,
    Fail,
    GoTo,
    Lift,
    Pose,
    Stop,
    VehicleMessage,
)
from warehouse.agv import VehicleTiming
from warehouse.floorplan import StationMark

POSE_PERIOD_S = 0.1  # simulated seconds between POSEs while moving (the protocol's 10 Hz)
REACHED_M = 0.01  # a GOTO's last waypoint counts as passed this close along the path
REST_M_S = 0.01
PALLET_REACH_M = 1.5  # a LIFT takes the pallet of the nearest station this close
UNKNOWN_PALLET = "unknown"


@dataclass
class _Released:
    """A GOTO being driven: `tail_m` is the released path that lies beyond its last waypoint."""

    seq: int
    tail_m: float


class VehicleDriver:
    """Executes accepted commands on one simulated vehicle and reports what it does."""

    def __init__(
        self,
        vehicle: SimulatedVehicle,
        stations: tuple[StationMark, ...] = (),
        timing: VehicleTiming | None = None,
        load: str | None = None,
    ) -> None:
        """`load`: the pallet a vehicle that starts out carrying one has on board (a restarted
        agent's state); ignored unless the vehicle carries, `UNKNOWN_PALLET` if it carries and
        no name is given."""
        self._vehicle = vehicle
        self._stations = stations
        self._timing = timing or VehicleTiming()
        self._waiting: deque[GoTo | Lift | Drop] = deque()
        self._released: list[_Released] = []
        # waiting GOTOs that may round the bend before them: seq -> how near the arc stays
        self._joins: dict[int, float] = {}
        self._stepped_since_release = True
        self._acting = False  # a lift or drop is under way
        self._action_seq: int | None = None  # its seq, None once forgotten
        self._pallet_to_lift = UNKNOWN_PALLET
        self._stop: Stop | None = None
        self._load = (load or UNKNOWN_PALLET) if vehicle.carrying else None
        self._contacts = vehicle.wall_contacts
        self._next_pose_s = vehicle.time
        self._was_moving = False

    @property
    def vehicle(self) -> SimulatedVehicle:
        return self._vehicle

    @property
    def load(self) -> str | None:
        """The pallet on board, None when empty."""
        return self._load

    def pose(self) -> Pose:
        """The vehicle's POSE now (with its load), for heartbeats and after a reconnect."""
        x, y, theta = self._vehicle.pose
        return Pose(self._vehicle.time, x, y, theta, self._vehicle.speed, self._load)

    def contact(self) -> Contact:
        return Contact(self._contacts)

    def accept(self, command: Command, round_join: float = 0.0) -> list[VehicleMessage]:
        """Take a new command; returns messages due at once (a STOP's FAILs for what it cancels).

        `round_join` > 0 (a GOTO): the bend at the last waypoint released before it is a
        junction it may round by an arc passing within that many metres of the waypoint
        (`PathFollower.extend`), as VDA 5050 releases each edge on its own."""
        if isinstance(command, Stop):
            return self._brake(command)
        if round_join > 0 and isinstance(command, GoTo):
            self._joins[command.seq] = round_join
        self._waiting.append(command)
        return self._start_waiting()

    def forget_commands(self) -> None:
        """A new connection starts with nothing released: brake, drop every released waypoint
        and every command not yet started (seqs restart; the supervisor releases again from
        where the vehicle stands). A lift or drop under way still finishes: it is physical.
        """
        self._vehicle.stop()
        self._waiting.clear()
        self._joins.clear()
        self._released.clear()
        self._stop = None
        self._action_seq = None

    def hold(self) -> None:
        """Brake and forget everything released or waiting (the supervisor went silent)."""
        self._vehicle.stop()
        self._waiting.clear()
        self._joins.clear()
        self._released.clear()

    def advance(self, until_s: float) -> list[VehicleMessage]:
        """Step the physics towards simulated time `until_s`; returns what happened, in order.

        Returns early, right after a step that finished a command (DONE or FAIL): the owner
        should let the supervisor answer (say, release the next lane) before it calls again,
        so a vehicle stepped in large batches still gets its extensions in time.
        """
        out: list[VehicleMessage] = []
        while self._vehicle.time < until_s - 1e-9:
            self._vehicle.step()
            self._stepped_since_release = True
            messages = self._after_step()
            out.extend(messages)
            if any(isinstance(m, Done | Fail) for m in messages):
                break
        return out

    def _after_step(self) -> list[VehicleMessage]:
        vehicle = self._vehicle
        out: list[VehicleMessage] = []
        moving = vehicle.busy or abs(vehicle.speed) >= REST_M_S
        finished_action = self._acting and not vehicle.busy
        if finished_action:
            self._acting = False
            self._load = self._carried_pallet()
        if (
            (moving and vehicle.time + 1e-9 >= self._next_pose_s)
            or (self._was_moving and not moving)
            or finished_action
        ):
            out.append(self.pose())
            self._next_pose_s = vehicle.time + POSE_PERIOD_S
        self._was_moving = moving
        out.extend(self._finished_gotos())
        if finished_action and self._action_seq is not None:
            out.append(Done(self._action_seq))
            self._action_seq = None
        if self._stop is not None and abs(vehicle.speed) < REST_M_S and not self._driving():
            out.append(Done(self._stop.seq))
            self._stop = None
        if vehicle.wall_contacts != self._contacts:
            self._contacts = vehicle.wall_contacts
            out.append(Contact(self._contacts))
        out.extend(self._start_waiting())
        return out

    def _driving(self) -> bool:
        return not self._acting and self._vehicle.busy

    def _finished_gotos(self) -> list[VehicleMessage]:
        if not self._stepped_since_release:
            return []
        remaining = self._vehicle.remaining_m
        done = [r for r in self._released if remaining <= r.tail_m + REACHED_M]
        self._released = [r for r in self._released if remaining > r.tail_m + REACHED_M]
        return [Done(r.seq) for r in done]

    def _start_waiting(self) -> list[VehicleMessage]:
        out: list[VehicleMessage] = []
        while self._waiting:
            head = self._waiting[0]
            if isinstance(head, GoTo):
                if self._acting:
                    break
                self._release(head)
            elif not self._acting and not self._vehicle.busy:
                out.extend(self._start_action(head))
            else:
                break
            self._waiting.popleft()
        return out

    def _release(self, goto: GoTo) -> None:
        # the path it adds as driven (corners rounded), measured from the last waypoint
        # released, which is where the earlier GOTOs' tails start growing
        join = self._joins.pop(goto.seq, 0.0)
        length = self._vehicle.release(list(goto.waypoints), join)
        for earlier in self._released:
            earlier.tail_m += length
        self._released.append(_Released(goto.seq, 0.0))
        self._stepped_since_release = False

    def _start_action(self, command: Lift | Drop) -> list[VehicleMessage]:
        if self._vehicle.carrying == isinstance(command, Lift):
            # done already: a supervisor that lost track (a restart) may ask again
            return [Done(command.seq)]
        try:
            if isinstance(command, Lift):
                pallet = self._nearest_pallet()
                self._vehicle.lift(self._timing.lift_s)
                self._pallet_to_lift = pallet
            else:
                self._vehicle.drop(self._timing.drop_s)
        except ActionRefused as refused:
            return [Fail(command.seq, str(refused))]
        self._acting = True
        self._action_seq = command.seq
        return []

    def _carried_pallet(self) -> str | None:
        if not self._vehicle.carrying:
            return None
        return self._load or self._pallet_to_lift

    def _nearest_pallet(self) -> str:
        x, y, _ = self._vehicle.pose
        near = [
            (math.hypot(s.x - x, s.y - y), s.pallet)
            for s in self._stations
            if s.pallet is not None and math.hypot(s.x - x, s.y - y) <= PALLET_REACH_M
        ]
        return min(near)[1] if near else UNKNOWN_PALLET

    def _brake(self, stop: Stop) -> list[VehicleMessage]:
        cancelled = [*(r.seq for r in self._released), *(c.seq for c in self._waiting)]
        self._vehicle.stop()
        self._released.clear()
        self._waiting.clear()
        self._joins.clear()
        self._stop = stop
        return [Fail(seq, f"cancelled by STOP {stop.seq}") for seq in sorted(cancelled)]
