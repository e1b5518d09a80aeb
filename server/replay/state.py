"""Folding run-log records into what the live service's status endpoints would report.

The views mirror `server.status` (vehicle and order views) and the live `/status` figures, so
the page cannot tell a replay from a live fleet except by the `live` and `mode` fields.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from server.core.metrics import fleet_percent
from warehouse.model import Warehouse


@dataclass
class VehicleView:
    """One vehicle as its records describe it, with the idle and waiting time it accrued."""

    id: str
    dock: str
    pose: tuple[float, float, float]
    state: str = "idle"  # idle, moving, held, lifting, dropping
    reason: str | None = None
    mission: str | None = None
    route: list[str] = field(default_factory=list)
    grants: list[tuple[str, str | None, str]] = field(default_factory=list)  # (via, lane, to)
    carrying: str | None = None
    lost: bool = False
    distance_m: float = 0.0
    parked_s: float = 0.0
    waiting_s: float = 0.0

    def as_json(self) -> dict[str, Any]:
        """The live service's vehicle view (`server.status.vehicle_view`) plus `state`,
        `released` (lanes granted and not yet cleared) and the grants themselves."""
        x, y, theta = self.pose
        return {
            "id": self.id,
            "dock": self.dock,
            "registered": True,
            "connected": not self.lost,
            "lost": self.lost,
            "pose": {"x": x, "y": y, "theta": theta, "v": None, "load": self.carrying},
            "phase": self._phase(),
            "mission": self.mission,
            "carrying": self.carrying,
            "route": self.route,
            "held": self.reason if self.state == "held" else None,
            "state": self.state,
            "released": [lane for _, lane, _ in self.grants if lane is not None],
            "grants": [{"via": via, "lane": lane, "to": to} for via, lane, to in self.grants],
            "distance_m": round(self.distance_m, 2),
        }

    def _phase(self) -> str:
        if self.state == "idle":
            return "parked"
        if self.state in ("lifting", "dropping"):
            return "loading" if self.state == "lifting" else "unloading"
        if self.mission is None:
            return "homing"
        return "to_drop" if self.carrying else "to_pickup"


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
    """What the supervisor's status endpoints would say at time `now`, from log records."""

    def __init__(self, warehouse: Warehouse) -> None:
        self.warehouse = warehouse
        self.vehicles: dict[str, VehicleView] = {}
        self.orders: dict[str, OrderView] = {}
        self.now = 0.0
        self.last_delivery_s = 0.0

    def advance(self, t: float) -> None:
        """Let time pass to `t`: parked vehicles accrue idle time, held ones waiting time."""
        span = t - self.now
        if span <= 0:
            return
        for vehicle in self.vehicles.values():
            if vehicle.state == "idle":
                vehicle.parked_s += span
            elif vehicle.state == "held":
                vehicle.waiting_s += span
        self.now = t

    def apply(self, record: dict[str, Any]) -> None:
        """Fold one record in; records must come in time order (a rewind starts a new state)."""
        self.advance(float(record["t"]))
        if "poses" in record:
            for vehicle_id, pose in record["poses"].items():
                if vehicle_id in self.vehicles and len(pose) >= 3:
                    self.vehicles[vehicle_id].pose = (pose[0], pose[1], pose[2])
            return
        kind = record.get("event") or record.get("output")
        handler = getattr(self, f"_on_{kind}", None)
        if handler is not None:
            handler(record)

    # one handler per record kind; unknown kinds are ignored, as the page ignores them
    def _on_VehicleRegistered(self, r: dict[str, Any]) -> None:
        node = self.warehouse.nodes.get(r["dock"])
        pose = (node.x, node.y, 0.0) if node is not None else (0.0, 0.0, 0.0)
        self.vehicles[r["vehicle"]] = VehicleView(r["vehicle"], r["dock"], pose)

    def _on_MissionAssigned(self, r: dict[str, Any]) -> None:
        vehicle = self._vehicle(r)
        vehicle.mission, vehicle.route = r["mission"], list(r["route"])
        if vehicle.state == "idle":
            vehicle.state = "moving"

    def _on_Rerouted(self, r: dict[str, Any]) -> None:
        self._vehicle(r).route = list(r["route"])

    def _on_Proceed(self, r: dict[str, Any]) -> None:
        vehicle = self._vehicle(r)
        vehicle.grants.append((r["via"], r.get("lane"), r["to"]))
        lane = self.warehouse.lanes.get(r.get("lane") or "")
        if lane is not None:
            vehicle.distance_m += lane.length_m
        vehicle.state, vehicle.reason = "moving", None

    def _on_Hold(self, r: dict[str, Any]) -> None:
        vehicle = self._vehicle(r)
        vehicle.state, vehicle.reason = "held", r.get("reason")

    def _on_Cleared(self, r: dict[str, Any]) -> None:
        vehicle = self._vehicle(r)
        ends = [to for _, _, to in vehicle.grants]
        if r["node"] in ends:
            del vehicle.grants[: ends.index(r["node"]) + 1]

    def _on_Arrived(self, r: dict[str, Any]) -> None:
        self._vehicle(r).grants.clear()

    def _on_Lift(self, r: dict[str, Any]) -> None:
        self._vehicle(r).state = "lifting"

    def _on_Lifted(self, r: dict[str, Any]) -> None:
        vehicle = self._vehicle(r)
        vehicle.state, vehicle.carrying = "moving", self._pallet_of(vehicle.mission)

    def _on_Drop(self, r: dict[str, Any]) -> None:
        self._vehicle(r).state = "dropping"

    def _on_Dropped(self, r: dict[str, Any]) -> None:
        vehicle = self._vehicle(r)
        vehicle.state, vehicle.carrying = "moving", None

    def _on_Parked(self, r: dict[str, Any]) -> None:
        vehicle = self._vehicle(r)
        vehicle.state, vehicle.reason, vehicle.mission = "idle", None, None
        vehicle.route, vehicle.grants = [], []

    def _on_VehicleLost(self, r: dict[str, Any]) -> None:
        self._vehicle(r).lost = True

    def _on_VehicleBack(self, r: dict[str, Any]) -> None:
        self._vehicle(r).lost = False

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
        vehicle = self._vehicle(r)
        if vehicle.mission == r.get("mission"):
            vehicle.mission = None

    def _vehicle(self, r: dict[str, Any]) -> VehicleView:
        vehicle_id = r["vehicle"]
        if vehicle_id not in self.vehicles:  # a log that starts mid-run
            self.vehicles[vehicle_id] = VehicleView(vehicle_id, "", (0.0, 0.0, 0.0))
        return self.vehicles[vehicle_id]

    def _pallet_of(self, mission: str | None) -> str | None:
        """The pallet type of a mission id `{order}/s{stop}/{pallet}/{k}`."""
        if mission is None:
            return None
        parts = mission.rsplit("/", 2)
        return parts[1] if len(parts) == 3 else None

    # --- the views the endpoints return --------------------------------------------------
    def vehicles_json(self) -> list[dict[str, Any]]:
        return [v.as_json() for v in sorted(self.vehicles.values(), key=lambda v: v.id)]

    def orders_json(self) -> list[dict[str, Any]]:
        return [_order_json(order, self.vehicles.values()) for order in self.orders.values()]

    def status_json(self) -> dict[str, Any]:
        """Table III figures over [0, now], keyed as the live `/status` (distance counts the
        granted lanes, as the core does)."""
        n = len(self.vehicles)
        vehicles = self.vehicles.values()
        return {
            "distance_m": round(sum(v.distance_m for v in vehicles), 2),
            "sim_s": round(self.now, 3),
            "makespan_s": round(self.last_delivery_s, 2),
            "pallets_delivered": sum(len(o.delivered) for o in self.orders.values()),
            "pallets_ordered": sum(len(g) for o in self.orders.values() for g in o.groups),
            "idle_pct": fleet_percent(sum(v.parked_s for v in vehicles), n, self.now),
            "waiting_pct": fleet_percent(sum(v.waiting_s for v in vehicles), n, self.now),
            "vehicles": len(self.vehicles),
            "held": sum(1 for v in vehicles if v.state == "held"),
            "live": False,
        }


def _order_json(order: OrderView, vehicles: Iterable[VehicleView]) -> dict[str, Any]:
    """The live service's order view (`server.status.order_view`) plus `in_flight`."""
    delivered = {d["mission"] for d in order.delivered}
    stops: dict[int, dict[str, Any]] = {}
    for mission in (m for group in order.groups for m in group):
        stop = stops.setdefault(_stop_of(mission), {"ordered": 0, "delivered": 0})
        stop["ordered"] += 1
        stop["delivered"] += mission in delivered
    in_flight = [
        {"mission": v.mission, "vehicle": v.id, "carrying": v.carrying is not None}
        for v in vehicles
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
