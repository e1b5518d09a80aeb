"""Fleet metrics as the paper's Table III defines them, accumulated from the supervisor's view.

Idle time is time parked in the own dock without a mission; waiting time is time held by the
scheduler (from the first denied request to the grant). Distance counts the lanes vehicles were
granted, so WAREHOUSim and the live system measure it the same way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

THROUGHPUT_WINDOW_S = 3600.0
"""Live throughput is measured over the last simulated hour (or since the first order)."""


def fleet_percent(seconds: float, vehicles: int, span_s: float) -> float:
    """Time summed over the vehicles as a share of their time in the span: Table III's idle %
    and waiting % (the paper's "average over vehicles")."""
    return round(100 * seconds / max(1, vehicles) / max(span_s, 1e-9), 2)


@dataclass
class VehicleMetrics:
    distance_m: float = 0.0
    parked_s: float = 0.0
    waiting_s: float = 0.0
    gated_s: float = 0.0  # standing with a pallet until the truck's earlier groups are in
    is_parked: bool = True


@dataclass
class FleetMetrics:
    vehicles: dict[str, VehicleMetrics] = field(default_factory=dict)
    decisions: int = 0
    moves_held: int = 0
    order_violations: int = 0
    pallets_delivered: int = 0
    last_delivery_s: float = 0.0
    missions_handed_over: int = 0
    pallets_lost: int = 0
    at_last_delivery: tuple[float, float, float] = (0.0, 0.0, 0.0)  # parked, waiting, gated
    first_order_s: float | None = None  # the run's clock starts with the first order
    delivery_times: list[float] = field(default_factory=list)
    order_arrived_s: dict[str, float] = field(default_factory=dict)
    lead_times_s: list[float] = field(default_factory=list)  # arrival to truck loaded

    def add_vehicle(self, vehicle: str) -> None:
        self.vehicles[vehicle] = VehicleMetrics()

    def order_arrived(self, order_id: str, now: float) -> None:
        if self.first_order_s is None:
            self.first_order_s = now
        self.order_arrived_s.setdefault(order_id, now)

    def order_completed(self, order_id: str, now: float) -> None:
        arrived = self.order_arrived_s.pop(order_id, None)
        if arrived is not None:
            self.lead_times_s.append(now - arrived)

    def lifelong(self, now: float) -> dict[str, float | int | None]:
        """What a service that runs indefinitely reports: pallets per hour over the last
        simulated hour (or since the first order), order lead times so far, orders open."""
        start = max(self.first_order_s or now, now - THROUGHPUT_WINDOW_S)
        recent = sum(1 for t in self.delivery_times if t >= start)
        p50, p95 = percentile(self.lead_times_s, 50), percentile(self.lead_times_s, 95)
        return {
            "throughput_pallets_per_hour": round(3600.0 * recent / (now - start), 2)
            if now > start
            else None,
            "lead_time_p50_s": None if p50 is None else round(p50, 2),
            "lead_time_p95_s": None if p95 is None else round(p95, 2),
            "orders_loaded": len(self.lead_times_s),
            "orders_open": len(self.order_arrived_s),
        }

    def advance(self, start: float, end: float) -> None:
        """Accrue parked time, counted from the first order on (before it, idle is no loss)."""
        if self.first_order_s is None:
            return
        start = max(start, self.first_order_s)
        for metrics in self.vehicles.values():
            if metrics.is_parked and end > start:
                metrics.parked_s += end - start

    def parked(self, vehicle: str, is_parked: bool) -> None:
        self.vehicles[vehicle].is_parked = is_parked

    def waited(self, vehicle: str, seconds: float) -> None:
        self.vehicles[vehicle].waiting_s += seconds

    def gated(self, vehicle: str, seconds: float) -> None:
        self.vehicles[vehicle].gated_s += seconds

    def hold_started(self) -> None:
        self.moves_held += 1

    def drove(self, vehicle: str, metres: float) -> None:
        self.vehicles[vehicle].distance_m += metres

    def decision(self) -> None:
        self.decisions += 1

    def delivered(self, now: float, in_order: bool) -> None:
        self.pallets_delivered += 1
        self.last_delivery_s = now
        self.delivery_times.append(now)
        self.at_last_delivery = self._sums()
        if not in_order:
            self.order_violations += 1

    def mission_handed_over(self, pallet_lost: bool) -> None:
        self.missions_handed_over += 1
        if pallet_lost:
            self.pallets_lost += 1

    @property
    def makespan_s(self) -> float:
        """Time from the first order to the last delivery (0 before any delivery)."""
        if self.first_order_s is None or not self.pallets_delivered:
            return 0.0
        return self.last_delivery_s - self.first_order_s

    def elapsed_s(self, now: float) -> float:
        """Time since the first order (0 before it)."""
        return 0.0 if self.first_order_s is None else max(0.0, now - self.first_order_s)

    @property
    def distance_m(self) -> float:
        return sum(m.distance_m for m in self.vehicles.values())

    def _sums(self) -> tuple[float, float, float]:
        parked = sum(m.parked_s for m in self.vehicles.values())
        waiting = sum(m.waiting_s for m in self.vehicles.values())
        return parked, waiting, sum(m.gated_s for m in self.vehicles.values())

    def table_row(self, span_s: float, at_last_delivery: bool) -> dict[str, float]:
        """Table III figures: distance, time, idle % and waiting % averaged over vehicles.

        With `at_last_delivery` the percentages cover [0, last delivery] (a finished run, as in
        the paper); otherwise [0, now] with the totals accrued so far (a live run). Waiting is
        the paper's: held by the scheduler. Standing at the drop gate of pipelined loading (a
        later group's pallet on board, the truck's earlier groups still out) is waiting of
        another kind, `drop_gate_pct`, counted apart so Table III's column keeps its meaning.
        """
        n = len(self.vehicles)
        parked, waiting, gated = self.at_last_delivery if at_last_delivery else self._sums()
        return {
            "distance_m": round(self.distance_m, 2),
            "makespan_s": round(span_s, 2),
            "idle_pct": fleet_percent(parked, n, span_s),
            "waiting_pct": fleet_percent(waiting, n, span_s),
            "drop_gate_pct": fleet_percent(gated, n, span_s),
        }


def percentile(values: Sequence[float], q: float) -> float | None:
    """The q-th percentile (0..100) by linear interpolation; None for no values."""
    if not values:
        return None
    ordered = sorted(values)
    rank = (len(ordered) - 1) * q / 100.0
    low, high = math.floor(rank), math.ceil(rank)
    return ordered[low] + (ordered[high] - ordered[low]) * (rank - low)
