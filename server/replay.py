"""`loadmaster replay RUN.jsonl`: the live page, fed from a run log instead of a fleet.

The log is the one WAREHOUSim (or the live service) writes: a header line, then records
`{"t", "event"|"output"|"poses", ...}` and possibly a closing `{"t", "result"}`. A replay clock
(play, pause, speed, seek) picks the time; `ReplayState` folds every record up to that time
into what the live service's endpoints report (vehicles, orders, Table III status), and
`/events` streams the records as they come due, as the live service does. After a seek the
stream first sends a `snapshot` record so the page can start over from the folded state.
"""

from __future__ import annotations

import argparse
import asyncio
import bisect
import json
import socket
import time
import webbrowser
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import shapely
import uvicorn
from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse, StreamingResponse
from pydantic import BaseModel, Field

from server.web import mount_web
from warehouse.errors import InputError
from warehouse.mapfile import load_map
from warehouse.model import Warehouse

REPO_ROOT = Path(__file__).resolve().parent.parent
STREAM_PERIOD_S = 0.1
"""How often (wall seconds) the event stream checks the clock and sends what came due."""


# --- reading the log ---------------------------------------------------------------------
@dataclass(frozen=True)
class RunLog:
    source: str
    header: dict[str, Any]
    records: list[dict[str, Any]]  # sorted by t (stable), header and result left out
    result: dict[str, Any] | None

    @property
    def end_s(self) -> float:
        return float(self.records[-1]["t"]) if self.records else 0.0


def read_log(path: Path) -> RunLog:
    """Parse a run log; `InputError` names the file and line of anything unreadable."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(str(path), f"cannot read the run log ({error})") from None
    header: dict[str, Any] | None = None
    records: list[dict[str, Any]] = []
    result: dict[str, Any] | None = None
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        record = _parse_line(path, number, line)
        if number == 1 or header is None:
            if record.get("header") != "loadmaster-run":
                raise InputError(f"{path}:{number}", "not a loadmaster run log (no header line)")
            header = record
        elif "result" in record:
            result = record["result"]
        else:
            records.append(record)
    if header is None:
        raise InputError(str(path), "the run log is empty")
    records.sort(key=lambda r: r["t"])
    return RunLog(str(path), header, records, result)


def _parse_line(path: Path, number: int, line: str) -> dict[str, Any]:
    try:
        record = json.loads(line)
    except json.JSONDecodeError as error:
        raise InputError(f"{path}:{number}", f"not JSON ({error.msg})") from None
    if not isinstance(record, dict):
        raise InputError(f"{path}:{number}", "a record must be a JSON object")
    if "header" not in record and not isinstance(record.get("t"), int | float):
        raise InputError(f"{path}:{number}", "record has no numeric time 't'")
    return record


# --- the map -------------------------------------------------------------------------------
def load_replay_map(log: RunLog) -> tuple[Warehouse, dict[str, Any]]:
    """The warehouse named in the log's header and its floorplan as GeoJSON polygons.

    A `.geojson`/`.json` map is a lane graph only (no floorplan); anything else goes through
    the MIF/MID reader. Relative paths are tried from the log's folder, then the repository.
    """
    name = log.header.get("map")
    if not isinstance(name, str) or not name:
        raise InputError(f"{log.source}:1", "the header names no map")
    path = _find_map(Path(name), Path(log.source).parent)
    if path is None:
        raise InputError(f"{log.source}:1", f"map {name} not found")
    if path.suffix.lower() in (".geojson", ".json"):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            return Warehouse.from_geojson(data), _feature_collection([])
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise InputError(str(path), f"not a lane graph GeoJSON ({error})") from None
    bundle = load_map(path)
    plan = bundle.floorplan
    features = [_polygon_feature(plan.floor, "floor"), _polygon_feature(plan.obstacles, "obstacle")]
    return bundle.warehouse, _feature_collection([f for f in features if f is not None])


def _find_map(path: Path, log_dir: Path) -> Path | None:
    candidates = [path] if path.is_absolute() else [path, log_dir / path, REPO_ROOT / path]
    return next((p for p in candidates if p.is_file()), None)


def _polygon_feature(geometry: shapely.Geometry, kind: str) -> dict[str, Any] | None:
    if geometry.is_empty:
        return None
    return {
        "type": "Feature",
        "geometry": shapely.geometry.mapping(geometry),
        "properties": {"kind": kind},
    }


def _feature_collection(features: list[dict[str, Any]]) -> dict[str, Any]:
    return {"type": "FeatureCollection", "features": features}


# --- folding records into state -------------------------------------------------------------
@dataclass
class VehicleView:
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
        n = max(1, len(self.vehicles))
        span = max(self.now, 1e-9)
        vehicles = self.vehicles.values()
        return {
            "distance_m": round(sum(v.distance_m for v in vehicles), 2),
            "sim_s": round(self.now, 3),
            "makespan_s": round(self.last_delivery_s, 2),
            "pallets_delivered": sum(len(o.delivered) for o in self.orders.values()),
            "pallets_ordered": sum(len(g) for o in self.orders.values() for g in o.groups),
            "idle_pct": round(100 * sum(v.parked_s for v in vehicles) / n / span, 2),
            "waiting_pct": round(100 * sum(v.waiting_s for v in vehicles) / n / span, 2),
            "vehicles": len(self.vehicles),
            "held": sum(1 for v in vehicles if v.state == "held"),
            "live": False,
        }


def _order_json(order: OrderView, vehicles: Any) -> dict[str, Any]:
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


# --- the clock -------------------------------------------------------------------------------
class ReplayClock:
    """Replay time from the wall clock: t = t0 + (wall - wall0) * speed while playing."""

    def __init__(self, end_s: float, speed: float = 1.0) -> None:
        self.end_s = end_s
        self.speed = speed
        self.playing = True
        self.seeks = 0  # bumped on every jump, so streams know to resend a snapshot
        self._t0 = 0.0
        self._wall0 = time.monotonic()

    def now(self) -> float:
        t = self._t0 + (time.monotonic() - self._wall0) * self.speed if self.playing else self._t0
        return min(max(t, 0.0), self.end_s)

    def set(self, playing: bool | None, speed: float | None, t: float | None) -> None:
        current = self.now()
        if t is not None:
            current = min(max(t, 0.0), self.end_s)
            self.seeks += 1
        if playing is not None:
            self.playing = playing
        if speed is not None:
            self.speed = speed
        if self.playing and current >= self.end_s and t is None and playing:
            current = 0.0  # play pressed at the end starts over
            self.seeks += 1
        self._t0, self._wall0 = current, time.monotonic()

    def as_json(self) -> dict[str, Any]:
        return {
            "mode": "replay",
            "t": round(self.now(), 3),
            "end_s": self.end_s,
            "playing": self.playing,
            "speed": self.speed,
        }


class Replay:
    """One log, one clock, and the folded state at the clock's time (refolded after a rewind)."""

    def __init__(self, log: RunLog, warehouse: Warehouse, floorplan: dict[str, Any]) -> None:
        self.log = log
        self.warehouse = warehouse
        self.floorplan = floorplan
        self.times = [float(r["t"]) for r in log.records]
        self.clock = ReplayClock(log.end_s)
        self._state = ReplayState(warehouse)
        self._applied = 0

    def due(self, t: float) -> int:
        """How many records have t' <= t."""
        return bisect.bisect_right(self.times, t)

    def state_at(self, t: float) -> ReplayState:
        target = self.due(t)
        if target < self._applied or t < self._state.now:
            self._state, self._applied = ReplayState(self.warehouse), 0
        for record in self.log.records[self._applied : target]:
            self._state.apply(record)
        self._applied = target
        self._state.advance(t)
        return self._state


# --- the app ---------------------------------------------------------------------------------
class ReplayControl(BaseModel):
    playing: bool | None = None
    speed: float | None = Field(default=None, gt=0, le=1000)
    t: float | None = None


def build_app(replay: Replay) -> FastAPI:
    """The live service's read endpoints, the page, `/replay` control and `/events`."""
    app = FastAPI(title="Loadmaster replay", docs_url=None, redoc_url=None)

    def now_state() -> ReplayState:
        return replay.state_at(replay.clock.now())

    @app.get("/map")
    async def lane_graph() -> dict[str, Any]:
        return replay.warehouse.to_geojson()

    @app.get("/map/floorplan")
    async def floorplan() -> dict[str, Any]:
        return replay.floorplan

    @app.get("/status")
    async def status() -> dict[str, Any]:
        return now_state().status_json() | replay.clock.as_json()

    @app.get("/vehicles")
    async def vehicles() -> list[dict[str, Any]]:
        return now_state().vehicles_json()

    @app.get("/orders")
    async def orders() -> list[dict[str, Any]]:
        return now_state().orders_json()

    @app.post("/orders")
    async def add_order() -> JSONResponse:
        return _problem(
            409, "Read-only replay", "a replay shows a recorded run; it takes no orders"
        )

    @app.get("/replay")
    async def replay_status() -> dict[str, Any]:
        return replay.clock.as_json() | {"log": replay.log.source}

    @app.post("/replay")
    async def replay_control(control: ReplayControl) -> dict[str, Any]:
        replay.clock.set(control.playing, control.speed, control.t)
        return replay.clock.as_json()

    @app.get("/events")
    async def events(request: Request) -> StreamingResponse:
        return StreamingResponse(
            _stream(replay, request),
            media_type="text/event-stream",
            headers={"Cache-Control": "no-cache"},
        )

    mount_web(app)
    return app


def _problem(status: int, title: str, detail: str) -> JSONResponse:
    return JSONResponse(
        {"type": "about:blank", "title": title, "status": status, "detail": detail},
        status_code=status,
        media_type="application/problem+json",
    )


async def _stream(replay: Replay, request: Request) -> AsyncIterator[str]:
    """Server-sent events: a snapshot on connect and after each seek, then records as due."""
    seeks, sent = -1, 0
    while not await request.is_disconnected():
        clock = replay.clock
        t = clock.now()
        target = replay.due(t)
        if seeks != clock.seeks or target < sent:
            seeks = clock.seeks
            state = replay.state_at(t)
            yield _sse({"t": round(t, 3), "snapshot": {"vehicles": state.vehicles_json()}})
        else:
            for record in replay.log.records[sent:target]:
                yield _sse(record)
        sent = target
        yield _sse({"t": round(t, 3), "clock": clock.as_json()})
        await asyncio.sleep(STREAM_PERIOD_S)


def _sse(record: dict[str, Any]) -> str:
    return f"data: {json.dumps(record, separators=(',', ':'))}\n\n"


# --- the command -----------------------------------------------------------------------------
def run(args: argparse.Namespace) -> int:
    log = read_log(args.log)
    warehouse, floorplan = load_replay_map(log)
    app = build_app(Replay(log, warehouse, floorplan))
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(("127.0.0.1", args.http_port))
    except OSError as error:
        raise InputError(f"--http-port {args.http_port}", f"cannot listen ({error})") from None
    host, port = sock.getsockname()[:2]
    url = f"http://{host}:{port}/"
    print(f"loadmaster replay: {url}", flush=True)
    if not args.no_browser and not webbrowser.open(url):
        print("loadmaster replay: no browser to open here; open the address yourself")
    config = uvicorn.Config(app, log_level="warning", timeout_graceful_shutdown=1)
    uvicorn.Server(config).run(sockets=[sock])
    return 0
