"""Run WAREHOUSim lifelong: orders arrive over time (a random stream or a file of release
times), trucks come and go, the run stops at a horizon and reports steady-state figures.

What `loadmaster sim --stream RATE --horizon S` and `--arrivals FILE` call. The result keeps
the usual safety keys (collisions, deadlock, order violations) and adds the window's
throughput, lead times, utilisation and waiting (see `warehousim.lifelong.WindowStats`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import IO, Any

from runrecord.result import LifelongResult
from runrecord.writer import RecordWriter
from server.core.settings import LifelongSettings, Settings
from warehouse.errors import InputError
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.oneway import LaneLayout
from warehousim.arrivals import Arrival, random_stream, read_arrivals
from warehousim.engine import Engine, SimConfig
from warehousim.leg_times import LegTimes
from warehousim.lifelong import FleetTotals, WindowStats
from warehousim.lifelong_bound import ThroughputBound, throughput_bound
from warehousim.runner import check_strategy_names, sim_config


def _arrivals(
    warehouse: Warehouse,
    stream: float | None,
    arrivals_path: Path | None,
    horizon_s: float,
    seed: int,
    lifelong: LifelongSettings,
) -> tuple[list[Arrival], dict[str, Any]]:
    if (stream is None) == (arrivals_path is None):
        raise InputError("loadmaster sim", "give one of --stream or --arrivals")
    if arrivals_path is not None:
        return read_arrivals(arrivals_path, warehouse), {"file": str(arrivals_path)}
    assert stream is not None
    source = {"orders_per_hour": stream, "seed": seed, **asdict(lifelong)}
    return random_stream(warehouse, stream, horizon_s, seed, lifelong), source


def run_lifelong(
    map_path: Path,
    horizon_s: float,
    *,
    stream: float | None = None,
    arrivals_path: Path | None = None,
    warmup_s: float = 0.0,
    vehicles: int | None = None,
    planner: str | None = None,
    policy: str | None = None,
    seed: int | None = None,
    log: IO[str] | None = None,
    settings: Settings | None = None,
    lanes: LaneLayout | None = None,
) -> LifelongResult:
    """One lifelong run of `settings` to `horizon_s`, figures over [`warmup_s`, `horizon_s`];
    planner, policy, seed and lanes, where given, override the tree's values."""
    settings = (settings or Settings()).overridden(
        planner=planner, policy=policy, seed=seed, lanes=lanes
    )
    check_strategy_names(settings.supervisor.planner, settings.supervisor.policy)
    if not 0 <= warmup_s < horizon_s:
        raise InputError("--warmup", f"need 0 <= warm-up < horizon, got {warmup_s}, {horizon_s}")
    warehouse = load_map(map_path, settings.layout.lanes).warehouse
    return run_lifelong_on(
        warehouse,
        str(map_path),
        horizon_s,
        stream=stream,
        arrivals_path=arrivals_path,
        warmup_s=warmup_s,
        vehicles=vehicles,
        log=log,
        settings=settings,
    )


def run_lifelong_on(
    warehouse: Warehouse,
    map_name: str,
    horizon_s: float,
    *,
    stream: float | None = None,
    arrivals_path: Path | None = None,
    warmup_s: float = 0.0,
    vehicles: int | None = None,
    log: IO[str] | None = None,
    settings: Settings | None = None,
) -> LifelongResult:
    """`run_lifelong` on a lane graph already built (a map file's, or one made in code for a
    benchmark at a scale no drawing in the repository has)."""
    settings = settings or Settings()
    lanes = settings.layout.lanes
    arrivals, source = _arrivals(
        warehouse, stream, arrivals_path, horizon_s, settings.supervisor.seed, settings.lifelong
    )
    docks = [d.id for d in warehouse.docks]
    count = len(docks) if vehicles is None else vehicles
    if not 1 <= count <= len(docks):
        raise InputError(map_name, f"{count} vehicles asked for, the map has {len(docks)}")
    config = sim_config(settings)
    config = replace(
        config, sim=replace(config.sim, max_time_s=max(config.sim.max_time_s, horizon_s))
    )
    writer = RecordWriter(log) if log else None
    if writer:
        writer.header(
            source="warehousim",
            map=map_name,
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
    bound = _bound(engine, arrivals, docks[:count], window, config)
    throughput = window.as_dict()["throughput_pallets_per_hour"]
    collisions = [v for v in outcome.violations if v.kind == "collision"]
    result: LifelongResult = {
        "map": map_name,
        "arrivals": source,
        "vehicles": count,
        "planner": config.supervisor.planner,
        "policy": config.supervisor.policy,
        "seed": config.supervisor.seed,
        **window.as_dict(),
        "throughput_bound_pallets_per_hour": round(bound.per_hour, 2),
        "throughput_bound_limit": bound.limit,
        "bound_over_throughput": round(bound.per_hour / throughput, 3) if throughput else None,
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
        "settings": settings.recorded(),
    }
    if writer:
        writer.result(outcome.end_s, result)
    return result


def _bound(
    engine: Engine,
    arrivals: Sequence[Arrival],
    docks: Sequence[str],
    window: WindowStats,
    config: SimConfig,
) -> ThroughputBound:
    """The window's interference-free throughput bound (`warehousim.lifelong_bound`)."""
    ordered = [
        mission
        for arrival in arrivals
        if arrival.at <= window.end.at
        for group in arrival.order.groups
        for mission in group
    ]
    before = sum(1 for t in engine.delivery_times if t < window.start.at)
    legs = LegTimes(engine.warehouse, config.agv, config.timing)
    timing = config.timing
    return throughput_bound(
        ordered,
        before,
        len(docks),
        docks,
        window.span_s,
        legs,
        timing.lift_s,
        timing.drop_s,
        config.supervisor.pallet_respawn_s,
    )
