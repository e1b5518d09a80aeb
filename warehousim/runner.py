"""Run WAREHOUSim on files (a map, truck orders) and report the paper's Table III as a dict.

This is what `loadmaster sim`, the benchmarks and the demo's comparison call. The result
records everything needed to reproduce the run: map, orders, vehicles, planner (with its
parameters), policy, seed, the simulator's timing assumptions and the whole settings tree
(`server.core.settings`) that WAREHOUSim's configuration was derived from.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import IO, Any

from runrecord.result import RunResult
from runrecord.writer import RecordWriter
from server.core.planning import PLANNER_NAMES
from server.core.scheduling.policies import POLICY_NAMES
from server.core.settings import Settings
from warehouse.assets import REFERENCE_MAP, SCENARIOS, scenario_orders
from warehouse.errors import InputError
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.oneway import LaneLayout
from warehouse.orders import plan_missions, read_order_file
from warehousim.bounds import distance_bound, makespan_bound
from warehousim.engine import Engine, SimConfig, SimOrder
from warehousim.leg_times import LegTimes


def scenario_files(name: str) -> tuple[Path, list[Path]]:
    """The reference warehouse and the order files of paper scenario `name` (s1, s2, s3).

    Both ship as package data (`warehouse.assets`), so an installed copy finds them too.
    """
    try:
        orders = scenario_orders(name)
    except KeyError:
        raise InputError(name, f"unknown scenario; choose one of {', '.join(SCENARIOS)}") from None
    if not orders:
        raise InputError(name, "the scenario's order files are missing from this installation")
    return REFERENCE_MAP, orders


def load_truck_orders(paths: Sequence[Path], warehouse: Warehouse) -> list[SimOrder]:
    orders: list[SimOrder] = []
    seen: set[str] = set()
    for path in paths:
        sourced = read_order_file(path)
        order = sourced.order
        order_id = order.id or path.stem
        if order_id in seen:
            raise InputError(str(path), f"order id {order_id!r} is used by another file")
        seen.add(order_id)
        groups = plan_missions(order, order_id, warehouse, sourced.source)
        orders.append(SimOrder(order_id, tuple(tuple(g) for g in groups)))
    return orders


def check_strategy_names(planner: str, policy: str) -> None:
    """InputError naming the option and the known names for a planner or policy we lack."""
    if planner not in PLANNER_NAMES:
        raise InputError(
            "--planner", f"unknown planner {planner!r}; choose one of {', '.join(PLANNER_NAMES)}"
        )
    if policy not in POLICY_NAMES:
        raise InputError(
            "--policy", f"unknown policy {policy!r}; choose one of {', '.join(POLICY_NAMES)}"
        )


def sim_config(settings: Settings) -> SimConfig:
    """WAREHOUSim's configuration, derived from the settings tree."""
    return SimConfig(settings.supervisor, settings.timing, settings.vehicle, settings.sim)


def run_simulation(
    map_path: Path,
    order_paths: Sequence[Path],
    vehicles: int | None = None,
    planner: str | None = None,
    policy: str | None = None,
    seed: int | None = None,
    log: IO[str] | None = None,
    settings: Settings | None = None,
    lanes: LaneLayout | None = None,
    inspect: Callable[[Engine], None] | None = None,
) -> RunResult:
    """One run of `settings` (default: the `default` preset); planner, policy, seed and lanes,
    where given, override the tree's values. `inspect` sees the engine after the run (a
    benchmark counting what the vehicles did)."""
    settings = (settings or Settings()).overridden(
        planner=planner, policy=policy, seed=seed, lanes=lanes
    )
    lanes = settings.layout.lanes
    check_strategy_names(settings.supervisor.planner, settings.supervisor.policy)
    bundle = load_map(map_path, lanes)
    warehouse = bundle.warehouse
    orders = load_truck_orders(order_paths, warehouse)
    docks = [d.id for d in warehouse.docks]
    count = len(docks) if vehicles is None else vehicles
    if not 1 <= count <= len(docks):
        raise InputError(
            str(map_path), f"{count} vehicles asked for, the map has {len(docks)} docks"
        )
    config = sim_config(settings)
    writer = RecordWriter(log) if log else None
    if writer:
        writer.header(
            source="warehousim",
            map=str(map_path),
            orders=[str(p) for p in order_paths],
            vehicles=count,
            lanes=str(lanes),
            config=asdict(config),
        )
    engine = Engine(warehouse, orders, docks[:count], config, log=writer.record if writer else None)
    outcome = engine.run()
    if inspect is not None:
        inspect(engine)
    supervisor = engine.supervisor
    metrics = supervisor.metrics
    row = metrics.table_row(outcome.makespan_s, at_last_delivery=True)
    groups = [o.groups for o in orders]
    legs = LegTimes(warehouse, config.agv, config.timing)
    timing, pipelined = config.timing, config.supervisor.pipeline_depth > 0
    lower = makespan_bound(groups, docks[:count], legs, timing.lift_s, timing.drop_s, pipelined)
    least_m = distance_bound(groups, docks[:count], supervisor.router.distance)
    collisions = [v for v in outcome.violations if v.kind == "collision"]
    result: RunResult = {
        "map": str(map_path),
        "orders": [str(p) for p in order_paths],
        "vehicles": count,
        "lanes": str(lanes),
        "planner": config.supervisor.planner,
        "policy": config.supervisor.policy,
        "seed": config.supervisor.seed,
        "distance_m": row["distance_m"],
        "makespan_s": row["makespan_s"],
        "idle_pct": row["idle_pct"],
        "waiting_pct": row["waiting_pct"],
        "drop_gate_pct": row["drop_gate_pct"],
        "pallets_delivered": metrics.pallets_delivered,
        "pallets_ordered": supervisor.book.pallets_ordered,
        "collisions": len(collisions),
        "deadlock": outcome.deadlock,
        "deadlock_detail": outcome.deadlock_detail,
        "order_violations": metrics.order_violations
        + sum(1 for v in outcome.violations if v.kind == "loading-order"),
        "safety_violations": [asdict(v) for v in outcome.violations],
        "lower_bound_s": _rounded(lower.seconds),
        "gap_to_lower_bound_pct": _gap_pct(outcome.makespan_s, lower.seconds),
        "distance_bound_m": _rounded(least_m),
        "gap_to_distance_bound_pct": _gap_pct(metrics.distance_m, least_m),
        "bounds": {
            "work_s": _rounded(lower.work_s),
            "chain_s": _rounded(lower.chain_s),
            "longest_mission_s": _rounded(lower.longest_mission_s),
        },
        "decisions": metrics.decisions,
        "missions_handed_over": metrics.missions_handed_over,
        "pallets_lost": metrics.pallets_lost,
        "moves_held": metrics.moves_held,
        "min_center_distance_m": round(outcome.min_center_distance_m, 3),
        "simulated_end_s": round(outcome.end_s, 2),
        "wall_s": round(outcome.wall_s, 4),
        "parameters": supervisor.parameters,
        "timing": asdict(config.timing),
        "settings": settings.recorded(),
    }
    if writer:
        writer.result(outcome.end_s, result)
    return result


def run_scenario(name: str, **kwargs: Any) -> RunResult:
    map_path, order_paths = scenario_files(name)
    result = run_simulation(map_path, order_paths, **kwargs)
    result["scenario"] = name
    return result


def _rounded(bound: float) -> float | None:
    """A bound for JSON: None where there is none (a station no vehicle can reach)."""
    return round(bound, 2) if math.isfinite(bound) else None


def _gap_pct(observed: float, bound: float) -> float | None:
    """How far above its lower bound a figure is, in percent (None without a bound)."""
    if not (math.isfinite(bound) and bound > 0 and observed):
        return None
    return round(100 * (observed / bound - 1), 2)
