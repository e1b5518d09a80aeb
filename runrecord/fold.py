"""What each vehicle did when, folded from a run's records, in the core's phase names.

One fold for every reader: the report draws its Gantt chart and computes Table III from it,
the replay answers "what would the live service say now" from it. The phases are the
supervisor's own (`server.core.supervisor.Phase`); being held by the scheduler is not a phase
but a condition on top of one, as in the supervisor (`VehicleRecord.held`).

The rules follow the supervisor's bookkeeping, so the figures computed here equal the run's
metrics (`server.core.metrics`): a vehicle is PARKED from registration or `Parked` until a route
is granted to it (`MissionAssigned`, or `Rerouted` for one sent home); TO_PICKUP while it has a
mission and no pallet, LOADING from arriving at the mission's loading station until `Lifted`,
TO_DROP from `Lifted` until it arrives at the truck, UNLOADING from there until `Dropped`, and
HOMING without a mission. It is held from its first `Hold` until the next `Proceed` (the
scheduler's waiting time). Records must come in time order (`runrecord.reader` sorts them).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from runrecord.schema import Record
from server.core.supervisor import Phase
from warehouse.errors import InputError


@dataclass(frozen=True)
class Span:
    """A stretch of time one vehicle spent in one phase, held or not."""

    vehicle: str
    phase: Phase
    held: bool
    start: float
    end: float


@dataclass
class VehicleState:
    """One vehicle as its records so far describe it."""

    dock: str
    phase: Phase = Phase.PARKED
    mission: str | None = None
    carrying: str | None = None  # the pallet type on board
    held_at: str | None = None  # node of the first Hold since the last Proceed
    held_reason: str | None = None  # the latest Hold's reason
    held_since: float = 0.0
    lane: str | None = None  # lane of the last Proceed: where the vehicle stands when held
    lost: bool = False
    shown: tuple[Phase, bool] = (Phase.PARKED, False)  # what the open span shows
    shown_since: float = 0.0

    @property
    def held(self) -> bool:
        return self.held_at is not None


def pallet_of(mission: str | None) -> str | None:
    """The pallet type of a mission id `{order}/s{stop}/{pallet}/{k}`."""
    parts = (mission or "").rsplit("/", 2)
    return parts[1] if len(parts) == 3 else None


@dataclass
class Timeline:
    """The fold's state: every vehicle now, the spans closed so far, and where and how long
    vehicles were held; `apply` records one by one, `close` at the end of the run."""

    vehicles: dict[str, VehicleState] = field(default_factory=dict)
    spans: list[Span] = field(default_factory=list)
    held_at_node: dict[str, float] = field(default_factory=lambda: defaultdict(float))
    held_on_lane: dict[str, float] = field(default_factory=lambda: defaultdict(float))
    granted_lanes: dict[str, list[tuple[int, str]]] = field(
        default_factory=lambda: defaultdict(list)
    )  # vehicle -> (log line, lane id) of each Proceed onto a lane
    deliveries: list[float] = field(default_factory=list)
    source: str = ""  # the log's path, for error messages
    end_s: float | None = None  # set by `close`: nothing is open after it

    def apply(self, record: Record) -> None:
        """Fold one record in (records of other kinds than the vehicle ones pass unread)."""
        if record.kind not in _HANDLERS and record.kind != "VehicleRegistered":
            return
        vehicle_id = record.data["vehicle"]
        where = f"{self.source}:{record.line}"
        if not isinstance(vehicle_id, str):
            raise InputError(where, f"{record.kind}: vehicle must be a string")
        if record.kind == "VehicleRegistered":
            self._register(vehicle_id, record)
            return
        vehicle = self.vehicles.get(vehicle_id)
        if vehicle is None:
            raise InputError(where, f"{vehicle_id} appears before it registered")
        _HANDLERS[record.kind](self, vehicle_id, vehicle, record)
        self._show(vehicle_id, vehicle, record.t)

    def close(self, end_s: float) -> None:
        """End the run at `end_s`: open holds and spans are closed there."""
        for vehicle_id, vehicle in self.vehicles.items():
            self._close_hold(vehicle, end_s)
            self._emit(vehicle_id, vehicle, end_s)
            vehicle.shown_since = end_s
        self.end_s = end_s

    def time_in(self, phase: Phase | None, until: float, held: bool = False) -> float:
        """Seconds all vehicles together spent during [0, until] in `phase` and not held, or
        held whatever the phase (`phase=None, held=True`); open spans count up to `until`."""
        spans = [(s.phase, s.held, s.start, s.end) for s in self.spans]
        if self.end_s is None:
            spans += [(*v.shown, v.shown_since, until) for v in self.vehicles.values()]
        return sum(
            max(0.0, min(end, until) - start)
            for shown_phase, shown_held, start, end in spans
            if shown_held == held and (phase is None or shown_phase == phase)
        )

    # --- the rules -----------------------------------------------------------------------
    def _register(self, vehicle_id: str, record: Record) -> None:
        data = record.data
        position = data.get("position")
        at_dock = position is None or position == {"AtStation": {"node": data.get("dock")}}
        mission = data.get("mission")
        carrying = (pallet_of(mission) or "") if data.get("carrying") else None
        if at_dock:
            phase = Phase.PARKED
        elif carrying is not None:
            phase = Phase.TO_DROP
        else:
            phase = Phase.TO_PICKUP if mission is not None else Phase.HOMING
        previous = self.vehicles.get(vehicle_id)
        if previous is not None:  # registered again after a supervisor restart
            self._close_hold(previous, record.t)
            self._emit(vehicle_id, previous, record.t)
        self.vehicles[vehicle_id] = VehicleState(
            str(data["dock"]), phase, mission, carrying, shown=(phase, False), shown_since=record.t
        )

    def _show(self, vehicle_id: str, vehicle: VehicleState, t: float) -> None:
        now = (vehicle.phase, vehicle.held)
        if now != vehicle.shown:
            self._emit(vehicle_id, vehicle, t)
            vehicle.shown, vehicle.shown_since = now, t

    def _emit(self, vehicle_id: str, vehicle: VehicleState, t: float) -> None:
        if t > vehicle.shown_since:
            self.spans.append(Span(vehicle_id, *vehicle.shown, vehicle.shown_since, t))

    def _close_hold(self, vehicle: VehicleState, t: float) -> None:
        if vehicle.held_at is None:
            return
        self.held_at_node[vehicle.held_at] += t - vehicle.held_since
        if vehicle.lane is not None:
            self.held_on_lane[vehicle.lane] += t - vehicle.held_since
        vehicle.held_at, vehicle.held_reason = None, None

    def _hold(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        if v.held_at is None:
            v.held_at, v.held_since = str(record.data["node"]), record.t
        v.held_reason = record.data.get("reason")

    def _proceed(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        self._close_hold(v, record.t)
        lane = record.data["lane"]
        if lane is not None:
            v.lane = str(lane)
            self.granted_lanes[vehicle_id].append((record.line, v.lane))

    def _route(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        if record.kind == "MissionAssigned":
            v.mission = record.data.get("mission")
            if v.phase == Phase.HOMING:
                v.phase = Phase.TO_PICKUP
        if v.phase == Phase.PARKED:
            v.phase = Phase.TO_PICKUP if v.mission is not None else Phase.HOMING

    def _parked(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        self._close_hold(v, record.t)
        v.phase, v.mission, v.carrying, v.lane = Phase.PARKED, None, None, None

    def _arrived(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        if v.phase == Phase.WAITING_TO_DROP:
            return  # waiting with its pallet in its dock: arriving there is no drop
        if v.carrying is not None:
            v.phase = Phase.UNLOADING
        elif v.mission is not None:
            v.phase = Phase.LOADING

    def _lifted(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        v.phase, v.carrying = Phase.TO_DROP, pallet_of(v.mission) or ""

    def _waiting(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        """Pipelined loading: the pallet is on board, an earlier stop group is still out."""
        v.phase = Phase.WAITING_TO_DROP if record.kind == "WaitingToDrop" else Phase.TO_DROP

    def _dropped(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        v.phase, v.carrying, v.mission = Phase.HOMING, None, None

    def _delivered(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        self.deliveries.append(record.t)
        if v.mission == record.data.get("mission"):
            v.mission = None

    def _lost(self, vehicle_id: str, v: VehicleState, record: Record) -> None:
        v.lost = record.kind == "VehicleLost"


_Handler = Callable[[Timeline, str, VehicleState, Record], None]
_HANDLERS: dict[str, _Handler] = {
    "Hold": Timeline._hold,
    "Proceed": Timeline._proceed,
    "MissionAssigned": Timeline._route,
    "Rerouted": Timeline._route,
    "Parked": Timeline._parked,
    "Arrived": Timeline._arrived,
    "Lifted": Timeline._lifted,
    "Dropped": Timeline._dropped,
    "WaitingToDrop": Timeline._waiting,
    "DropReleased": Timeline._waiting,
    "Delivered": Timeline._delivered,
    "VehicleLost": Timeline._lost,
    "VehicleBack": Timeline._lost,
}


def fold(records: Iterable[Record], end_s: float, source: str = "") -> Timeline:
    """The whole run's timeline: every record folded, then closed at `end_s`."""
    timeline = Timeline(source=source)
    for record in records:
        timeline.apply(record)
    timeline.close(end_s)
    return timeline
