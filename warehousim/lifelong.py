"""Lifelong operation: trucks come and go at their stations, figures measured in a window.

`TruckLine` is the yard: one truck at a time stands at each unloading station; a later order
for the same station is the next truck, which pulls in when the one before is loaded and
leaves. `WindowStats` turns what the engine saw into steady-state figures over
[warm-up, horizon]: throughput, order lead time (arrival to truck loaded), utilisation and
waiting.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from runrecord.result import WindowFigures
from server.core.metrics import FleetMetrics, percentile

if TYPE_CHECKING:
    from warehousim.arrivals import Arrival

__all__ = ["FleetTotals", "TruckLine", "WindowStats", "percentile"]


@dataclass
class TruckLine:
    """Which order is loading at each truck station, which wait behind it, and their times."""

    loading: dict[str, str] = field(default_factory=dict)  # truck station -> order id
    queued: dict[str, deque[Arrival]] = field(default_factory=dict)
    arrived: dict[str, float] = field(default_factory=dict)  # order id -> arrival time
    completed: dict[str, float] = field(default_factory=dict)  # order id -> truck loaded

    def arrive(self, arrival: Arrival) -> bool:
        """Record an arrival; True if its truck can pull in now (the station is free)."""
        order_id = arrival.order.order_id
        if order_id in self.arrived:
            raise ValueError(f"order {order_id} arrived twice")
        self.arrived[order_id] = arrival.at
        if arrival.truck in self.loading:
            self.queued.setdefault(arrival.truck, deque()).append(arrival)
            return False
        self.loading[arrival.truck] = order_id
        return True

    def complete(self, order_id: str, now: float) -> Arrival | None:
        """The order's truck is loaded and leaves; returns the next truck for the station."""
        if order_id not in self.arrived:
            return None  # an order given at the start, not by an arrival
        self.completed[order_id] = now
        truck = next((t for t, o in self.loading.items() if o == order_id), None)
        if truck is None:
            return None
        del self.loading[truck]
        waiting = self.queued.get(truck)
        if not waiting:
            return None
        following = waiting.popleft()
        self.loading[truck] = following.order.order_id
        return following

    @property
    def open_orders(self) -> int:
        return len(self.arrived) - len(self.completed)


@dataclass(frozen=True)
class FleetTotals:
    """Fleet metrics summed over the vehicles at one moment (to difference two moments)."""

    at: float
    parked_s: float
    waiting_s: float
    distance_m: float

    @classmethod
    def of(cls, metrics: FleetMetrics, at: float) -> FleetTotals:
        vehicles = metrics.vehicles.values()
        return cls(
            at,
            sum(m.parked_s for m in vehicles),
            sum(m.waiting_s for m in vehicles),
            sum(m.distance_m for m in vehicles),
        )


@dataclass(frozen=True)
class WindowStats:
    """Figures over the window [start.at, end.at].

    Lead times are those of the orders whose truck was loaded inside the window; orders still
    open at the horizon are counted, not timed (their lead time is not known yet).
    Utilisation is the share of vehicle time spent out of the dock (driving, loading,
    unloading, waiting); waiting is the share held by the scheduler.
    """

    start: FleetTotals
    end: FleetTotals
    vehicles: int
    deliveries: Sequence[float]  # delivery times
    line: TruckLine

    @property
    def span_s(self) -> float:
        return self.end.at - self.start.at

    def _share(self, seconds: float) -> float:
        return round(100.0 * seconds / max(1, self.vehicles) / max(self.span_s, 1e-9), 2)

    def as_dict(self) -> WindowFigures:
        pallets = sum(1 for t in self.deliveries if self.start.at <= t <= self.end.at)
        leads = [
            done - self.line.arrived[order]
            for order, done in self.line.completed.items()
            if self.start.at <= done <= self.end.at
        ]
        p50, p95 = percentile(leads, 50), percentile(leads, 95)
        idle = self._share(self.end.parked_s - self.start.parked_s)
        return {
            "warmup_s": round(self.start.at, 2),
            "horizon_s": round(self.end.at, 2),
            "throughput_pallets_per_hour": round(3600.0 * pallets / max(self.span_s, 1e-9), 2),
            "pallets_in_window": pallets,
            "orders_loaded_in_window": len(leads),
            "lead_time_p50_s": None if p50 is None else round(p50, 2),
            "lead_time_p95_s": None if p95 is None else round(p95, 2),
            "lead_time_max_s": round(max(leads), 2) if leads else None,
            "utilisation_pct": round(100.0 - idle, 2),
            "idle_pct": idle,
            "waiting_pct": self._share(self.end.waiting_s - self.start.waiting_s),
            "distance_in_window_m": round(self.end.distance_m - self.start.distance_m, 2),
            "orders_released": len(self.line.arrived),
            "orders_loaded": len(self.line.completed),
            "orders_open_at_horizon": self.line.open_orders,
        }
