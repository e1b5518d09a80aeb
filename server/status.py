"""Read-only views of the service for REST and the web page: status, vehicles, orders."""

from __future__ import annotations

from typing import Any

from runrecord.result import LiveStatus
from server.core.scheduling.fleet_state import Position
from server.runtime import Service


def status(service: Service) -> dict[str, Any]:
    """The keys of `loadmaster sim --json`, measured live, plus `live: true` (built as the
    typed `LiveStatus`, served as plain JSON)."""
    core = service.core
    metrics = core.metrics
    finished = core.book.all_done and metrics.pallets_delivered > 0
    # a finished run is measured to its last delivery, as WAREHOUSim measures it
    span = metrics.makespan_s if finished else metrics.elapsed_s(core.now)
    row = metrics.table_row(span, at_last_delivery=finished)
    lifelong = metrics.lifelong(core.now)
    figures: LiveStatus = {
        "map": service.map_name,
        "orders": sorted(service.desk.orders),
        "vehicles": len(core.vehicles),
        "planner": core.parameters["planner"],
        "policy": core.parameters["policy"],
        "seed": core.parameters["seed"],
        "distance_m": row["distance_m"],
        "makespan_s": round(metrics.makespan_s, 2),
        "pallets_delivered": core.book.pallets_delivered,
        "pallets_ordered": core.book.pallets_ordered,
        "idle_pct": row["idle_pct"],
        "waiting_pct": row["waiting_pct"],
        "drop_gate_pct": row["drop_gate_pct"],
        "collisions": service.collisions,
        "footprint_overlaps": service.monitor.overlaps,
        "near_misses": service.monitor.near_misses,
        "lane_violations": service.lane_monitor.violations,
        "halted": service.halted,
        "recovering": sorted(core.recovering),
        "deadlock": service.deadlock,
        "order_violations": metrics.order_violations,
        "lower_bound_s": None,
        "decisions": metrics.decisions,
        "missions_handed_over": metrics.missions_handed_over,
        "pallets_lost": metrics.pallets_lost,
        "moves_held": metrics.moves_held,
        "wall_s": round(service.wall_s, 3),
        "sim_s": round(service.now(), 3),
        "live": True,
        "throughput_pallets_per_hour": lifelong["throughput_pallets_per_hour"],
        "lead_time_p50_s": lifelong["lead_time_p50_s"],
        "lead_time_p95_s": lifelong["lead_time_p95_s"],
        "orders_loaded": int(lifelong["orders_loaded"] or 0),
        "orders_open": int(lifelong["orders_open"] or 0),
    }
    return dict(figures)


def vehicle_view(service: Service, vehicle: str) -> dict[str, Any]:
    """One vehicle; `released` and `grants` are the lanes it holds (granted and not yet
    cleared), tail first, so a page opened mid-run draws its reservations at once."""
    core = service.core
    held = service.lanes_of(vehicle)
    record = core.vehicles.get(vehicle)
    pose = service.poses.get(vehicle)

    return {
        "id": vehicle,
        "dock": service.docks.owners.get(vehicle),
        "registered": record is not None,
        "connected": service.linked(vehicle),
        "lost": vehicle in service.lost,
        "pose": None
        if pose is None
        else {
            "x": pose.x,
            "y": pose.y,
            "theta": pose.theta,
            "v": pose.speed,
            "load": pose.load,
        },
        "phase": None if record is None else str(record.phase),
        "mission": None if record is None or record.mission is None else record.mission.id,
        "carrying": None if record is None else record.carrying,
        "position": None if record is None else _position(core.position_of(vehicle)),
        "route": [] if record is None else list(core.route_of(vehicle)),
        "held": None if record is None or record.held is None else record.held.reason,
        "released": [h.lane for h in held],
        "grants": [{"via": h.via, "lane": h.lane, "to": h.to} for h in held],
    }


def _position(position: Position) -> dict[str, Any]:
    """{"AtStation": {"node": ...}} or {"OnLane": {"lane": ..., "toward": ...}}."""
    return {type(position).__name__: vars(position)}


def vehicle_ids(service: Service) -> list[str]:
    return sorted(service.known_vehicles)


def vehicle_views(service: Service) -> list[dict[str, Any]]:
    """Every known vehicle's view, by id: `/vehicles` and the event stream's views."""
    return [vehicle_view(service, v) for v in vehicle_ids(service)]


def order_view(service: Service, order_id: str) -> dict[str, Any]:
    progress = service.core.book.orders[order_id]
    info = service.desk.orders[order_id]
    delivered = set(progress.delivered)
    missions = {m.id: m for group in progress.groups for m in group}
    stops: dict[int, dict[str, int]] = {}
    for mission in missions.values():
        stop = stops.setdefault(mission.stop, {"stop": mission.stop, "ordered": 0, "delivered": 0})
        if mission.id not in progress.withdrawn:
            stop["ordered"] += 1
        stop["delivered"] += mission.id in delivered
    if progress.done:
        state = (
            "withdrawn" if progress.withdrawn and len(delivered) < len(missions) else "completed"
        )
    else:
        state = "active" if progress.delivered else "waiting"
    return {
        "id": order_id,
        "truck": info.truck,
        "format": info.fmt,
        "added_s": round(info.added_s, 3),
        "state": state,
        "stops": [stops[k] for k in sorted(stops)],
        "loaded": [
            {"sequence": i, "mission": m, "pallet": missions[m].pallet, "stop": missions[m].stop}
            for i, m in enumerate(progress.delivered, start=1)
        ],
        "missions": [[m.id for m in group] for group in progress.groups],
        "withdrawn": sorted(progress.withdrawn),
    }
