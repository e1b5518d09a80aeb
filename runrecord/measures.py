"""Table III figures from a run's records, with the supervisor's definitions and rounding.

For a log without a result line (a live run) these are the report's figures; for one with a
result line they check it: the records should reproduce their run's own metrics.
"""

from __future__ import annotations

import math

from runrecord.fold import Timeline
from runrecord.reader import RunLog
from server.core.metrics import fleet_percent
from server.core.supervisor import Phase
from warehouse.errors import InputError
from warehouse.model import Warehouse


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
    """The percentages cover [0, last delivery] (or [0, end of log] if nothing was delivered)
    and are averaged over the vehicles."""
    span = max(timeline.deliveries) if timeline.deliveries else end_s
    n = len(timeline.vehicles)
    return {
        "distance_m": round(sum(distance.values()), 2),
        "makespan_s": round(span, 2),
        "idle_pct": fleet_percent(timeline.time_in(Phase.PARKED, span), n, span),
        "waiting_pct": fleet_percent(timeline.time_in(None, span, held=True), n, span),
        "drop_gate_pct": fleet_percent(timeline.time_in(Phase.WAITING_TO_DROP, span), n, span),
        "pallets_delivered": len(timeline.deliveries),
    }
