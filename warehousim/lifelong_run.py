"""Run WAREHOUSim lifelong: orders arrive over time (a random stream or a file of release
times), trucks come and go, the run stops at a horizon and reports steady-state figures.

What `loadmaster sim --stream RATE --horizon S` and `--arrivals FILE` call. The result keeps
the usual safety keys (collisions, deadlock, order violations) and adds the window's
throughput, lead times, utilisation and waiting (see `warehousim.lifelong.WindowStats`).
"""

from __future__ import annotations

from dataclasses import asdict, replace
from pathlib import Path
from typing import IO, Any

from runrecord.writer import RecordWriter
from warehouse.errors import InputError
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.oneway import LaneLayout
from warehousim.arrivals import Arrival, StreamMix, random_stream, read_arrivals
from warehousim.engine import Engine, SimConfig
from warehousim.lifelong import FleetTotals, WindowStats
from warehousim.runner import check_strategy_names


def _arrivals(
    warehouse: Warehouse,
    stream: float | None,
    arrivals_path: Path | None,
    horizon_s: float,
    seed: int,
) -> tuple[list[Arrival], dict[str, Any]]:
    if (stream is None) == (arrivals_path is None):
        raise InputError("loadmaster sim", "give one of --stream or --arrivals")
    if arrivals_path is not None:
        return read_arrivals(arrivals_path, warehouse), {"file": str(arrivals_path)}
    assert stream is not None
    mix = StreamMix()
    source = {"orders_per_hour": stream, "seed": seed, **asdict(mix)}
    return random_stream(warehouse, stream, horizon_s, seed, mix), source


def run_lifelong(
    map_path: Path,
    horizon_s: float,
    *,
    stream: float | None = None,
    arrivals_path: Path | None = None,
    warmup_s: float = 0.0,
    vehicles: int | None = None,
    planner: str = "munkres_sa",
    policy: str = "modified_bankers",
    seed: int = 0,
    log: IO[str] | None = None,
    config: SimConfig | None = None,
    lanes: LaneLayout = LaneLayout.ONE_WAY,
) -> dict[str, Any]:
    """One lifelong run to `horizon_s`, figures over [`warmup_s`, `horizon_s`]."""
    check_strategy_names(planner, policy)
    if not 0 <= warmup_s < horizon_s:
        raise InputError("--warmup", f"need 0 <= warm-up < horizon, got {warmup_s}, {horizon_s}")
    warehouse = load_map(map_path, lanes).warehouse
    arrivals, source = _arrivals(warehouse, stream, arrivals_path, horizon_s, seed)
    docks = [d.id for d in warehouse.docks]
    count = len(docks) if vehicles is None else vehicles
    if not 1 <= count <= len(docks):
        raise InputError(str(map_path), f"{count} vehicles asked for, the map has {len(docks)}")
    config = config or SimConfig()
    config = replace(
        config,
        supervisor=replace(config.supervisor, planner=planner, policy=policy, seed=seed),
        max_time_s=max(config.max_time_s, horizon_s),
    )
    writer = RecordWriter(log) if log else None
    if writer:
        writer.header(
            source="warehousim",
            map=str(map_path),
            arrivals=source,
            vehicles=count,
            lanes=str(lanes),
            config=asdict(config),
        )
    sink = writer.record if writer else None
    engine = Engine(warehouse, [], docks[:count], config, sink, arrivals, horizon_s, warmup_s)
    outcome = engine.run()
    metrics = engine.supervisor.metrics
    start = engine.window_start or FleetTotals.of(metrics, warmup_s)
    window = WindowStats(
        start, FleetTotals.of(metrics, engine.now), count, engine.delivery_times, engine.line
    )
    collisions = [v for v in outcome.violations if v.kind == "collision"]
    result: dict[str, Any] = {
        "map": str(map_path),
        "arrivals": source,
        "vehicles": count,
        "planner": planner,
        "policy": policy,
        "seed": seed,
        **window.as_dict(),
        "pallets_delivered": metrics.pallets_delivered,
        "collisions": len(collisions),
        "deadlock": outcome.deadlock,
        "deadlock_detail": outcome.deadlock_detail,
        "order_violations": metrics.order_violations
        + sum(1 for v in outcome.violations if v.kind == "loading-order"),
        "safety_violations": [asdict(v) for v in outcome.violations],
        "decisions": metrics.decisions,
        "moves_held": metrics.moves_held,
        "min_center_distance_m": round(outcome.min_center_distance_m, 3),
        "simulated_end_s": round(outcome.end_s, 2),
        "wall_s": round(outcome.wall_s, 4),
        "parameters": engine.supervisor.parameters,
        "timing": asdict(config.timing),
    }
    if writer:
        writer.result(outcome.end_s, result)
    return result
