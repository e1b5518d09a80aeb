"""Prometheus metrics of one service instance, in its own registry (tests stay isolated)."""

from __future__ import annotations

from prometheus_client import CollectorRegistry, Counter, Gauge, generate_latest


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
        self.order_requests = Counter(
            "loadmaster_order_requests", "POST /orders requests by outcome", ["status"], registry=r
        )

    def render(self) -> bytes:
        return generate_latest(self.registry)
