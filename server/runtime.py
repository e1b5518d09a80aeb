"""The live supervisor service: owns the core, the clock, the database and the vehicle links.

Thin by design: it turns protocol messages and HTTP requests into core events stamped with
the simulation clock, and core outputs into protocol commands (via `server.releases`), stored
records, log lines and stream events. Every decision stays in `server.core`. All methods run in
one asyncio loop; nothing here blocks for long (SQLite writes are sub-millisecond).
"""

from __future__ import annotations

import asyncio
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, TextIO

from protocol import Dock, GoTo, Hello, Lift, Pose, ProtocolError
from protocol import Drop as DropCommand
from protocol.messages import REFUSED, Command
from server.clock import SimClock
from server.core import commands as cmd
from server.core import events as ev
from server.core import recovery
from server.core.config import SupervisorConfig
from server.core.records import event_record, fields_of, output_record
from server.core.scheduling.fleet_state import AtStation, OnLane
from server.core.supervisor import Supervisor
from server.grants import Leg
from server.hub import EventHub
from server.intake import PlannedOrder, plan, read_body
from server.pose_fix import PoseFixer
from server.releases import Claim, Misplaced, Outcome, Releases
from server.store import Delivery, HistoryEntry, Store
from server.telemetry import Telemetry
from warehouse.agv import AGV, AgvSpec
from warehouse.floorplan import Floorplan
from warehouse.model import Warehouse

Item = Leg | str
"""What a vehicle was told and has not finished: a GOTO leg, or "lift" / "drop"."""


class Link(Protocol):
    """A connected vehicle's command channel (a TCP connection in `server.fleet`)."""

    def send(self, command: Command) -> int: ...

    def close(self, reason: str) -> None: ...


@dataclass(frozen=True)
class ServiceSettings:
    speed: float = 1.0
    planner: str = "munkres_sa"
    policy: str = "modified_bankers"
    seed: int = 0
    vehicle_token: str | None = None
    api_token: str | None = None
    lost_after_s: float = 5.0  # wall seconds of silence before VehicleLost
    ping_after_s: float = 2.0
    pose_stream_hz: float = 10.0
    stall_s: float = 1200.0  # simulated seconds without progress that count as a deadlock
    housekeeping_s: float = 0.25
    # wall seconds a restarted supervisor waits for the vehicles that hold lanes to come back
    # before it declares the missing ones lost (they keep their lanes) and grants again
    recovery_grace_s: float = 15.0


@dataclass
class PoseRecord:
    x: float
    y: float
    theta: float
    speed: float | None
    load: str | None
    wall: float


@dataclass
class OrderInfo:
    id: str
    truck: str
    fmt: str
    added_s: float


@dataclass
class VehicleLinkState:
    link: Link | None = None
    undone: list[Item] = field(default_factory=list)
    by_seq: dict[int, Item] = field(default_factory=dict)
    last_heard: float = 0.0
    contacts: int = 0
    published_at: float = -math.inf
    # a new connection: the vehicle has forgotten what it was released, and its first POSE
    # says where it really is
    awaiting_pose: bool = False


class Service:
    def __init__(
        self,
        warehouse: Warehouse,
        floorplan: Floorplan | None,
        store: Store,
        settings: ServiceSettings | None = None,
        *,
        map_name: str = "",
        agv: AgvSpec = AGV,
        log: TextIO | None = None,
        wall: Callable[[], float] = time.monotonic,
    ) -> None:
        self.settings = settings or ServiceSettings()
        s = self.settings
        self.warehouse, self.floorplan, self.store, self.agv = warehouse, floorplan, store, agv
        self.map_name = map_name or warehouse.name
        self.core = Supervisor(
            warehouse, SupervisorConfig(planner=s.planner, policy=s.policy, seed=s.seed)
        )
        self.clock = SimClock(s.speed, store.clock(), wall)
        self._wall = wall
        self.releases = Releases(warehouse, agv)
        self.pose_fixer = PoseFixer(warehouse, self.releases.geometry)
        self.links: dict[str, VehicleLinkState] = {}
        self.poses: dict[str, PoseRecord] = {}
        self.docks: dict[str, str] = store.docks()
        self.orders: dict[str, OrderInfo] = {}
        self.lost: set[str] = set()
        self.hub = EventHub()
        self.telemetry = Telemetry()
        self._log = log
        self._started_wall = wall()
        self._last_progress = self.clock.now()
        self._rearm = asyncio.Event()
        self._tasks: list[asyncio.Task[None]] = []
        self._stored_state = ""
        self._recovery_ends = math.inf
        self._restoring = True
        self._restore()
        self._restoring = False

    # --- lifecycle -------------------------------------------------------------------------
    async def start(self) -> None:
        self._tasks = [
            asyncio.create_task(self._timer_loop(), name="supervisor-timers"),
            asyncio.create_task(self._housekeeping_loop(), name="supervisor-housekeeping"),
        ]

    async def stop(self) -> None:
        for state in self.links.values():
            if state.link is not None:
                state.link.close("supervisor shutting down")
        for task in self._tasks:
            task.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)
        self._tasks = []
        self.store.save_clock(self.now())
        self.store.close()

    def now(self) -> float:
        return max(self.clock.now(), self.core.now)

    # --- orders ----------------------------------------------------------------------------
    def add_order(self, body: bytes, fmt: str, source: str) -> PlannedOrder:
        """Parse, plan, store, then tell the core. Raises IntakeError or KeyError (duplicate)."""
        sourced = read_body(body, fmt, source)
        order_id = sourced.order.id or self._new_order_id()
        if order_id in self.orders or self.store.has_order(order_id):
            raise KeyError(order_id)
        planned = plan(sourced, order_id, self.warehouse)
        now = self.now()
        self.store.add_order(order_id, fmt, body, now)
        self._accept(planned, fmt, now, frozenset())
        return planned

    def withdraw_order(self, order_id: str) -> None:
        self.store.withdraw_order(order_id)
        self.feed(ev.OrderWithdrawn(self.now(), order_id))

    def _new_order_id(self) -> str:
        n = len(self.orders) + 1
        while f"order-{n}" in self.orders or self.store.has_order(f"order-{n}"):
            n += 1
        return f"order-{n}"

    def _accept(
        self, planned: PlannedOrder, fmt: str, now: float, delivered: frozenset[str]
    ) -> None:
        self.orders[planned.id] = OrderInfo(planned.id, planned.truck, fmt, now)
        self.feed(ev.OrderAdded(now, planned.id, planned.groups, delivered))

    def _restore(self) -> None:
        """After a restart: the orders, then the core's safety state, then withdrawals (a
        withdrawal leaves the missions vehicles hold alone, so they must be back first)."""
        state = self.store.core_state()  # read first: feeding the orders stores a new one
        delivered = frozenset(self.store.delivered())
        stored_orders = self.store.orders()
        for stored in stored_orders:
            sourced = read_body(stored.body, stored.format, f"stored order {stored.id}")
            planned = plan(sourced, stored.id, self.warehouse)
            self._accept(planned, stored.format, self.now(), delivered)
        if state is not None:
            recovery.restore(self.core, state)
            self.releases.restore(self.core.tails, self.core.fleet.queues)
            self.lost = set(self.core.vehicles)
            self._recovery_ends = self._wall() + self.settings.recovery_grace_s
        for stored in stored_orders:
            if stored.withdrawn:
                self.feed(ev.OrderWithdrawn(self.now(), stored.id))

    # --- vehicles: connection --------------------------------------------------------------
    def admit(self, hello: Hello) -> Dock:
        """Decide a connecting vehicle's dock; refuse a duplicate id or a taken dock."""
        vehicle = hello.vehicle_id
        state = self.links.get(vehicle)
        if state is not None and state.link is not None:
            raise ProtocolError(REFUSED, f"HELLO: {vehicle} is connected already")
        dock = self.docks.get(vehicle) or hello.dock or self._free_dock(vehicle)
        if hello.dock is not None and hello.dock != dock:
            raise ProtocolError(REFUSED, f"HELLO: {vehicle} parks in {dock}, not {hello.dock}")
        node = self.warehouse.nodes.get(dock)
        if node is None or node.kind != "dock":
            raise ProtocolError(REFUSED, f"HELLO: {dock} is not a dock on this map")
        owner = next((v for v, d in self.docks.items() if d == dock and v != vehicle), None)
        if owner is not None:
            raise ProtocolError(REFUSED, f"HELLO: dock {dock} belongs to {owner}")
        self.docks[vehicle] = dock
        self.store.set_dock(vehicle, dock)
        return Dock(dock, self.warehouse.station_pose(dock))

    def _free_dock(self, vehicle: str) -> str:
        taken = set(self.docks.values())
        for node in self.warehouse.docks:
            if node.id not in taken:
                return node.id
        raise ProtocolError(REFUSED, f"HELLO: no free dock for {vehicle}")

    def connected(self, vehicle: str, link: Link) -> None:
        """A new connection starts with nothing released: what the old one was told is
        dropped, never resent; the vehicle's first POSE decides what it gets."""
        state = self.links.setdefault(vehicle, VehicleLinkState())
        state.link, state.by_seq, state.last_heard = link, {}, self._wall()
        state.undone, state.awaiting_pose = [], True
        self.telemetry.vehicles_connected.set(self.connected_count)

    def disconnected(self, vehicle: str, link: Link) -> None:
        state = self.links.get(vehicle)
        if state is None or state.link is not link:
            return
        state.link, state.by_seq = None, {}
        self.telemetry.vehicles_connected.set(self.connected_count)
        if vehicle not in self.core.vehicles:
            self._unclaim(vehicle)
        elif vehicle not in self.lost:
            self.lost.add(vehicle)
            self.feed(ev.VehicleLost(self.now(), vehicle))

    def release_dock(self, vehicle: str) -> str:
        """Free the dock a vehicle claimed (a bogus id, a vehicle taken out of the fleet).
        KeyError: it has none; ValueError: it is connected, or the core still counts on it."""
        dock = self.docks[vehicle]
        state = self.links.get(vehicle)
        if state is not None and state.link is not None:
            raise ValueError(f"{vehicle} is connected; it must leave before its dock is freed")
        if vehicle in self.core.vehicles:
            raise ValueError(f"{vehicle} is part of the fleet; its dock cannot be freed")
        self._unclaim(vehicle)
        return dock

    def _unclaim(self, vehicle: str) -> None:
        self.docks.pop(vehicle, None)
        self.store.release_dock(vehicle)

    @property
    def connected_count(self) -> int:
        return sum(1 for s in self.links.values() if s.link is not None)

    def heard(self, vehicle: str) -> None:
        state = self.links.get(vehicle)
        if state is None:
            return
        state.last_heard = self._wall()
        if vehicle in self.lost and not state.awaiting_pose:
            self._back(vehicle)

    def _back(self, vehicle: str) -> None:
        if vehicle in self.lost:
            self.lost.discard(vehicle)
            self.feed(ev.VehicleBack(self.now(), vehicle))

    # --- vehicles: messages ----------------------------------------------------------------
    def pose(self, vehicle: str, pose: Pose) -> None:
        wall = self._wall()
        state = self.links[vehicle]
        self.heard(vehicle)
        self.poses[vehicle] = PoseRecord(pose.x, pose.y, pose.theta, pose.speed, pose.load, wall)
        if state.awaiting_pose:
            state.awaiting_pose = False
            if vehicle in self.core.vehicles:
                self._resume(vehicle, pose)
            else:
                self._register(vehicle, pose)
        if vehicle not in self.core.vehicles:
            return
        self._apply(self.releases.leader_moved(vehicle, pose.x, pose.y))
        if wall - state.published_at >= 1.0 / self.settings.pose_stream_hz:
            state.published_at = wall
            self.hub.publish(
                {
                    "type": "pose",
                    "t": round(self.now(), 3),
                    "vehicle": vehicle,
                    "x": pose.x,
                    "y": pose.y,
                    "theta": pose.theta,
                    "load": pose.load,
                },
                droppable=True,
            )

    def _register(self, vehicle: str, pose: Pose) -> None:
        """First pose of a vehicle the core does not know: it joins where it stands, which must
        be a place a vehicle can be at rest (its dock, a station, a stop point), and its dock
        claim is stored only now that it is a real member of the fleet."""
        dock = self.docks[vehicle]
        position = self.pose_fixer.position(pose.x, pose.y)
        at_dock = position == AtStation(dock)
        try:
            self.feed(
                ev.VehicleRegistered(self.now(), vehicle, dock, None if at_dock else position)
            )
        except ValueError as error:  # it must reconnect from a place where it can join
            self._alarm(vehicle, f"not registered: {error}")
            return
        self.store.set_dock(vehicle, dock)
        if isinstance(position, OnLane):
            self.releases.place(vehicle, position.lane, position.toward)
            self.feed(ev.InFront(self.now(), vehicle, position.toward))

    def _resume(self, vehicle: str, pose: Pose) -> None:
        """A known vehicle on a new connection: check its pose against its claim, settle its
        load, release the rest of its grant from where it stands."""
        core = self.core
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
            self._alarm(vehicle, str(misplaced))
            self.feed(ev.VehicleMisplaced(self.now(), vehicle, str(misplaced)))
            return
        self.lost.discard(vehicle)
        self.feed(ev.VehicleResumed(self.now(), vehicle, pose.load))
        self._apply(outcome)

    def _alarm(self, vehicle: str, reason: str) -> None:
        self.telemetry.alarms.inc()
        self.hub.publish(
            {"type": "alarm", "t": round(self.now(), 3), "vehicle": vehicle, "reason": reason}
        )

    def done(self, vehicle: str, seq: int) -> None:
        self.heard(vehicle)
        state = self.links[vehicle]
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

    def _finished(self, vehicle: str, item: Item) -> None:
        self._last_progress = self.now()
        if item == "lift":
            self.feed(ev.Lifted(self.now(), vehicle))
        elif item == "drop":
            self.feed(ev.Dropped(self.now(), vehicle))
        elif isinstance(item, Leg):
            self._apply(self.releases.done(vehicle, item))

    def _apply(self, outcome: Outcome) -> None:
        """Send the outcome's legs, then report its marks: a mark may get the vehicle its next
        grant at once, whose legs must follow the rest of the lane it is on, never precede it
        (a vehicle sent onto its next lane and then back to its old stop point turns round)."""
        for vehicle, leg in outcome.releases:
            self._queue(vehicle, leg)
        for vehicle, (kind, node) in outcome.marks:
            now = self.now()
            if kind == "cleared":
                self.feed(ev.Cleared(now, vehicle, node))
            elif kind == "in_front":
                self.feed(ev.InFront(now, vehicle, node))
            elif kind == "arrived":
                self.feed(ev.Arrived(now, vehicle, node))

    def failed(self, vehicle: str, seq: int, reason: str) -> None:
        self.heard(vehicle)
        self.hub.publish(
            {
                "type": "fail",
                "t": round(self.now(), 3),
                "vehicle": vehicle,
                "seq": seq,
                "reason": reason,
            }
        )

    def contact(self, vehicle: str, count: int) -> None:
        self.heard(vehicle)
        self.links[vehicle].contacts = max(self.links[vehicle].contacts, count)

    def protocol_error(self, vehicle: str | None, code: str, detail: str) -> None:
        self.telemetry.protocol_errors.inc()
        self.hub.publish(
            {
                "type": "protocol_error",
                "t": round(self.now(), 3),
                "vehicle": vehicle,
                "code": code,
                "detail": detail,
            }
        )

    # --- the core --------------------------------------------------------------------------
    def feed(self, event: ev.Event) -> None:
        with self.telemetry.event_seconds.time():
            self._feed(event)

    def _feed(self, event: ev.Event) -> None:
        record = event_record(event.time, event)
        lifting = self.core.vehicles.get(getattr(event, "vehicle", ""))
        mission = lifting.mission.id if lifting is not None and lifting.mission else None
        outputs = self.core.handle(event)
        self._commit(event, mission, outputs)
        self._write(record)
        if not isinstance(event, ev.Tick | ev.OrderAdded):
            self.hub.publish({"type": record["event"], **record})
        for output in outputs:
            self._write(output_record(self.core.now, output))
            self._execute(output)
        self.telemetry.decisions.set(self.core.metrics.decisions)
        self._rearm.set()

    def _commit(self, event: ev.Event, mission: str | None, outputs: list[cmd.Output]) -> None:
        """Store what the event changed before any command it caused goes out, so the store
        always knows at least what the vehicles were told. Nothing is stored while the
        service restores itself: until then the store keeps the state it is restored from
        (feeding the stored orders to an empty core would store a fleet of none)."""
        if self._restoring:
            return
        now = self.core.now
        history: list[HistoryEntry] = []
        deliveries: list[Delivery] = []
        if isinstance(event, ev.Lifted):
            history.append(HistoryEntry(now, "lifted", event.vehicle, mission))
        for output in outputs:
            if isinstance(output, cmd.MissionAssigned):
                history.append(HistoryEntry(now, "assigned", output.vehicle, output.mission))
            elif isinstance(output, cmd.Delivered):
                history.append(HistoryEntry(now, "delivered", output.vehicle, output.mission))
                deliveries.append(
                    Delivery(output.mission, output.order_id, output.vehicle, now, output.sequence)
                )
        state = json.dumps(recovery.snapshot(self.core), sort_keys=True)
        changed = state != self._stored_state
        self._stored_state = state
        if changed or history or deliveries:
            self.store.commit_change(json.loads(state) if changed else None, history, deliveries)

    def _execute(self, output: cmd.Output) -> None:
        match output:
            case cmd.Proceed():
                for leg in self.releases.grant(output):
                    self._queue(output.vehicle, leg)
            case cmd.Lift():
                self._queue(output.vehicle, "lift")
            case cmd.Drop():
                self._queue(output.vehicle, "drop")
            case cmd.Delivered():
                self.telemetry.pallets_delivered.inc()
            case cmd.Hold():
                self.telemetry.holds.inc()
            case cmd.Parked():
                self.releases.forget(output.vehicle)
            case _:
                pass
        self.hub.publish(
            {"type": type(output).__name__, "t": round(self.core.now, 3), **fields_of(output)}
        )

    def _queue(self, vehicle: str, item: Item) -> None:
        state = self.links.setdefault(vehicle, VehicleLinkState())
        state.undone.append(item)
        self._send(vehicle, item)

    def _send(self, vehicle: str, item: Item) -> None:
        state = self.links[vehicle]
        if state.link is None:
            return  # sent when it reconnects
        if isinstance(item, Leg):
            command: Command = GoTo(0, item.waypoints)
        else:
            command = Lift(0) if item == "lift" else DropCommand(0)
        state.by_seq[state.link.send(command)] = item

    def _write(self, record: dict[str, Any]) -> None:
        if self._log is not None:
            self._log.write(json.dumps(record) + "\n")

    # --- timers ----------------------------------------------------------------------------
    async def _timer_loop(self) -> None:
        """Sleep until the core's next deadline (or until it changes), then feed a Tick."""
        while True:
            self._rearm.clear()
            deadline = self.core.next_deadline()
            delay = None if deadline is None else self.clock.wall_delay(deadline)
            try:
                async with asyncio.timeout(delay):
                    await self._rearm.wait()
            except TimeoutError:
                assert deadline is not None
                self.feed(ev.Tick(max(self.now(), deadline)))

    async def _housekeeping_loop(self) -> None:
        """Lost vehicles, the stored clock and the pose log, a few times a second."""
        last_poses: dict[str, list[float]] = {}
        while True:
            await asyncio.sleep(self.settings.housekeeping_s)
            wall = self._wall()
            for vehicle, state in self.links.items():
                silent = wall - state.last_heard >= self.settings.lost_after_s
                if silent and vehicle in self.core.vehicles and vehicle not in self.lost:
                    self.lost.add(vehicle)
                    self.feed(ev.VehicleLost(self.now(), vehicle))
            if wall >= self._recovery_ends:
                self._recovery_ends = math.inf
                for vehicle in sorted(self.core.recovering):
                    self._alarm(vehicle, "did not come back after the restart: declared lost")
                    self.feed(ev.VehicleLost(self.now(), vehicle))
            self.store.save_clock(self.now())
            poses = {
                v: [round(p.x, 3), round(p.y, 3), round(p.theta, 3)] for v, p in self.poses.items()
            }
            if poses != last_poses:
                last_poses = poses
                self._write({"t": round(self.now(), 3), "poses": poses})

    # --- views -----------------------------------------------------------------------------
    @property
    def deadlock(self) -> bool:
        busy = [r for r in self.core.vehicles.values() if r.mission is not None]
        stalled = self.now() - self._last_progress > self.settings.stall_s
        return bool(busy) and all(r.held is not None for r in busy) and stalled

    @property
    def collisions(self) -> int:
        return sum(s.contacts for s in self.links.values())

    @property
    def wall_s(self) -> float:
        return self._wall() - self._started_wall


def open_log(path: Path | None, header: dict[str, Any]) -> TextIO | None:
    """Open the run log for appending; a new file starts with the run-log header line that
    replay and report expect (a restarted supervisor appends to the same run)."""
    if path is None:
        return None
    stream = path.open("a", encoding="utf-8", buffering=1)
    if stream.tell() == 0:
        stream.write(json.dumps({"header": "loadmaster-run", **header}) + "\n")
    return stream
