"""The live supervisor service: owns the core, the clock, the store and the vehicle adapters.

Thin by design: the order desk turns HTTP bodies into core events, the vehicle adapters turn
vehicle messages into core events and the core's outputs into vehicle commands, the recorder
tells observers (run log, event hub, telemetry) what happened. Every decision stays in
`server.core`. What one event changed is stored before any command it caused goes out. All
methods run in one asyncio loop; nothing here blocks for long (SQLite writes are
sub-millisecond).
"""

from __future__ import annotations

import asyncio
import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO

from protocol import Pose
from runrecord.writer import RecordWriter
from server.adapters import VehicleAdapter, make_adapter
from server.adapters.goto import GoToLinks
from server.clock import SimClock
from server.core import commands as cmd
from server.core import events as ev
from server.core import recovery
from server.core.config import SupervisorConfig
from server.core.settings import LiveSettings, Settings
from server.core.supervisor import Supervisor
from server.docks import DockRegistry
from server.hub import EventHub
from server.lane_monitor import LaneMonitor, LaneViolation
from server.order_desk import OrderDesk
from server.recorder import HubFeed, Note, Recorder, RunLogWriter, TelemetryFeed
from server.releases import Foreign, HeldLane
from server.safety_monitor import Encounter, SafetyMonitor, Severity
from server.store import Delivery, HistoryEntry, Store
from server.telemetry import Telemetry
from warehouse.agv import AGV, AgvSpec
from warehouse.floorplan import Floorplan
from warehouse.model import Warehouse


@dataclass(frozen=True)
class ServiceSettings:
    """The live service's configuration: `derived` builds it from the settings tree (its
    `live` section and the core's `supervisor`) plus what only a deployment knows."""

    live: LiveSettings = field(default_factory=LiveSettings)
    supervisor: SupervisorConfig = field(default_factory=SupervisorConfig)
    vehicle_token: str | Mapping[str, str] | None = None  # one for all, or per vehicle
    api_token: str | None = None
    adapters: tuple[str, ...] = ("goto",)
    mqtt: tuple[str, int] | None = None  # the broker VDA 5050 vehicles use (adapter vda5050)
    vda_interface: str = "uagv"
    map_id: str | None = None  # the mapId in VDA 5050 messages (default: the map's name)

    @classmethod
    def derived(cls, settings: Settings, **deployment: Any) -> ServiceSettings:
        """From the tree; `deployment`: tokens, adapters, broker and map id (never settings,
        so a recorded tree carries no secret)."""
        return cls(settings.live, settings.supervisor, **deployment)


@dataclass
class PoseRecord:
    x: float
    y: float
    theta: float
    speed: float | None
    load: str | None
    wall: float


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
        self.core = Supervisor(warehouse, s.supervisor)
        self.clock = SimClock(s.live.speed, store.clock(), wall)
        self.wall = wall
        self.hub = EventHub()
        self.telemetry = Telemetry()
        self.telemetry.throughput.set_function(
            lambda: self._lifelong_figure("throughput_pallets_per_hour")
        )
        self.telemetry.lead_time_p95.set_function(lambda: self._lifelong_figure("lead_time_p95_s"))
        self.telemetry.orders_open.set_function(lambda: self._lifelong_figure("orders_open"))
        self.recorder = Recorder([HubFeed(self.hub), TelemetryFeed(self.telemetry)])
        if log is not None:
            self.recorder.observers.append(RunLogWriter(log))
        self.desk = OrderDesk(warehouse, store, self.feed, self.now)
        self.docks = DockRegistry(warehouse, store)
        self.poses: dict[str, PoseRecord] = {}
        self.lost: set[str] = set()
        self.monitor = SafetyMonitor(agv)
        self.lane_monitor = LaneMonitor(warehouse)
        self.halted: str | None = None
        """Why the fleet is stopped (an overlap, an operator), or None while it runs."""
        self.adapters: list[VehicleAdapter] = [make_adapter(name, self) for name in s.adapters]
        self._published_at: dict[str, float] = {}
        self._started_wall = wall()
        self._last_progress = self.clock.now()
        self._rearm = asyncio.Event()
        self._tasks: list[asyncio.Task[None]] = []
        self._stored_state = ""
        self._recovery_ends = math.inf
        self._restoring = True
        self._restore()
        self._restoring = False

    @property
    def goto(self) -> GoToLinks:
        """The GoTo adapter (the TCP server's counterpart)."""
        for adapter in self.adapters:
            if isinstance(adapter, GoToLinks):
                return adapter
        raise LookupError("this service runs no GoTo adapter")

    # --- lifecycle -------------------------------------------------------------------------
    async def start(self) -> None:
        for adapter in self.adapters:
            await adapter.start()
        self._tasks = [
            asyncio.create_task(self._timer_loop(), name="supervisor-timers"),
            asyncio.create_task(self._housekeeping_loop(), name="supervisor-housekeeping"),
        ]

    async def stop(self) -> None:
        for adapter in self.adapters:
            adapter.close("supervisor shutting down")
        for task in self._tasks:
            task.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)
        self._tasks = []
        for adapter in self.adapters:
            await adapter.stop()
        self.store.save_clock(self.now())
        self.store.close()

    def now(self) -> float:
        return max(self.clock.now(), self.core.now)

    def _restore(self) -> None:
        """After a restart: the orders, then the core's safety state, then withdrawals (a
        withdrawal leaves the missions vehicles hold alone, so they must be back first)."""
        state = self.store.core_state()  # read first: feeding the orders stores a new one
        withdrawn = self.desk.restore()
        if state is not None:
            recovery.restore(self.core, state)
            for adapter in self.adapters:
                adapter.restored()
            self.lost = set(self.core.vehicles)
            self._recovery_ends = self.wall() + self.settings.live.recovery_grace_s
        for order_id in withdrawn:
            self.feed(ev.OrderWithdrawn(self.now(), order_id))

    # --- what adapters report --------------------------------------------------------------
    def vehicle_lost(self, vehicle: str) -> None:
        if vehicle not in self.lost:
            self.lost.add(vehicle)
            self.feed(ev.VehicleLost(self.now(), vehicle))

    def vehicle_back(self, vehicle: str) -> None:
        """Heard again on the same link (a new link resumes instead)."""
        if vehicle in self.lost:
            self.lost.discard(vehicle)
            self.feed(ev.VehicleBack(self.now(), vehicle))

    def observe_pose(self, vehicle: str, pose: Pose) -> None:
        """A registered vehicle's pose: the views, the safety monitor, the live page."""
        wall = self.wall()
        self.poses[vehicle] = PoseRecord(pose.x, pose.y, pose.theta, pose.speed, pose.load, wall)
        for encounter in self.monitor.observe(vehicle, (pose.x, pose.y, pose.theta), wall):
            self._encountered(encounter)
        for violation in self.lane_monitor.observe(vehicle, (pose.x, pose.y, pose.theta)):
            self._lane_broken(violation)
        self._tell_others(vehicle, pose)
        if (
            wall - self._published_at.get(vehicle, -math.inf)
            >= 1.0 / self.settings.live.pose_stream_hz
        ):
            self._published_at[vehicle] = wall
            self.recorder.note(
                Note.POSE,
                self.now(),
                vehicle=vehicle,
                x=pose.x,
                y=pose.y,
                theta=pose.theta,
                load=pose.load,
            )

    def connections_changed(self) -> None:
        self.telemetry.vehicles_connected.set(self.connected_count)

    @property
    def connected_count(self) -> int:
        return sum(adapter.linked_count for adapter in self.adapters)

    def progressed(self) -> None:
        """A vehicle finished something: the deadlock guess starts counting again."""
        self._last_progress = self.now()

    def alarm(self, vehicle: str, reason: str) -> None:
        self.recorder.note(Note.ALARM, self.now(), vehicle=vehicle, reason=reason)

    def release_dock(self, vehicle: str) -> str:
        """Free the dock a vehicle claimed (a bogus id, a vehicle taken out of the fleet).
        KeyError: it has none; ValueError: it is connected, or the core still counts on it."""
        if vehicle not in self.docks.owners:
            raise KeyError(vehicle)
        if any(adapter.is_linked(vehicle) for adapter in self.adapters):
            raise ValueError(f"{vehicle} is connected; it must leave before its dock is freed")
        if vehicle in self.core.vehicles:
            raise ValueError(f"{vehicle} is part of the fleet; its dock cannot be freed")
        return self.docks.release(vehicle)

    # --- safety ----------------------------------------------------------------------------
    def _encountered(self, encounter: Encounter) -> None:
        a, b = encounter.vehicles
        what = "overlap" if encounter.severity is Severity.OVERLAP else "come within"
        x, y = encounter.at
        reason = f"{a} and {b} {what} {abs(encounter.gap_m):.2f} m at {x:.2f}, {y:.2f}"
        self.recorder.note(
            Note.ENCOUNTER,
            self.now(),
            severity=str(encounter.severity),
            vehicles=[a, b],
            gap_m=round(encounter.gap_m, 3),
        )
        self.alarm(a, reason)
        if encounter.severity is Severity.OVERLAP and self.settings.live.stop_on_overlap:
            self.halt(f"safety monitor: {reason}")

    def _lane_broken(self, violation: LaneViolation) -> None:
        """Reported, not acted on: the footprint monitor stops the fleet if it comes to that."""
        self.recorder.note(
            Note.LANE, self.now(), lane=violation.lane, vehicles=list(violation.vehicles)
        )
        self.alarm(violation.vehicles[0], violation.reason)

    def halt(self, reason: str) -> None:
        """Stop every vehicle now and send nothing more until `resume_fleet`. The core goes on
        deciding; what it grants meanwhile is released when the fleet resumes."""
        if self.halted is not None:
            return
        self.halted = reason
        self.recorder.note(Note.HALTED, self.now(), reason=reason)
        for adapter in self.adapters:
            adapter.halt()

    def resume_fleet(self) -> None:
        """Go on after a halt: each vehicle is released its grant again, as after a
        reconnect."""
        if self.halted is None:
            return
        self.halted = None
        self.recorder.note(Note.RESUMED, self.now())
        for adapter in self.adapters:
            adapter.resume()

    # --- the core --------------------------------------------------------------------------
    def feed(self, event: ev.Event) -> None:
        """One event for the core. An adapter stamps a batch of events with the time it read
        them; if handling one of them fed others first (a follower's marks), the clock has moved
        on: the rest happen now, not in the past the core refuses."""
        if event.time < self.core.now:
            event = replace(event, time=self.core.now)
        with self.telemetry.event_seconds.time():
            self._feed(event)

    def _feed(self, event: ev.Event) -> None:
        outputs = self.core.handle(event)
        self._commit(event, outputs)
        self.recorder.event(event)
        for output in outputs:
            self.recorder.output(self.core.now, output)
            self._execute(output)
        if isinstance(event, ev.Cleared | ev.Arrived):
            # after this event's own outputs: what the others do about it (a follower moved
            # up, its marks fed) comes after, in the core's order, never in the middle
            self._tell_others(event.vehicle, event)
        self.telemetry.decisions.set(self.core.metrics.decisions)
        self._rearm.set()

    def _lifelong_figure(self, key: str) -> float:
        """For /metrics, read when scraped: the same figure /status shows now."""
        return float(self.core.metrics.lifelong(self.core.now)[key] or 0.0)

    def _commit(self, event: ev.Event, outputs: list[cmd.Output]) -> None:
        """Store what the event changed before any command it caused goes out, so the store
        always knows at least what the vehicles were told. Nothing is stored while the service
        restores itself: until then the store keeps the state it is restored from (feeding the
        stored orders to an empty core would store a fleet of none, and a second kill before
        the vehicles are back would forget them)."""
        if self._restoring:
            return
        now = self.core.now
        history: list[HistoryEntry] = []
        deliveries: list[Delivery] = []
        if isinstance(event, ev.Lifted):  # the lifting vehicle's mission is its own now
            mission = self.core.vehicles[event.vehicle].mission
            lifted = mission.id if mission is not None else None
            history.append(HistoryEntry(now, "lifted", event.vehicle, lifted))
        for output in outputs:
            if isinstance(output, cmd.MissionAssigned):
                history.append(HistoryEntry(now, "assigned", output.vehicle, output.mission))
            elif isinstance(output, cmd.Delivered):
                history.append(HistoryEntry(now, "delivered", output.vehicle, output.mission))
                deliveries.append(
                    Delivery(output.mission, output.order_id, output.vehicle, now, output.sequence)
                )
        state = recovery.snapshot(self.core)
        now = state.pop("now")  # time alone is no change worth a write
        text = json.dumps(state, sort_keys=True)
        changed = text != self._stored_state
        self._stored_state = text
        if changed or history or deliveries:
            self.store.commit_change(
                {**state, "now": now} if changed else None, history, deliveries
            )

    def _execute(self, output: cmd.Output) -> None:
        vehicle = getattr(output, "vehicle", None)
        for adapter in self.adapters:
            if vehicle is not None and adapter.owns(vehicle):
                adapter.execute(output)
        if isinstance(output, cmd.Proceed):
            self._tell_others(output.vehicle, output)

    def _tell_others(self, vehicle: str, happening: Foreign) -> None:
        """A mixed fleet shares lanes: each adapter hears of the other adapters' vehicles."""
        if len(self.adapters) > 1:
            for adapter in self.adapters:
                if not adapter.owns(vehicle):
                    adapter.observe_foreign(vehicle, happening)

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
        """Lost vehicles, the end of recovery, the stored clock and the pose log."""
        last_poses: dict[str, list[float]] = {}
        while True:
            await asyncio.sleep(self.settings.live.housekeeping_s)
            wall = self.wall()
            for adapter in self.adapters:
                adapter.check_silence(wall)
            if wall >= self._recovery_ends:
                self._recovery_ends = math.inf
                for vehicle in sorted(self.core.recovering):
                    self.alarm(vehicle, "did not come back after the restart: declared lost")
                    self.feed(ev.VehicleLost(self.now(), vehicle))
            self.store.save_clock(self.now())
            poses = {
                v: [round(p.x, 3), round(p.y, 3), round(p.theta, 3)] for v, p in self.poses.items()
            }
            if poses != last_poses:
                last_poses = poses
                self.recorder.note(Note.POSES, self.now(), poses=poses)

    # --- views -----------------------------------------------------------------------------
    def lanes_of(self, vehicle: str) -> list[HeldLane]:
        for adapter in self.adapters:
            if adapter.owns(vehicle):
                return adapter.lanes_of(vehicle)
        return []

    @property
    def deadlock(self) -> bool:
        busy = [r for r in self.core.vehicles.values() if r.mission is not None]
        stalled = self.now() - self._last_progress > self.settings.live.stall_s
        return bool(busy) and all(r.held is not None for r in busy) and stalled

    @property
    def collisions(self) -> int:
        """Wall contacts the vehicles report (their physics sees only walls)."""
        return sum(adapter.wall_contacts for adapter in self.adapters)

    def linked(self, vehicle: str) -> bool:
        return any(adapter.is_linked(vehicle) for adapter in self.adapters)

    @property
    def known_vehicles(self) -> set[str]:
        """Vehicles in the core and those connected but not registered yet."""
        known = set(self.core.vehicles)
        for adapter in self.adapters:
            known |= adapter.known
        return known

    @property
    def wall_s(self) -> float:
        return self.wall() - self._started_wall


def open_log(path: Path | None, header: dict[str, Any]) -> TextIO | None:
    """Open the run log for appending; a new file starts with the run-log header line that
    replay and report expect (a restarted supervisor appends to the same run)."""
    if path is None:
        return None
    stream = path.open("a", encoding="utf-8", buffering=1)
    if stream.tell() == 0:
        RecordWriter(stream).header(**header)
    return stream
