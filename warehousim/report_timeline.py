"""What each vehicle did when, rebuilt from a run log's events and outputs.

The states follow the supervisor's own bookkeeping, so the figures computed here equal the
run's metrics (`server.core.metrics`): a vehicle is *parked* from registration or `Parked` until
a route is granted to it (`MissionAssigned`/`Rerouted`), *held* from its first `Hold` until the
next `Proceed` (the scheduler's waiting time), *loading* from arriving at its mission's loading
station until `Lifted`, *carrying* from `Lifted` until it arrives at the truck, *unloading* from
there until `Dropped`, and *driving* otherwise. Times are simulation seconds.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any

from server.core.metrics import fleet_percent
from warehouse.errors import InputError
from warehouse.model import Warehouse
from warehousim.report_log import Record, RunLog

STATES = ("parked", "driving", "held", "loading", "carrying", "unloading")
_VEHICLE_RECORDS = frozenset(
    {
        "VehicleRegistered",
        "Hold",
        "Proceed",
        "MissionAssigned",
        "Rerouted",
        "Parked",
        "Arrived",
        "Lifted",
        "Dropped",
        "Delivered",
    }
)


@dataclass(frozen=True)
class Span:
    vehicle: str
    state: str
    start: float
    end: float


@dataclass
class _Vehicle:
    base: str = "parked"
    held_at: str | None = None  # node of the first Hold since the last Proceed
    held_since: float = 0.0
    lane: str | None = None  # lane of the last Proceed: where the vehicle stands when held
    mission: bool = False
    carrying: bool = False
    shown: str = "parked"
    shown_since: float = 0.0

    @property
    def state(self) -> str:
        return "held" if self.held_at is not None else self.base


@dataclass
class Timeline:
    vehicles: list[str] = field(default_factory=list)
    spans: list[Span] = field(default_factory=list)
    held_at_node: dict[str, float] = field(default_factory=lambda: defaultdict(float))
    held_on_lane: dict[str, float] = field(default_factory=lambda: defaultdict(float))
    granted_lanes: dict[str, list[tuple[int, str]]] = field(
        default_factory=lambda: defaultdict(list)
    )  # vehicle -> (log line, lane id) of each Proceed onto a lane
    deliveries: list[float] = field(default_factory=list)

    def time_in(self, state: str, until: float) -> float:
        """Seconds all vehicles together spent in `state` during [0, until]."""
        return sum(max(0.0, min(s.end, until) - s.start) for s in self.spans if s.state == state)


def build_timeline(log: RunLog) -> Timeline:
    timeline = Timeline()
    fleet: dict[str, _Vehicle] = {}
    for record in log.records:
        where = f"{log.path}:{record.line}"
        if record.kind not in _VEHICLE_RECORDS:
            continue
        vehicle_id = record.data["vehicle"]
        if not isinstance(vehicle_id, str):
            raise InputError(where, f"{record.kind}: vehicle must be a string")
        if record.kind == "VehicleRegistered":
            fleet[vehicle_id] = _registered(record.data, record.t)
            timeline.vehicles.append(vehicle_id)
        elif vehicle_id not in fleet:
            raise InputError(where, f"{vehicle_id} appears before it registered")
        else:
            _apply(timeline, vehicle_id, fleet[vehicle_id], record)
            _show(timeline, vehicle_id, fleet[vehicle_id], record.t)
    for vehicle_id, vehicle in fleet.items():
        _close_hold(timeline, vehicle, log.end_s)
        _emit(timeline, vehicle_id, vehicle, log.end_s)
    return timeline


def _registered(data: dict[str, Any], t: float) -> _Vehicle:
    position = data.get("position")
    at_dock = position is None or position == {"AtStation": {"node": data.get("dock")}}
    carrying = bool(data.get("carrying"))
    base = "parked" if at_dock else "carrying" if carrying else "driving"
    return _Vehicle(
        base=base,
        mission=data.get("mission") is not None,
        carrying=carrying,
        shown=base,
        shown_since=t,
    )


def _show(timeline: Timeline, vehicle_id: str, vehicle: _Vehicle, t: float) -> None:
    if vehicle.state != vehicle.shown:
        _emit(timeline, vehicle_id, vehicle, t)
        vehicle.shown, vehicle.shown_since = vehicle.state, t


def _emit(timeline: Timeline, vehicle_id: str, vehicle: _Vehicle, t: float) -> None:
    if t > vehicle.shown_since:
        timeline.spans.append(Span(vehicle_id, vehicle.shown, vehicle.shown_since, t))


def _close_hold(timeline: Timeline, vehicle: _Vehicle, t: float) -> None:
    if vehicle.held_at is None:
        return
    timeline.held_at_node[vehicle.held_at] += t - vehicle.held_since
    if vehicle.lane is not None:
        timeline.held_on_lane[vehicle.lane] += t - vehicle.held_since
    vehicle.held_at = None


def _apply(timeline: Timeline, vehicle_id: str, v: _Vehicle, record: Record) -> None:
    """Move one vehicle's state on by one record (see the module docstring for the rules)."""
    data, t = record.data, record.t
    match record.kind:
        case "Hold" if v.held_at is None:
            v.held_at, v.held_since = str(data["node"]), t
        case "Proceed":
            _close_hold(timeline, v, t)
            if data["lane"] is not None:
                v.lane = str(data["lane"])
                timeline.granted_lanes[vehicle_id].append((record.line, v.lane))
        case "MissionAssigned" | "Rerouted":
            v.mission = v.mission or record.kind == "MissionAssigned"
            if v.base == "parked":
                v.base = "driving"
        case "Parked":
            _close_hold(timeline, v, t)
            v.base, v.mission, v.carrying, v.lane = "parked", False, False, None
        case "Arrived" if v.carrying:
            v.base = "unloading"
        case "Arrived" if v.mission:
            v.base = "loading"
        case "Lifted":
            v.base, v.carrying = "carrying", True
        case "Dropped":
            v.base, v.carrying, v.mission = "driving", False, False
        case "Delivered":
            timeline.deliveries.append(t)


def distance_from_lanes(log: RunLog, timeline: Timeline, warehouse: Warehouse) -> dict[str, float]:
    """Metres per vehicle: the lengths of the lanes it was granted, as the supervisor counts."""
    distance: dict[str, float] = {}
    for vehicle in timeline.vehicles:
        total = 0.0
        for line, lane in timeline.granted_lanes.get(vehicle, []):
            if lane not in warehouse.lanes:
                raise InputError(f"{log.path}:{line}", f"lane {lane} is not in the run's map")
            total += warehouse.lanes[lane].length_m
        distance[vehicle] = total
    return distance


def distance_from_poses(log: RunLog, timeline: Timeline) -> dict[str, float]:
    """Metres per vehicle along its sampled poses (shortens curves a little between samples)."""
    last: dict[str, tuple[float, float]] = {}
    distance = dict.fromkeys(timeline.vehicles, 0.0)
    for record in log.records:
        if record.kind != "poses":
            continue
        for vehicle, (x, y, _) in record.data["poses"].items():
            if vehicle in last:
                distance[vehicle] = distance.get(vehicle, 0.0) + math.dist(last[vehicle], (x, y))
            last[vehicle] = (x, y)
    return distance


def computed_metrics(
    timeline: Timeline, distance: dict[str, float], end_s: float
) -> dict[str, float]:
    """Table III figures from the records, with the supervisor's definitions and rounding.

    The percentages cover [0, last delivery] (or [0, end of log] if nothing was delivered) and
    are averaged over the vehicles.
    """
    span = max(timeline.deliveries) if timeline.deliveries else end_s
    n = len(timeline.vehicles)
    return {
        "distance_m": round(sum(distance.values()), 2),
        "makespan_s": round(span, 2),
        "idle_pct": fleet_percent(timeline.time_in("parked", span), n, span),
        "waiting_pct": fleet_percent(timeline.time_in("held", span), n, span),
        "pallets_delivered": len(timeline.deliveries),
    }
