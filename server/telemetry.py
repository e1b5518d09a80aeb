"""Prometheus metrics of one service instance, in its own registry (tests stay isolated)."""

from __future__ import annotations

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram, generate_latest

# 50 us .. 1 s: a core decision should sit in the first buckets
_DECISION_BUCKETS = (5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1, 0.2, 0.5, 1.0)


class Telemetry:
    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        r = self.registry
        self.pallets_delivered = Counter(
            "loadmaster_pallets_delivered", "Pallets delivered", registry=r
        )
        self.vehicles_connected = Gauge(
            "loadmaster_vehicles_connected", "Vehicle connections", registry=r
        )
        self.decisions = Gauge("loadmaster_decisions", "Scheduler decisions so far", registry=r)
        self.holds = Counter("loadmaster_holds", "Moves denied by the scheduler", registry=r)
        self.protocol_errors = Counter(
            "loadmaster_protocol_errors", "Protocol violations by vehicles", registry=r
        )
        self.alarms = Counter(
            "loadmaster_alarms",
            "Safety alarms: misplaced vehicles, vehicles lost in recovery, footprint overlaps",
            registry=r,
        )
        self.overlaps = Counter(
            "loadmaster_footprint_overlaps",
            "Pairs of vehicles whose reported footprints overlapped (safety monitor)",
            registry=r,
        )
        self.near_misses = Counter(
            "loadmaster_near_misses",
            "Pairs of vehicles whose reported footprints came within the near-miss distance",
            registry=r,
        )
        self.lane_violations = Counter(
            "loadmaster_lane_violations",
            "Lanes whose reported occupants broke their capacity or drove both ways",
            registry=r,
        )
        self.throughput = Gauge(
            "loadmaster_throughput_pallets_per_hour",
            "Pallets delivered per hour over the last simulated hour",
            registry=r,
        )
        self.lead_time_p95 = Gauge(
            "loadmaster_order_lead_time_p95_seconds",
            "95th percentile of order lead time (arrival to truck loaded), simulated seconds",
            registry=r,
        )
        self.orders_open = Gauge(
            "loadmaster_orders_open", "Orders not yet loaded completely", registry=r
        )
        self.order_requests = Counter(
            "loadmaster_order_requests", "POST /orders requests by outcome", ["status"], registry=r
        )

        self.vda_message_seconds = Histogram(
            "loadmaster_vda_message_seconds",
            "Time the supervisor spends on one VDA 5050 message, core decisions included",
            buckets=_DECISION_BUCKETS,
            registry=r,
        )
        self.event_seconds = Histogram(
            "loadmaster_event_seconds",
            "Time the supervisor spends on one event, core decision and replies included",
            buckets=_DECISION_BUCKETS,
            registry=r,
        )

    def render(self) -> bytes:
        return generate_latest(self.registry)
