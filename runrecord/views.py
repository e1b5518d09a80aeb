"""The replay's views: run-log records folded into what the live service's endpoints report.

Each vehicle's phase, mission, load and hold come from the shared fold (`runrecord.fold`); the
views add poses, routes, grants and orders. They mirror `server.status` (vehicle and order
views) and the live `/status` figures, so the page cannot tell a replay from a live fleet
except by the `live` and `mode` fields.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from runrecord.fold import Timeline, VehicleState
from runrecord.schema import Record
from server.core.metrics import fleet_percent
from server.core.supervisor import Phase
from warehouse.model import Warehouse


@dataclass
class VehicleView:
    """What the replay adds to the fold's view of a vehicle: pose, route, grants, distance."""

    id: str
    pose: tuple[float, float, float]
    route: list[str] = field(default_factory=list)
    grants: list[tuple[str, str | None, str]] = field(default_factory=list)  # (via, lane, to)
    distance_m: float = 0.0

    def as_json(self, state: VehicleState) -> dict[str, Any]:
        """The live service's vehicle view (`server.status.vehicle_view`), phase and held
        reason as the fold has them, plus the grants themselves."""
        x, y, theta = self.pose
        return {
            "id": self.id,
            "dock": state.dock,
            "registered": True,
            "connected": not state.lost,
            "lost": state.lost,
            "pose": {"x": x, "y": y, "theta": theta, "v": None, "load": state.carrying},
            "phase": str(state.phase),
            "mission": state.mission,
            "carrying": state.carrying,
            "route": self.route,
            "held": state.held_reason if state.held else None,
            "released": [lane for _, lane, _ in self.grants if lane is not None],
            "grants": [{"via": via, "lane": lane, "to": to} for via, lane, to in self.grants],
            "distance_m": round(self.distance_m, 2),
        }


@dataclass
class OrderView:
    """An order as its records describe it; `_order_json` derives the stop counts from it."""

    order_id: str
    groups: list[list[str]]
    truck: str | None = None
    delivered: list[dict[str, Any]] = field(default_factory=list)
    done: bool = False
    withdrawn: bool = False


class ReplayState:
    """What the supervisor's status endpoints would say at time `now`, from log records: the
    shared fold (`runrecord.fold`) for each vehicle's phase, plus what only the views need."""

    def __init__(self, warehouse: Warehouse, source: str = "") -> None:
        self.warehouse = warehouse
        self.timeline = Timeline(source=source)
        self.vehicles: dict[str, VehicleView] = {}
        self.orders: dict[str, OrderView] = {}
        self.now = 0.0
        self.last_delivery_s = 0.0

    def advance(self, t: float) -> None:
        """Let time pass to `t` (the fold counts idle and held time up to `now`)."""
        self.now = max(self.now, t)

    def apply(self, record: Record) -> None:
        """Fold one record in; records must come in time order (a rewind starts a new state)."""
        self.advance(record.t)
        self.timeline.apply(record)
        data = record.data
        if record.kind == "poses":
            for vehicle_id, pose in data["poses"].items():
                if vehicle_id in self.vehicles:
                    self.vehicles[vehicle_id].pose = (pose[0], pose[1], pose[2])
            return
        handler = getattr(self, f"_on_{record.kind}", None)
        if handler is not None:
            handler(data)

    # one handler per record kind the views need beyond the fold; others pass unread
    def _on_VehicleRegistered(self, r: dict[str, Any]) -> None:
        node = self.warehouse.nodes.get(r["dock"])
        pose = (node.x, node.y, 0.0) if node is not None else (0.0, 0.0, 0.0)
        self.vehicles[r["vehicle"]] = VehicleView(r["vehicle"], pose)

    def _on_MissionAssigned(self, r: dict[str, Any]) -> None:
        self.vehicles[r["vehicle"]].route = list(r["route"])

    _on_Rerouted = _on_MissionAssigned

    def _on_Proceed(self, r: dict[str, Any]) -> None:
        vehicle = self.vehicles[r["vehicle"]]
        vehicle.grants.append((r["via"], r.get("lane"), r["to"]))
        lane = self.warehouse.lanes.get(r.get("lane") or "")
        if lane is not None:
            vehicle.distance_m += lane.length_m

    def _on_Cleared(self, r: dict[str, Any]) -> None:
        vehicle = self.vehicles.get(r["vehicle"])  # Cleared is not the fold's: it may be early
        if vehicle is None:
            return
        ends = [to for _, _, to in vehicle.grants]
        if r["node"] in ends:
            del vehicle.grants[: ends.index(r["node"]) + 1]

    def _on_Arrived(self, r: dict[str, Any]) -> None:
        self.vehicles[r["vehicle"]].grants.clear()

    def _on_Parked(self, r: dict[str, Any]) -> None:
        vehicle = self.vehicles[r["vehicle"]]
        vehicle.route, vehicle.grants = [], []

    def _on_OrderAdded(self, r: dict[str, Any]) -> None:
        self.orders[r["order_id"]] = OrderView(r["order_id"], [list(g) for g in r["groups"]])

    def _on_OrderWithdrawn(self, r: dict[str, Any]) -> None:
        if r["order_id"] in self.orders:
            self.orders[r["order_id"]].withdrawn = True

    def _on_OrderCompleted(self, r: dict[str, Any]) -> None:
        if r["order_id"] in self.orders:
            self.orders[r["order_id"]].done = True

    def _on_Delivered(self, r: dict[str, Any]) -> None:
        self.last_delivery_s = self.now
        order = self.orders.get(r["order_id"])
        if order is not None:
            order.truck = r.get("truck")
            keys = ("mission", "pallet", "stop", "sequence", "vehicle", "in_order")
            order.delivered.append({k: r.get(k) for k in keys} | {"t": self.now})

    # --- the views the endpoints return --------------------------------------------------
    def vehicles_json(self) -> list[dict[str, Any]]:
        states = self.timeline.vehicles
        return [v.as_json(states[v.id]) for v in sorted(self.vehicles.values(), key=lambda v: v.id)]

    def orders_json(self) -> list[dict[str, Any]]:
        states = self.timeline.vehicles
        return [_order_json(order, states) for order in self.orders.values()]

    def status_json(self) -> dict[str, Any]:
        """Table III figures over [0, now], keyed as the live `/status` (distance counts the
        granted lanes, as the core does)."""
        n = len(self.vehicles)
        timeline, now = self.timeline, self.now
        return {
            "distance_m": round(sum(v.distance_m for v in self.vehicles.values()), 2),
            "sim_s": round(self.now, 3),
            "makespan_s": round(self.last_delivery_s, 2),
            "pallets_delivered": sum(len(o.delivered) for o in self.orders.values()),
            "pallets_ordered": sum(len(g) for o in self.orders.values() for g in o.groups),
            "idle_pct": fleet_percent(timeline.time_in(Phase.PARKED, now), n, now),
            "waiting_pct": fleet_percent(timeline.time_in(None, now, held=True), n, now),
            "vehicles": len(self.vehicles),
            "held": sum(1 for v in timeline.vehicles.values() if v.held),
            "live": False,
        }


def _order_json(order: OrderView, vehicles: Mapping[str, VehicleState]) -> dict[str, Any]:
    """The live service's order view (`server.status.order_view`) plus `in_flight`."""
    delivered = {d["mission"] for d in order.delivered}
    stops: dict[int, dict[str, Any]] = {}
    for mission in (m for group in order.groups for m in group):
        stop = stops.setdefault(_stop_of(mission), {"ordered": 0, "delivered": 0})
        stop["ordered"] += 1
        stop["delivered"] += mission in delivered
    in_flight = [
        {"mission": v.mission, "vehicle": vehicle_id, "carrying": v.carrying is not None}
        for vehicle_id, v in vehicles.items()
        if v.mission is not None
        and v.mission.startswith(f"{order.order_id}/")
        and v.mission not in delivered
    ]
    if order.done:
        state = "withdrawn" if order.withdrawn else "completed"
    else:
        state = "active" if order.delivered else "waiting"
    loaded = sorted(order.delivered, key=lambda d: d.get("sequence") or 0)
    return {
        "id": order.order_id,
        "truck": order.truck,
        "state": state,
        "stops": [{"stop": k} | stops[k] for k in sorted(stops)],
        "loaded": [{k: d[k] for k in ("sequence", "mission", "pallet", "stop")} for d in loaded],
        "missions": order.groups,
        "withdrawn": [],
        "in_flight": in_flight,
    }


def _stop_of(mission: str) -> int:
    """The stop number of a mission id `{order}/s{stop}/{pallet}/{k}` (0 if not so shaped)."""
    parts = mission.rsplit("/", 3)
    if len(parts) == 4 and parts[1].startswith("s") and parts[1][1:].isdigit():
        return int(parts[1][1:])
    return 0
