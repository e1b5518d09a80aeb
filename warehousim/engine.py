"""WAREHOUSim's engine: a virtual clock and virtual vehicles driving the supervisor core.

An event heap orders vehicle wake-ups and supervisor timers. Each wake-up turns what a vehicle
passed (node cleared, in front of a node, arrived, lifted, dropped) into core events, and the
core's answers into releases and actions for the vehicles: the same `Supervisor.handle` the
live service calls. Who follows whom on a lane, and what a mark means to the core, come from
the motion layer the live service uses too (`server.core.motion`). The checkers only watch:
they sample the exact motion between events and keep their own lane occupancy.
"""

from __future__ import annotations

import heapq
import math
import time as wallclock
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING, Any

from server.core import commands as cmd
from server.core import events as ev
from server.core.config import SupervisorConfig
from server.core.motion.convoy import Convoy, follow_limit
from server.core.motion.legs import LaneGeometries
from server.core.motion.marks import mark_event
from server.core.records import event_record, output_record
from server.core.settings import SimSettings
from server.core.supervisor import Supervisor
from warehouse.agv import AGV, AgvSpec, Turns, VehicleTiming
from warehouse.arc_turn import fit_arc
from warehouse.model import Warehouse
from warehouse.orders.missions import Mission
from warehousim.checkers import FootprintChecker, LaneOccupancy, LoadingOrderChecker, Violation
from warehousim.lifelong import FleetTotals, TruckLine
from warehousim.track import Track
from warehousim.vehicle import SimVehicle

if TYPE_CHECKING:
    from warehousim.arrivals import Arrival

LogSink = Callable[[dict[str, Any]], None]


@dataclass(frozen=True)
class SimConfig:
    """The settings tree's sections a run uses (`warehousim.runner.sim_config`)."""

    supervisor: SupervisorConfig = field(default_factory=SupervisorConfig)
    timing: VehicleTiming = field(default_factory=VehicleTiming)
    agv: AgvSpec = AGV
    sim: SimSettings = field(default_factory=SimSettings)


@dataclass
class SimOutcome:
    makespan_s: float
    end_s: float
    finished: bool
    deadlock: bool  # nobody could move, or nothing moved for `stall_s`
    deadlock_detail: str  # who was held and why, when the run ended unfinished
    violations: list[Violation]
    min_center_distance_m: float
    wall_s: float
    # the run reached `max_time_s` still making progress: unfinished, but no deadlock
    time_limit: bool


@dataclass(frozen=True)
class SimOrder:
    order_id: str
    groups: tuple[tuple[Mission, ...], ...]


class Engine:
    """Runs `orders` (all known at t = 0) until every vehicle is parked, or, lifelong, the
    `arrivals` (orders released over time, see `warehousim.arrivals`) until `horizon_s`:
    then trucks leave when loaded, the next order for a station waits for it to be free, and
    `window_start` holds the fleet totals at `warmup_s` for steady-state figures."""

    def __init__(
        self,
        warehouse: Warehouse,
        orders: list[SimOrder],
        docks: list[str],
        config: SimConfig | None = None,
        log: LogSink | None = None,
        arrivals: Sequence[Arrival] = (),
        horizon_s: float | None = None,
        warmup_s: float = 0.0,
    ) -> None:
        self.warehouse = warehouse
        self.config = config or SimConfig()
        self.supervisor = Supervisor(warehouse, self.config.supervisor)
        self.orders = orders
        self.log = log
        self.occupancy = LaneOccupancy(warehouse)
        self.footprints = FootprintChecker(self.config.agv)
        self.loading = LoadingOrderChecker()
        self.vehicles: dict[str, SimVehicle] = {}
        self.convoy = Convoy()  # who is on which lane: what the followers follow
        self.geometry = LaneGeometries(warehouse, self.config.agv)
        self.lane_end_s: dict[tuple[str, str], float] = {}  # (vehicle, lane) -> track distance
        self.now = 0.0
        self._heap: list[tuple[float, int, str]] = []
        self._seq = 0
        self._scheduled: dict[str, float] = {}
        self._last_progress = 0.0
        self._next_sample = 0.0
        self._next_pose_log = 0.0
        self.horizon_s = horizon_s
        self.warmup_s = warmup_s
        self._arrivals = deque(sorted(arrivals, key=lambda a: a.at))
        self._pulling_in: list[Arrival] = []  # trucks whose station came free, to release
        self.line = TruckLine()
        self.delivery_times: list[float] = []
        self.window_start: FleetTotals | None = None
        for index, dock in enumerate(docks, start=1):
            self.vehicles[f"agv-{index}"] = self._make_vehicle(f"agv-{index}", dock)

    def _make_vehicle(self, vehicle_id: str, dock: str) -> SimVehicle:
        x, y, heading = self.warehouse.station_pose(dock)
        agv, timing = self.config.agv, self.config.timing
        fit = partial(fit_arc, agv=agv, timing=timing) if timing.turns == Turns.ARC else None
        track = Track((x, y), heading, fit)
        return SimVehicle(vehicle_id, dock, track, self.config.agv, self.config.timing)

    # --- running -----------------------------------------------------------------------
    def run(self) -> SimOutcome:
        started = wallclock.perf_counter()
        for vehicle in self.vehicles.values():
            self._feed(ev.VehicleRegistered(0.0, vehicle.id, vehicle.dock))
        for order in self.orders:
            self.loading.add_order(order.order_id, order.groups)
        self._feed(*(ev.OrderAdded(0.0, o.order_id, o.groups) for o in self.orders))
        self._schedule_lifelong()
        self._reschedule()
        deadlock, timed_out, detail = False, False, ""
        lifelong = self.horizon_s is not None
        while not self._finished() or self._arrivals or (lifelong and self._heap):
            if not self._heap:
                deadlock, detail = True, self._describe_stuck("no vehicle can move")
                break
            at, _, subject = heapq.heappop(self._heap)
            if self._scheduled.get(subject) != at:
                continue
            if self.horizon_s is not None and at > self.horizon_s:
                break
            if at - self._last_progress > self.config.sim.stall_s and not self._finished():
                deadlock, detail = True, self._describe_stuck("no progress")
                break  # first: a stall that outlasts the time limit is still a stall
            if at > self.config.sim.max_time_s:
                timed_out, detail = True, self._describe_stuck("time limit reached")
                break
            self._sample_until(at)
            self.now = at
            self._scheduled.pop(subject, None)
            if subject == "tick":
                self._feed(ev.Tick(at))
            elif subject == "arrival":
                self._arrive(at)
            elif subject == "warmup":
                self._feed(ev.Tick(at))
                self.window_start = FleetTotals.of(self.supervisor.metrics, at)
            else:
                self._wake(self.vehicles[subject])
            self._reschedule()
        if self.horizon_s is not None and not deadlock:
            self._sample_until(self.horizon_s)
            self.now = self.horizon_s
            self._feed(ev.Tick(self.now))
        metrics = self.supervisor.metrics
        violations = (
            self.occupancy.violations + self.footprints.violations + self.loading.violations
        )
        return SimOutcome(
            makespan_s=metrics.makespan_s,
            end_s=self.now,
            finished=self._finished(),
            deadlock=deadlock,
            deadlock_detail=detail,
            violations=violations,
            min_center_distance_m=self.footprints.min_gap_m,
            wall_s=wallclock.perf_counter() - started,
            time_limit=timed_out,
        )

    # --- lifelong ------------------------------------------------------------------------
    def _schedule_lifelong(self) -> None:
        self._next_arrival()
        if self.horizon_s is None:
            return
        if self.warmup_s > 0:
            self._at(self.warmup_s, "warmup")
        else:
            self.window_start = FleetTotals.of(self.supervisor.metrics, 0.0)

    def _next_arrival(self) -> None:
        if self._arrivals:
            self._at(self._arrivals[0].at, "arrival")

    def _arrive(self, now: float) -> None:
        """Release every order due now. Those whose station is free reach the core together
        (one batch), so it plans them together."""
        released = []
        while self._arrivals and self._arrivals[0].at <= now:
            arrival = self._arrivals.popleft()
            if self.line.arrive(arrival):
                released.append(arrival)
        self._release(*released)
        self._next_arrival()

    def _release(self, *arrivals: Arrival) -> None:
        if not arrivals:
            return
        self._last_progress = self.now
        for arrival in arrivals:
            self.loading.add_order(arrival.order.order_id, arrival.order.groups)
        self._feed(*(ev.OrderAdded(self.now, a.order.order_id, a.order.groups) for a in arrivals))

    def _at(self, time: float, subject: str) -> None:
        self._scheduled[subject] = time
        self._push(time, subject)

    def _finished(self) -> bool:
        book = self.supervisor.book
        parked = all(self.supervisor.vehicles[v].phase == "parked" for v in self.vehicles)
        return book.all_done and parked

    def _describe_stuck(self, why: str) -> str:
        held = [
            f"{r.id} at {self.supervisor.position_of(r.id)}: {r.held.reason}"
            for r in self.supervisor.vehicles.values()
            if r.held is not None
        ]
        return f"{why} at t={self.now:.1f}s; " + ("; ".join(held) or "nobody held")

    # --- vehicles ----------------------------------------------------------------------
    def _wake(self, vehicle: SimVehicle) -> None:
        for passed in vehicle.wake(self.now):
            if isinstance(passed, tuple):
                left = self.convoy.passed(vehicle.id, passed)
                if left is not None:
                    self._last_progress = self.now
                    self.occupancy.leave(vehicle.id, left)  # the checker sees it too
                self._feed(mark_event(self.now, vehicle.id, passed))
            elif passed == "lifted":
                self._feed(ev.Lifted(self.now, vehicle.id))
            else:
                self._feed(ev.Dropped(self.now, vehicle.id))

    def _follow_leaders(self) -> None:
        """Keep every follower a slot behind where the vehicle ahead of it on its lane is.

        The leader only ever moves forward, so stopping a slot behind its position now is safe
        whatever it does next; while it moves, the follower looks again every `follow_dt`.
        """
        slot = self.config.agv.slot_m
        for vehicle_id, lane in self.convoy.lane.items():
            follower = self.vehicles[vehicle_id]
            follower.ahead = self.convoy.ahead(vehicle_id, lane)
            leader_id = self.convoy.leader(vehicle_id, lane)
            limit, leader = math.inf, None
            if leader_id is not None:
                leader = self.vehicles[leader_id]
                to_end = self.lane_end_s[(leader.id, lane)] - leader.s(self.now)
                limit = follow_limit(self.lane_end_s[(vehicle_id, lane)] - to_end, slot)
            if abs(limit - follower.leader_limit) > 1e-9:
                follower.leader_limit = limit
                follower.retarget(self.now)
            binding = leader is not None and limit < follower.release_end
            moving = leader is not None and (not leader.settled or leader.turning is not None)
            follower.follow_check = (
                self.now + self.config.sim.follow_dt if binding and moving else None
            )

    def _reschedule(self) -> None:
        self._follow_leaders()
        for vehicle in self.vehicles.values():
            at = vehicle.next_wake(self.now)
            if at is not None and self._scheduled.get(vehicle.id) != at:
                self._scheduled[vehicle.id] = at
                self._push(at, vehicle.id)
            elif at is None:
                self._scheduled.pop(vehicle.id, None)

    def _push(self, at: float, subject: str) -> None:
        self._seq += 1
        heapq.heappush(self._heap, (at, self._seq, subject))

    # --- the core ------------------------------------------------------------------------
    def _feed(self, *events: ev.Event) -> None:
        """Events that happen together go to the core as one batch (`handle_all`)."""
        if self.log:
            for event in events:
                self.log(event_record(event.time, event))
        for output in self.supervisor.handle_all(events):
            if self.log:
                self.log(output_record(self.now, output))
            self._execute(output)
        deadline = self.supervisor.next_deadline()
        if deadline is not None and deadline > self.now and self._scheduled.get("tick") != deadline:
            self._scheduled["tick"] = deadline
            self._push(deadline, "tick")
        if self._pulling_in:  # the next trucks take the stations the last ones left
            pulling_in, self._pulling_in = self._pulling_in, []
            self._release(*pulling_in)

    def _execute(self, output: cmd.Output) -> None:
        match output:
            case cmd.Proceed():
                self._proceed(output)
            case cmd.Lift():
                self.vehicles[output.vehicle].start_action(self.now, "lift")
            case cmd.Drop():
                self.vehicles[output.vehicle].start_action(self.now, "drop")
            case cmd.Delivered():
                self._last_progress = self.now
                self.delivery_times.append(self.now)
                self.loading.delivered(self.now, output.order_id, output.pallet)
            case cmd.OrderCompleted():
                following = self.line.complete(output.order_id, self.now)
                if following is not None:
                    self._pulling_in.append(following)
            case _:
                pass

    def _proceed(self, grant: cmd.Proceed) -> None:
        vehicle = self.vehicles[grant.vehicle]
        if grant.kind == "enter":
            vehicle.release_station(self.now, grant.to)
            return
        assert grant.lane is not None
        self.convoy.enter(vehicle.id, grant.lane)
        self.occupancy.enter(self.now, vehicle.id, grant.lane, grant.to)
        vehicle.release_lane(self.now, self.geometry(grant.lane, grant.via))
        self.lane_end_s[(vehicle.id, grant.lane)] = vehicle.track.length

    # --- sampling ------------------------------------------------------------------------
    def _sample_until(self, until: float) -> None:
        while self._next_sample <= until:
            t = self._next_sample
            poses = {v.id: v.pose(t) for v in self.vehicles.values()}
            self.footprints.check(t, poses)
            if self.log and t >= self._next_pose_log - 1e-9:
                self._next_pose_log = t + self.config.sim.pose_log_dt
                self.log(
                    {
                        "t": round(t, 3),
                        "poses": {k: [round(c, 3) for c in p] for k, p in poses.items()},
                    }
                )
            self._next_sample += self.config.sim.sample_dt / self._arc_substeps(t)

    def _arc_substeps(self, t: float) -> int:
        """How finely to sample the next period: a vehicle on an arc (now or a period on)
        turns at v / r, on a tight arc faster than a spot turn, so the checker looks often
        enough that it turns no more between two looks than a spot turn does."""
        rate = 0.0
        for vehicle in self.vehicles.values():
            for at in (t, t + self.config.sim.sample_dt):
                speed = vehicle.profile.v(at)
                if not speed:
                    continue  # standing still turns at no rate, arc or not: most of a big fleet
                arc = vehicle.track.arc_at(vehicle.s(at))
                if arc is not None:
                    rate = max(rate, speed / arc.radius)
        return max(1, math.ceil(rate / self.config.timing.turn_rate_rad_s - 1e-9))
