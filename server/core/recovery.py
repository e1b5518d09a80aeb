"""The supervisor's safety state as a JSON-ready value, and a restored supervisor built from it.

A shell stores `snapshot(core)` after every event that changed it, in the same transaction as
the deliveries that event caused and before any command it produced is sent, so what a vehicle
was ever told is always in the store. `restore(core, data)` puts a fresh supervisor (orders
already added) back into that state: every vehicle, who holds which lane in which order, the
transient node and tail locks, pallets and timers. Restored vehicles count as lost until they
resume, and those out on the floor are `recovering`: nothing is granted until each of them has
resumed, been found misplaced or been declared lost.

Metrics are not part of the state: a restarted supervisor measures from its restart.
"""

from __future__ import annotations

from typing import Any

from server.core.scheduling.fleet_state import AtStation, FleetState, OnLane, Position
from server.core.supervisor import Phase, Supervisor, TimerKind, VehicleRecord

SNAPSHOT_VERSION = 1


def snapshot(core: Supervisor) -> dict[str, Any]:
    fleet = core.fleet
    return {
        "version": SNAPSHOT_VERSION,
        "now": core.now,
        "vehicles": {
            r.id: {
                "dock": r.dock,
                "phase": r.phase.value,
                "mission": r.mission.id if r.mission else None,
                "carrying": r.carrying,
                "busy": r.busy,
                "ready": r.ready,
                "needs_route": r.needs_route,
                "lifted_pallet": r.lifted_pallet,
            }
            for r in core.vehicles.values()
        },
        "positions": {v: _position_out(p) for v, p in fleet.positions.items()},
        "paths": {v: list(path) for v, path in fleet.paths.items()},
        "queues": {lane: list(q) for lane, q in fleet.queues.items()},
        "node_locks": dict(core.node_locks),
        "tails": {v: list(tail) for v, tail in core.tails.items()},
        "pallet_ready": dict(core.pallet_ready),
        "timers": [[t.time, t.kind.value, t.subject] for t in core.timers],
    }


def restore(core: Supervisor, data: dict[str, Any]) -> None:
    """Put `core` (fresh, its orders added) into the stored state; ValueError if it does not fit
    the map or the orders."""
    if data.get("version") != SNAPSHOT_VERSION:
        raise ValueError(f"stored supervisor state has version {data.get('version')!r}")
    if core.vehicles:
        raise ValueError("restore needs a supervisor without vehicles")
    try:
        _restore(core, data)
    except (KeyError, TypeError) as error:
        raise ValueError(f"stored supervisor state does not fit: {error!r}") from None


def _restore(core: Supervisor, data: dict[str, Any]) -> None:
    now = max(core.now, float(data["now"]))
    core.now = now
    positions = {v: _position_in(p) for v, p in data["positions"].items()}
    paths = {v: tuple(path) for v, path in data["paths"].items()}
    queues = {lane: tuple(q) for lane, q in data["queues"].items()}
    fleet = FleetState(core.warehouse, positions, paths, queues)
    fleet.check()
    for vehicle, stored in data["vehicles"].items():
        mission = core.book.mission(stored["mission"]) if stored["mission"] else None
        record = VehicleRecord(
            vehicle,
            stored["dock"],
            phase=Phase(stored["phase"]),
            mission=mission,
            carrying=stored["carrying"],
            ready=bool(stored["ready"]),
            ready_since=now,
            busy=bool(stored["busy"]),
            needs_route=bool(stored["needs_route"]),
            lost_since=now,
            lifted_pallet=bool(stored["lifted_pallet"]),
        )
        core.vehicles[vehicle] = record
        core.metrics.add_vehicle(vehicle)
        core.metrics.parked(vehicle, vehicle not in positions)
    unknown = set(positions) - set(core.vehicles)
    if unknown:
        raise ValueError(f"stored lanes are held by unknown vehicles {sorted(unknown)}")
    core.fleet = fleet
    core.node_locks = dict(data["node_locks"])
    core.tails = {v: (tail[0], tail[1]) for v, tail in data["tails"].items()}
    core.pallet_ready.update({s: bool(r) for s, r in data["pallet_ready"].items()})
    for time, kind, subject in data["timers"]:
        core.start_timer(float(time), TimerKind(kind), subject)
    core.recovering = set(positions)


def _position_out(position: Position) -> list[str]:
    if isinstance(position, AtStation):
        return ["station", position.node]
    return ["lane", position.lane, position.toward]


def _position_in(stored: list[str]) -> Position:
    if stored[0] == "station":
        return AtStation(stored[1])
    return OnLane(stored[1], stored[2])
