"""The supervisor: a pure state machine from events to commands (sans-I/O).

`handle(event)` applies one event stamped with simulation time and returns what follows from
it: grants (`Proceed`), `Lift`/`Drop`, and notices for logs and views. It never sleeps, reads a
clock or touches a socket, so WAREHOUSim and the live service run exactly the same decisions.

Each call runs the same cycle: apply the event, fire due timers, assign missions to idle
vehicles (planner), find safe routes for vehicles that need one (router + policy), then decide
every waiting vehicle's next move (policy), oldest request first.

Pipelined loading (`pipeline_depth` > 0): vehicles left idle by a truck's current stop group
may fetch pallets of the groups behind it, but a pallet is dropped only once every earlier
group is delivered (`MissionBook.may_drop`; `_drop` is the one place a Drop is sent), and it
heads for the truck only then, or while the last earlier pallet is being dropped there (the
truck station holds one vehicle at a time). Until then its vehicle is `WAITING_TO_DROP`: its
claim runs to its own dock, which nobody else ever needs, so the safety model's "everybody can
finish" stays true; it lingers at the loading station only while no other vehicle's route or
mission names that station, i.e. while it is in nobody's way. Once its gate opens it takes a
new route to the truck from wherever it is.

A new order replans the vehicles still on their way to a pallet together with the new missions
(`_release_unlifted`), so orders that arrive one after another are planned as if together.

Besides the policy's abstract state the supervisor keeps two transient physical locks that can
delay but never deadlock: the node a vehicle is crossing (or the station it is leaving), and the
lane its tail is still on, both freed by `Cleared`.

After a restart (`server.core.recovery.restore`) the supervisor grants, plans and routes
nothing while any vehicle that holds lanes is `recovering`: each must resume (its pose checked
against its claim by the shell), be found misplaced, or be declared lost first. A missing grant
only costs time; a grant made against a fleet state nobody has confirmed could cost a collision.
"""

from __future__ import annotations

import heapq
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from server.core import commands as cmd
from server.core import events as ev
from server.core.config import SupervisorConfig
from server.core.metrics import FleetMetrics
from server.core.missions import MissionBook
from server.core.phases import Phase, check_transition
from server.core.planning import AssignmentProblem, MissionSlot, VehicleSlot, make_planner
from server.core.planning import planner_parameters as _planner_parameters
from server.core.routing import Route, Router
from server.core.scheduling.fleet_state import AtStation, FleetState, OnLane, Position, node_of
from server.core.scheduling.policies import Verdict, make_policy
from warehouse.model import NodeKind, Warehouse
from warehouse.orders.missions import Mission


@dataclass
class VehicleRecord:
    id: str
    dock: str
    phase: Phase = Phase.PARKED
    mission: Mission | None = None
    carrying: str | None = None
    ready: bool = False  # waiting at a node for the next grant
    ready_since: float = 0.0
    busy: bool = False  # lifting or dropping
    needs_route: bool = False
    held: Verdict | None = None
    held_since: float | None = None
    lost_since: float | None = None
    lifted_pallet: bool = False  # the mission's pallet was taken from the loading station
    fault: str | None = None  # why it is held whatever the policy says (misplaced)

    def enter(self, phase: Phase) -> None:
        """Change phase; ValueError for a change `server.core.phases.TRANSITIONS` lacks."""
        self.phase = check_transition(self.id, self.phase, phase)

    @property
    def goal(self) -> str:
        if self.phase in (Phase.TO_PICKUP, Phase.LOADING) and self.mission:
            return self.mission.loading_station
        if self.phase in (Phase.TO_DROP, Phase.UNLOADING) and self.mission:
            return self.mission.truck
        return self.dock


class TimerKind(StrEnum):
    PALLET = "pallet"  # a loading station has its next pallet ready
    LOST = "lost"  # a lost vehicle's mission goes back to the pool


@dataclass(order=True)
class Timer:
    time: float
    seq: int
    kind: TimerKind = field(compare=False)
    subject: str = field(compare=False)


class Supervisor:
    def __init__(self, warehouse: Warehouse, config: SupervisorConfig | None = None) -> None:
        self.warehouse = warehouse
        self.config = config or SupervisorConfig()
        if self.config.pipeline_depth < 0:
            raise ValueError(f"pipeline_depth must be >= 0, got {self.config.pipeline_depth}")
        self.router = Router(warehouse, k=self.config.k_routes)
        self.policy = make_policy(self.config.policy)
        self.planner = make_planner(
            self.config.planner, seed=self.config.seed, **self.config.planner_params
        )
        self.fleet = FleetState.build(warehouse, {}, {})
        self.vehicles: dict[str, VehicleRecord] = {}
        self.book = MissionBook()
        self.metrics = FleetMetrics()
        self.now = 0.0
        self.pallet_ready: dict[str, bool] = {n.id: True for n in warehouse.loading_stations}
        self.node_locks: dict[str, str] = {}  # node -> vehicle crossing it / leaving it
        self.tails: dict[str, tuple[str, str]] = {}  # vehicle -> (lane its tail is on, node)
        self._timers: list[Timer] = []
        self._timer_seq = 0
        self._out: list[cmd.Output] = []
        self._unproductive_plans: dict[int, object] = {}  # lead -> last fruitless question
        self._verdicts_for: FleetState | None = None
        self._verdicts: dict[str, Verdict] = {}
        self._replan_due = False  # an order came or a mission was handed over: replan unlifted
        self.recovering: set[str] = set()
        """Restored vehicles holding lanes whose real position nobody has confirmed yet."""

    # --- public ------------------------------------------------------------------------
    def handle(self, event: ev.Event) -> list[cmd.Output]:
        return self.handle_all((event,))

    def handle_all(self, events: Sequence[ev.Event]) -> list[cmd.Output]:
        """Events that happen together (orders posted at once, a fleet starting up), applied in
        turn and then decided on once, so the plan sees all of them."""
        for event in events:
            if event.time < self.now:
                raise ValueError(
                    f"event at {event.time} is older than the supervisor clock {self.now}"
                )
            self._advance_clock(event.time)
            self._apply(event)
        self._open_drop_gates()
        self._fire_timers()
        if not self.recovering:
            self._assign_missions()
            self._route_vehicles()
            self._decide_moves()
        out, self._out = self._out, []
        return out

    @property
    def timers(self) -> list[Timer]:
        """Pending timers, soonest first (what a snapshot must keep)."""
        return sorted(self._timers)

    def start_timer(self, time: float, kind: TimerKind, subject: str) -> None:
        """Arm a timer (a restored one)."""
        self._start_timer(time, kind, subject)

    def next_deadline(self) -> float | None:
        """When the next timer fires: a shell must send a Tick by then."""
        return self._timers[0].time if self._timers else None

    @property
    def parameters(self) -> dict[str, Any]:
        """Everything needed to reproduce a run's decisions."""
        return {
            "planner": _planner_parameters(self.planner),
            "policy": self.policy.name,
            "seed": self.config.seed,
            **self.config.recorded(),
        }

    def position_of(self, vehicle: str) -> Position:
        if vehicle in self.fleet.positions:
            return self.fleet.positions[vehicle]
        return AtStation(self.vehicles[vehicle].dock)

    def route_of(self, vehicle: str) -> Route:
        return tuple(self.fleet.paths.get(vehicle, (self.vehicles[vehicle].dock,)))

    # --- events ------------------------------------------------------------------------
    def _apply(self, event: ev.Event) -> None:
        match event:
            case ev.OrderAdded():
                self.book.add(event.order_id, event.groups, event.delivered)
                self.metrics.order_arrived(event.order_id, self.now)
                self._replan_due = True
            case ev.OrderWithdrawn():
                self.book.withdraw(event.order_id, self._missions_held())
            case ev.VehicleRegistered():
                self._register(event)
            case ev.InFront():
                self._on_in_front(event.vehicle)
            case ev.Cleared():
                self._on_cleared(event.vehicle, event.node)
            case ev.Arrived():
                self._on_arrived(event.vehicle, event.station)
            case ev.Lifted():
                self._on_lifted(event.vehicle)
            case ev.Dropped():
                self._on_dropped(event.vehicle)
            case ev.VehicleLost():
                self._on_lost(event.vehicle)
            case ev.VehicleBack():
                record = self.vehicles[event.vehicle]
                if record.fault is None and event.vehicle not in self.recovering:
                    record.lost_since = None
            case ev.VehicleResumed():
                self._on_resumed(self.vehicles[event.vehicle], event.load)
            case ev.VehicleMisplaced():
                self._on_misplaced(self.vehicles[event.vehicle], event.reason)
            case ev.Tick():
                pass

    def _register(self, event: ev.VehicleRegistered) -> None:
        if event.vehicle in self.vehicles:
            raise ValueError(f"vehicle {event.vehicle} is registered already")
        if self.warehouse.nodes[event.dock].kind != NodeKind.DOCK:
            raise ValueError(f"{event.dock} is not a dock")
        if any(v.dock == event.dock for v in self.vehicles.values()):
            raise ValueError(f"dock {event.dock} belongs to another vehicle")
        out_on_the_floor = event.position is not None and event.position != AtStation(event.dock)
        if out_on_the_floor:
            assert event.position is not None
            path = self.router.shortest_path(node_of(event.position), event.dock)
            candidate = self.fleet.with_path(event.vehicle, path, event.position)
            try:
                candidate.check()
            except ValueError as error:
                raise ValueError(
                    f"{event.vehicle} cannot stand at {event.position}: {error}"
                ) from None
            self.fleet = candidate
        record = VehicleRecord(event.vehicle, event.dock)
        self.vehicles[event.vehicle] = record
        self.metrics.add_vehicle(event.vehicle)
        if out_on_the_floor:
            record.enter(Phase.HOMING)
            record.ready = isinstance(event.position, AtStation)
            self.metrics.parked(event.vehicle, False)
        if event.mission is not None:
            mission = self.book.mission(event.mission)
            record.mission, record.needs_route = mission, True
            if not event.carrying:
                record.enter(Phase.TO_PICKUP)
            else:
                self._enter_carrying(record, mission)
            record.carrying = mission.pallet if event.carrying else None
            record.lifted_pallet = event.carrying

    def _on_in_front(self, vehicle: str) -> None:
        record = self.vehicles[vehicle]
        if not record.ready:
            record.ready, record.ready_since = True, self.now

    def _on_cleared(self, vehicle: str, node: str) -> None:
        if self.node_locks.get(node) == vehicle:
            del self.node_locks[node]
        tail = self.tails.get(vehicle)
        if tail is not None and tail[1] == node:
            del self.tails[vehicle]

    def _on_arrived(self, vehicle: str, station: str) -> None:
        record = self.vehicles[vehicle]
        self.tails.pop(vehicle, None)
        if self.fleet.positions.get(vehicle) != AtStation(station):
            raise ValueError(f"{vehicle} reports arrival at {station} but was not sent there")
        if (
            record.mission
            and station == record.mission.loading_station
            and record.phase == Phase.TO_PICKUP
        ):
            record.enter(Phase.LOADING)
            self._try_lift(record)
        elif record.mission and station == record.mission.truck and record.phase == Phase.TO_DROP:
            record.enter(Phase.UNLOADING)
            self._drop(record)
        elif station == record.dock and self.fleet.is_finished(vehicle) and record.mission is None:
            self._park(record)
        else:
            record.ready, record.ready_since = True, self.now

    def _try_lift(self, record: VehicleRecord) -> None:
        assert record.mission is not None
        station = record.mission.loading_station
        if not self.pallet_ready[station]:
            return
        self.pallet_ready[station] = False
        self._start_timer(self.now + self.config.pallet_respawn_s, TimerKind.PALLET, station)
        record.busy, record.lifted_pallet = True, True
        self._out.append(cmd.Lift(record.id, station))

    def _on_lifted(self, vehicle: str) -> None:
        record = self.vehicles[vehicle]
        assert record.mission is not None
        record.busy, record.carrying = False, record.mission.pallet
        self._enter_carrying(record, record.mission)
        record.needs_route = True
        record.ready, record.ready_since = True, self.now

    def _enter_carrying(self, record: VehicleRecord, mission: Mission) -> None:
        """With the pallet on board: to the truck, or wait while an earlier group is out."""
        if self._may_head_for_truck(mission):
            record.enter(Phase.TO_DROP)
        else:
            record.enter(Phase.WAITING_TO_DROP)
            self._out.append(cmd.WaitingToDrop(record.id, mission.id))

    def _may_head_for_truck(self, mission: Mission) -> bool:
        """Every earlier group is delivered, but for a pallet being dropped at the truck now:
        the truck station holds one vehicle, which leaves it only once its drop is done, so
        this vehicle still drops after it (`_drop` checks)."""
        earlier = self.book.earlier_open(mission.id)
        if not earlier:
            return True
        dropping = {
            r.mission.id
            for r in self.vehicles.values()
            if r.phase is Phase.UNLOADING
            and r.busy
            and r.mission
            and r.mission.truck == mission.truck
        }
        return earlier <= dropping

    def _open_drop_gates(self) -> None:
        """Vehicles whose pallet's earlier groups are all delivered now head for the truck."""
        for record in self.vehicles.values():
            mission = record.mission
            if mission is None or record.phase is not Phase.WAITING_TO_DROP:
                continue
            if self._may_head_for_truck(mission):
                record.enter(Phase.TO_DROP)
                record.needs_route = True
                self._out.append(cmd.DropReleased(record.id, mission.id))

    def _drop(self, record: VehicleRecord) -> None:
        """The only place a Drop is sent: never before the earlier groups are delivered."""
        mission = record.mission
        assert mission is not None
        if not self.book.may_drop(mission.id):
            raise RuntimeError(f"{record.id} would drop {mission.id} before its earlier groups")
        record.busy = True
        self._out.append(cmd.Drop(record.id, mission.truck))

    def _on_dropped(self, vehicle: str) -> None:
        record = self.vehicles[vehicle]
        mission = record.mission
        assert mission is not None
        delivery = self.book.deliver(mission.id)
        self.metrics.delivered(self.now, delivery.in_order)
        self._out.append(
            cmd.Delivered(
                vehicle,
                mission.id,
                mission.order_id,
                mission.truck,
                mission.pallet,
                mission.stop,
                delivery.sequence,
                delivery.in_order,
            )
        )
        if delivery.order_done:
            self._out.append(cmd.OrderCompleted(mission.order_id))
            self.metrics.order_completed(mission.order_id, self.now)
        record.busy, record.carrying, record.mission = False, None, None
        record.enter(Phase.HOMING)
        record.lifted_pallet = False
        record.ready, record.ready_since = True, self.now

    def _on_lost(self, vehicle: str) -> None:
        record = self.vehicles[vehicle]
        self.recovering.discard(vehicle)
        if record.lost_since is None:
            record.lost_since = self.now
        if record.mission is not None and not record.lifted_pallet:
            self._start_timer(self.now + self.config.lost_reassign_s, TimerKind.LOST, vehicle)

    def _on_resumed(self, record: VehicleRecord, load: str | None) -> None:
        """Settle what happened to the vehicle's load while nobody listened."""
        self.recovering.discard(record.id)
        record.lost_since, record.fault = None, None
        mission = record.mission
        if record.phase == Phase.LOADING and record.busy and mission is not None:
            if load is not None:
                self._on_lifted(record.id)
            else:
                self._out.append(cmd.Lift(record.id, mission.loading_station))
        elif record.phase == Phase.UNLOADING and record.busy and mission is not None:
            if load is None:
                self._on_dropped(record.id)
            else:
                self._drop(record)
        elif record.carrying is not None and load is None:
            self.metrics.mission_handed_over(True)
            record.mission, record.carrying, record.lifted_pallet = None, None, False
            record.enter(Phase.HOMING)
            record.needs_route = True
        elif record.carrying is None and load is not None:
            self._on_misplaced(record, f"reports pallet {load} on board but should carry none")

    def _on_misplaced(self, record: VehicleRecord, reason: str) -> None:
        self.recovering.discard(record.id)
        record.fault = reason
        if record.lost_since is None:
            record.lost_since = self.now
        self._out.append(cmd.Hold(record.id, node_of(self.position_of(record.id)), reason))

    def _park(self, record: VehicleRecord) -> None:
        self.fleet = self.fleet.without(record.id)
        record.enter(Phase.PARKED)
        record.ready = False
        self.metrics.parked(record.id, True)
        self._out.append(cmd.Parked(record.id, record.dock))

    # --- timers ------------------------------------------------------------------------
    def _start_timer(self, time: float, kind: TimerKind, subject: str) -> None:
        self._timer_seq += 1
        heapq.heappush(self._timers, Timer(time, self._timer_seq, kind, subject))

    def _fire_timers(self) -> None:
        while self._timers and self._timers[0].time <= self.now:
            timer = heapq.heappop(self._timers)
            if timer.kind is TimerKind.PALLET:
                self.pallet_ready[timer.subject] = True
                for record in self._waiting_for_pallet(timer.subject):
                    self._try_lift(record)
                    break
            elif timer.kind is TimerKind.LOST:
                self._hand_over_mission(self.vehicles[timer.subject])

    def _waiting_for_pallet(self, station: str) -> Iterator[VehicleRecord]:
        for record in self.vehicles.values():
            mission = record.mission
            loading_here = mission is not None and mission.loading_station == station
            if record.phase == Phase.LOADING and not record.busy and loading_here:
                yield record

    def _hand_over_mission(self, record: VehicleRecord) -> None:
        """A vehicle lost for too long gives back a mission it has not lifted a pallet for; a
        pallet on board stays with its vehicle, which delivers it when it is back."""
        if record.lost_since is None or record.mission is None or record.lifted_pallet:
            return
        self.metrics.mission_handed_over(False)
        record.mission, record.carrying = None, None
        record.enter(Phase.HOMING)
        record.needs_route = True
        self._replan_due = True  # a vehicle fetching a later group's pallet may take it

    def _advance_clock(self, time: float) -> None:
        for record in self.vehicles.values():
            if record.held_since is not None:
                self.metrics.waited(record.id, time - self.now)
            elif record.phase is Phase.WAITING_TO_DROP:
                self.metrics.gated(record.id, time - self.now)
        self.metrics.advance(self.now, time)
        self.now = time

    # --- planning ----------------------------------------------------------------------
    def _available(self, record: VehicleRecord) -> bool:
        return record.mission is None and record.lost_since is None

    def _assign_missions(self) -> None:
        """Offer every truck's current group first; pipelined, then each later group in turn
        to the vehicles still idle."""
        released = self._release_unlifted() if self._replan_due else {}
        self._replan_due = False
        taken = self._missions_held()
        for lead in range(self.config.pipeline_depth + 1):
            if not any(self._available(r) for r in self.vehicles.values()):
                break
            open_missions = [m for m in self.book.missions_at_lead(lead) if m.id not in taken]
            if open_missions:
                self._assign(lead, open_missions)
        self._settle_released(released)

    def _assign(self, lead: int, open_missions: list[Mission]) -> None:
        """One planner question: `open_missions` (all `lead` groups behind their truck's
        current one) for the idle vehicles. A busy vehicle takes part only with a mission no
        further behind, so a mission is never kept back for a vehicle that waits for it."""
        slots = tuple(
            VehicleSlot(r.id, self._start_node(r), self._available(r))
            for r in sorted(self.vehicles.values(), key=lambda r: r.id)
            if r.lost_since is None and self._takes_part(r, lead)
        )
        problem = AssignmentProblem(
            vehicles=slots,
            missions=tuple(MissionSlot(m.id, m.loading_station, m.truck) for m in open_missions),
            distance=self.router.distance,
            path=self.router.shortest_path,
            **self._bound(),
        )
        bound = (tuple(sorted(problem.bound_for.items())), tuple(sorted(problem.bound_to.items())))
        key = (slots, problem.missions, bound)
        if key == self._unproductive_plans.get(lead):
            return  # same question as last time, and the planner kept every mission back
        by_id = {m.id: m for m in open_missions}
        decision = self.planner.assign(problem)
        if decision:
            self._unproductive_plans.pop(lead, None)
        else:
            self._unproductive_plans[lead] = key
        for vehicle, mission_id in sorted(decision.items()):
            record = self.vehicles[vehicle]
            record.mission, record.needs_route = by_id[mission_id], True
            record.enter(Phase.TO_PICKUP)

    def _release_unlifted(self) -> dict[str, tuple[Mission, bool]]:
        """A new order, or a mission handed over: the vehicles still on their way to a pallet
        give their missions back for this plan, so the planner answers as if it had known the
        new missions when it gave them out (a current group's before later ones). A pallet
        being lifted or lifted stays with its vehicle. Returns vehicle -> (the mission it gave
        back, whether it still needed a route)."""
        released: dict[str, tuple[Mission, bool]] = {}
        for record in self.vehicles.values():
            if record.phase is Phase.TO_PICKUP and record.lost_since is None and record.mission:
                released[record.id] = (record.mission, record.needs_route)
                record.mission = None
        return released

    def _settle_released(self, released: dict[str, tuple[Mission, bool]]) -> None:
        """Keep the new plan's answer where it differs; a vehicle it gave the same mission, or
        none while its mission is still free, carries on as it was."""
        held = self._missions_held()
        for vehicle, (mission, needed_route) in sorted(released.items()):
            record = self.vehicles[vehicle]
            if record.mission is None and mission.id not in held:
                record.mission = mission
            if record.mission is not None and record.mission.id == mission.id:
                record.needs_route = needed_route
            elif record.mission is None:
                record.enter(Phase.HOMING)
                record.needs_route = True

    def _bound(self) -> dict[str, Counter[str]]:
        """The vehicles with a mission (lost ones not counted: they may never come) by the
        loading station whose pallet is not yet on board (on their way there or lifting:
        `lifted_pallet` is set when the lift starts) and by the truck they drive to."""
        under_way = [
            (r, r.mission)
            for r in self.vehicles.values()
            if r.mission is not None and r.lost_since is None
        ]
        return {
            "bound_for": Counter(m.loading_station for r, m in under_way if r.carrying is None),
            "bound_to": Counter(m.truck for _, m in under_way),
        }

    def _takes_part(self, record: VehicleRecord, lead: int) -> bool:
        """Does `record` take part in the planner question about the group `lead` behind?

        Idle vehicles always. A busy one takes part with the end of its mission (so a mission
        it is best placed for is kept for it) only if that mission is no further behind, so a
        mission is never kept for a vehicle that waits for it; and, pipelined, only in the
        deepest question: a vehicle idle now should rather take an earlier group's mission
        than a later one while the earlier is kept for somebody busy (measured with
        bench.pipelining: S3 at depth 1 396 s keeping earlier missions back, 358 s not)."""
        if record.mission is None:
            return True
        if lead < self.config.pipeline_depth:
            return False
        return self.book.lead(record.mission.id) <= lead

    def _missions_held(self) -> set[str]:
        return {r.mission.id for r in self.vehicles.values() if r.mission}

    def _start_node(self, record: VehicleRecord) -> str:
        if record.mission is not None:
            return record.mission.truck
        if record.id in self.fleet.paths:
            return self.fleet.head(record.id)
        return record.dock

    # --- routing -----------------------------------------------------------------------
    def _route_vehicles(self) -> None:
        for record in sorted(self.vehicles.values(), key=lambda r: r.id):
            if record.needs_route and not record.busy and record.lost_since is None:
                self._route(record)

    def _route(self, record: VehicleRecord) -> None:
        position = self.position_of(record.id)
        head = node_of(position)
        for route in self.router.each_candidate(head, record.goal, record.dock):
            candidate = self.fleet.with_path(record.id, route, position)
            verdict = self.policy.admits_state(candidate, record.id)
            self.metrics.decision()
            if verdict.allowed:
                was_parked = record.id not in self.fleet.positions
                self.fleet = candidate
                record.needs_route = False
                if was_parked:
                    record.ready, record.ready_since = True, self.now
                    self.metrics.parked(record.id, False)
                if record.mission is not None and record.phase == Phase.TO_PICKUP:
                    self._out.append(cmd.MissionAssigned(record.id, record.mission.id, route))
                else:
                    self._out.append(cmd.Rerouted(record.id, route))
                return

    # --- scheduling --------------------------------------------------------------------
    def _decide_moves(self) -> None:
        # a vehicle still clearing the node or lane behind it asks too early: it waits
        clearing = set(self.tails) | set(self.node_locks.values())
        ready = [
            r
            for r in self.vehicles.values()
            if r.ready
            and not r.busy
            and r.id in self.fleet.positions
            and r.lost_since is None
            and r.fault is None
            and r.id not in clearing
        ]
        lingering = self._lingering(ready)
        waiting = [r for r in ready if r.id not in lingering]
        for record in sorted(waiting, key=lambda r: (r.ready_since, r.id)):
            if self.fleet.next_step(record.id) is None:
                continue
            verdict = self._transient_verdict(record.id)
            if verdict.allowed:
                verdict = self._policy_verdict(record.id)
            if verdict.allowed:
                self._grant(record, verdict)
            else:
                self._hold(record, verdict)

    def _lingering(self, records: list[VehicleRecord]) -> set[str]:
        """Those of `records` that linger: each waiting to drop stays at the loading station it
        lifted at while no other vehicle's route or mission names that station. Stations are
        leaves, so then nobody waits for it (it is in nobody's way in the Banker's sense) and
        its standing still changes nothing the policy relies on; once somebody needs the
        station it drives off along its claim, to its own dock. One pass over the fleet finds
        who names which of those stations, not one pass per vehicle that waits."""
        waiting_at: dict[str, str] = {}  # loading station -> the vehicle waiting to drop there
        for record in records:
            position = self.fleet.positions.get(record.id)
            if (
                record.phase is Phase.WAITING_TO_DROP
                and isinstance(position, AtStation)
                and self.warehouse.nodes[position.node].kind is NodeKind.LOADING
            ):
                waiting_at[position.node] = record.id
        if not waiting_at:
            return set()
        needed: set[str] = set()
        for other in self.vehicles.values():
            path = self.fleet.paths.get(other.id)
            named = set(self.warehouse.path_resources(path)[1]) if path else set()
            if other.phase in (Phase.TO_PICKUP, Phase.LOADING) and other.mission:
                named.add(other.mission.loading_station)
            needed.update(s for s in named & waiting_at.keys() if waiting_at[s] != other.id)
        return {vehicle for station, vehicle in waiting_at.items() if station not in needed}

    def _policy_verdict(self, vehicle: str) -> Verdict:
        """The policy's answer, remembered until the fleet state changes (it is a pure function
        of the state, and most events leave the state as it was)."""
        if self._verdicts_for is not self.fleet:
            self._verdicts_for, self._verdicts = self.fleet, {}
        if vehicle not in self._verdicts:
            self._verdicts[vehicle] = self.policy.admits_move(self.fleet, vehicle)
        return self._verdicts[vehicle]

    def _transient_verdict(self, vehicle: str) -> Verdict:
        """The physical locks the policy does not model: nodes being crossed, tails on lanes."""
        position = self.fleet.positions[vehicle]
        target = self.fleet.next_step(vehicle)
        crossing = target.node if isinstance(target, AtStation) else node_of(position)
        holder = self.node_locks.get(crossing)
        if holder is not None and holder != vehicle:
            return Verdict(False, f"{crossing} is being cleared by {holder}")
        if isinstance(target, OnLane):
            lane = self.warehouse.lanes[target.lane]
            tails = [v for v, (on, _) in self.tails.items() if on == target.lane and v != vehicle]
            queued = len(self.fleet.queues.get(target.lane, ()))
            if tails and queued + len(tails) >= lane.capacity:
                return Verdict(False, f"lane {target.lane} is being cleared by {', '.join(tails)}")
        return Verdict(True, "")

    def _grant(self, record: VehicleRecord, verdict: Verdict) -> None:
        position = self.fleet.positions[record.id]
        target = self.fleet.next_step(record.id)
        assert target is not None
        reason = verdict.reason or "granted"
        self.metrics.decision()
        self.fleet = self.fleet.advanced(record.id)
        record.ready, record.held, record.held_since = False, None, None
        if isinstance(target, AtStation):
            assert isinstance(position, OnLane)
            self.tails[record.id] = (position.lane, target.node)
            self._out.append(
                cmd.Proceed(record.id, "enter", target.node, None, target.node, reason)
            )
            return
        lane = self.warehouse.lanes[target.lane]
        self.metrics.drove(record.id, lane.length_m)
        if isinstance(position, AtStation):
            self.node_locks[position.node] = record.id
            self._out.append(
                cmd.Proceed(record.id, "depart", position.node, lane.id, target.toward, reason)
            )
        else:
            self.node_locks[position.toward] = record.id
            self.tails[record.id] = (position.lane, position.toward)
            self._out.append(
                cmd.Proceed(record.id, "cross", position.toward, lane.id, target.toward, reason)
            )

    def _hold(self, record: VehicleRecord, verdict: Verdict) -> None:
        if record.held is None:
            record.held_since = self.now
            self.metrics.hold_started()
        if record.held != verdict:
            node = node_of(self.fleet.positions[record.id])
            self.metrics.decision()
            self._out.append(cmd.Hold(record.id, node, verdict.reason))
        record.held = verdict
