"""Pipelined loading: S1-S3 in WAREHOUSim with pipeline depth 0 (the paper's strict stop
groups), 1 and 2, side by side.

`python -m bench.pipelining [--seeds 5] [--random 40]` prints JSON: for each scenario and
depth the figures of seed 0 and the mean makespan over seeds 0..n-1 (the planner's seed), each
depth's ratio to depth 0, and whether every run was clean (all delivered, in loading order, no
collision or deadlock). Then, on each map in `MAPS`, `--random` seeded random orders (one per
truck, 1-4 stops of 1-3 pallets) for 1 vehicle up to as many as the map has docks: per depth
the clean runs and the mean makespan ratio to depth 0 on the same orders. The drop order is
checked by WAREHOUSim's own loading-order checker, independently of the mission book.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
from dataclasses import replace
from typing import Any

from runrecord.result import RunResult, is_clean
from server.core.config import SupervisorConfig
from warehouse.assets import maps_dir
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.oneway import LaneLayout
from warehouse.orders import plan_missions
from warehouse.orders.model import Stop, TruckOrder
from warehousim.engine import Engine, SimConfig, SimOrder
from warehousim.runner import SCENARIOS, run_scenario

DEPTHS = (0, 1, 2)
MAPS = ("vmac2011", "narrow", "large")
KEYS = ("makespan_s", "waiting_pct", "idle_pct", "distance_m", "moves_held")


def run(scenario: str, depth: int, seed: int) -> RunResult:
    """One default-strategy run of `scenario` with the given pipeline depth."""
    config = SimConfig(supervisor=replace(SupervisorConfig(), pipeline_depth=depth))
    return run_scenario(scenario, seed=seed, config=config)


def compare(scenario: str, seeds: int) -> dict[str, Any]:
    rows: dict[str, Any] = {}
    for depth in DEPTHS:
        results = [run(scenario, depth, seed) for seed in range(seeds)]
        first: dict[str, Any] = dict(results[0])
        rows[str(depth)] = {
            **{k: first[k] for k in KEYS},
            "makespan_mean_s": round(statistics.fmean(r["makespan_s"] for r in results), 2),
            "clean": sum(is_clean(r) for r in results),
            "runs": len(results),
        }
    strict = rows["0"]
    for row in rows.values():
        row["makespan_ratio_to_depth_0"] = round(row["makespan_s"] / strict["makespan_s"], 3)
        row["mean_ratio_to_depth_0"] = round(row["makespan_mean_s"] / strict["makespan_mean_s"], 3)
    return rows


def random_orders(warehouse: Warehouse, rng: random.Random) -> list[SimOrder]:
    """One order per truck with 1-4 stops of 1-3 pallets of random types."""
    kinds = sorted({n.pallet for n in warehouse.loading_stations if n.pallet is not None})
    orders = []
    for truck in warehouse.trucks:
        stops = []
        for _ in range(rng.randint(1, 4)):
            counts: dict[str, int] = {}
            for _ in range(rng.randint(1, 3)):
                kind = rng.choice(kinds)
                counts[kind] = counts.get(kind, 0) + 1
            stops.append(Stop(pallets=counts))
        order_id = f"R-{truck.id}"
        order = TruckOrder(id=order_id, truck=truck.id, stops=stops)
        groups = plan_missions(order, order_id, warehouse)
        orders.append(SimOrder(order_id, tuple(tuple(g) for g in groups)))
    return orders


def random_run(
    warehouse: Warehouse, orders: list[SimOrder], vehicles: int, depth: int
) -> tuple[bool, float]:
    """(clean, makespan) of one WAREHOUSim run."""
    config = SimConfig(supervisor=replace(SupervisorConfig(), pipeline_depth=depth))
    docks = [d.id for d in warehouse.docks][:vehicles]
    engine = Engine(warehouse, orders, docks, config)
    outcome = engine.run()
    book = engine.supervisor.book
    clean = (
        outcome.finished
        and not outcome.deadlock
        and not outcome.violations
        and engine.supervisor.metrics.order_violations == 0
        and book.pallets_delivered == book.pallets_ordered
    )
    return clean, outcome.makespan_s


def random_sweep(name: str, runs: int) -> dict[str, Any]:
    """`runs` seeded random order sets on map `name`, each at every depth."""
    warehouse = load_map(maps_dir() / f"{name}.mif", LaneLayout.ONE_WAY).warehouse
    clean = {depth: 0 for depth in DEPTHS}
    ratios: dict[int, list[float]] = {depth: [] for depth in DEPTHS}
    for seed in range(runs):
        rng = random.Random(seed)
        orders = random_orders(warehouse, rng)
        vehicles = rng.randint(1, len(warehouse.docks))
        spans = {}
        for depth in DEPTHS:
            ok, spans[depth] = random_run(warehouse, orders, vehicles, depth)
            clean[depth] += ok
        for depth in DEPTHS:
            ratios[depth].append(spans[depth] / spans[0])
    return {
        str(depth): {
            "runs": runs,
            "clean": clean[depth],
            "makespan_ratio_to_depth_0_mean": round(statistics.fmean(ratios[depth]), 3),
            "worst_ratio": round(max(ratios[depth]), 3),
        }
        for depth in DEPTHS
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--random", type=int, default=40)
    args = parser.parse_args()
    table = {scenario: compare(scenario, args.seeds) for scenario in SCENARIOS}
    randoms = {name: random_sweep(name, args.random) for name in MAPS} if args.random else {}
    print(
        json.dumps(
            {"benchmark": "pipelining", "depths": DEPTHS, "scenarios": table, "random": randoms},
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
