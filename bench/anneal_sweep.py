"""Annealing parameters by experiment: makespan of Munkres + SA beside plain Munkres.

`python -m bench.anneal_sweep [--grid quick|cost|weight|station|full] [--seeds 3] [--order-sets 6]
[--large-only] [--workers 1]` prints JSON. Each setting of T (metres), alpha, I_max, the overlap
weight and min_vehicles runs WAREHOUSim on every instance with planner seeds
0 .. seeds-1; per instance it reports the mean makespan, its spread over seeds and its ratio to
plain Munkres (deterministic, one run) on the same instance. Settings are ranked by the mean of
those ratios (below 1: annealing pays). `quick` checks the defaults against their neighbours
and the paper's values; the product grids are the wider searches the defaults came from
(`station`: the charge per vehicle ahead at a loading station, `planning.stations`).

Instances: the paper's S1-S3 on maps/vmac2011 and on maps/narrow (the corridor map, single
slot lanes), seeded random orders of the same shape (two trucks, twelve pallets, one to three
stops) on both, and seeded orders for sixteen vehicles on maps/large. One run of a plan is
chaotic (a different first choice changes who meets whom later), so a setting is judged over
many instances, never on one.
"""

from __future__ import annotations

import argparse
import itertools
import json
import random
import statistics
import sys
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path
from typing import Any

from server.core.planning.annealing import PAPER_PARAMETERS
from warehouse.assets import REFERENCE_MAP, maps_dir
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.orders.missions import plan_missions
from warehouse.orders.model import Stop
from warehouse.orders.model import TruckOrder as OrderFile
from warehousim.engine import Engine, SimConfig, SimOrder
from warehousim.runner import SCENARIOS, load_truck_orders, scenario_files

MAPS = {"vmac2011": REFERENCE_MAP, "narrow": maps_dir() / "narrow.mif"}
LARGE = maps_dir() / "large.mif"
RANDOM_ORDER_SETS = 6
LARGE_ORDER_SETS = 2

Params = dict[str, float | int]
PRODUCT_GRIDS: dict[str, dict[str, tuple[float | int, ...]]] = {
    "cost": {"T": (1.0,), "min_vehicles": (0,), "overlap_weight": (0.0, 0.1, 0.3, 1.0)},
    "weight": {"T": (1.0,), "min_vehicles": (0,), "overlap_weight": (0.1, 0.3, 1.0)},
    "station": {"station_queue_m": (0.0, 20.0, 40.0, 80.0)},
    "full": {
        "T": (0.3, 1.0, 3.0, 10.0, 30.0),
        "alpha": (0.6, 0.9),
        "I_max": (10, 30),
        "min_vehicles": (0,),
        "overlap_weight": (0.03, 0.1, 0.3, 1.0),
    },
}
QUICK: tuple[Params, ...] = (
    {},  # the defaults
    {"min_vehicles": 0},  # anneal small fleets too
    {"min_vehicles": 0, "T": 10.0, "alpha": 0.9, "I_max": 30},  # hotter and longer
    {"min_vehicles": 0, "overlap_weight": 0.1},
    {"min_vehicles": 0, "overlap_weight": 1.0},
)
GRIDS = ("quick", *PRODUCT_GRIDS)


@dataclass(frozen=True)
class Instance:
    """A map and truck orders (by scenario name or by the seed that drew them)."""

    label: str
    map_path: Path
    scenario: str | None = None
    order_seed: int | None = None
    vehicles: int | None = None  # the first this many docks; all by default


def instances(order_sets: int = RANDOM_ORDER_SETS, large_only: bool = False) -> list[Instance]:
    if large_only:
        return [
            Instance(f"large-{v}/orders-{k}", LARGE, order_seed=k, vehicles=v)
            for v in (8, 16)
            for k in range(order_sets)
        ]
    out = [Instance(f"{m}/{s}", p, scenario=s) for m, p in MAPS.items() for s in SCENARIOS]
    out += [
        Instance(f"{m}/orders-{k}", p, order_seed=k)
        for m, p in MAPS.items()
        for k in range(order_sets)
    ]
    out += [Instance(f"large/orders-{k}", LARGE, order_seed=k) for k in range(LARGE_ORDER_SETS)]
    return out


@cache
def _warehouse(path: Path) -> Warehouse:
    return load_map(path).warehouse


def truck_orders(instance: Instance) -> list[SimOrder]:
    warehouse = _warehouse(instance.map_path)
    if instance.scenario is not None:
        return load_truck_orders(scenario_files(instance.scenario)[1], warehouse)
    assert instance.order_seed is not None
    rng = random.Random(instance.order_seed)
    pallets = [n.pallet for n in warehouse.loading_stations if n.pallet]
    trucks = [n.id for n in warehouse.trucks]
    per_truck = 12 // len(trucks) if len(trucks) <= 2 else 10
    orders = []
    for truck in trucks:
        counts = [0] * rng.randint(1, 3)
        for _ in range(per_truck):
            counts[rng.randrange(len(counts))] += 1
        stops = [_stop(rng, pallets, c) for c in counts if c]
        order = OrderFile(id=f"{truck}-{instance.order_seed}", truck=truck, stops=stops)
        groups = plan_missions(order, order.id or truck, warehouse)
        orders.append(SimOrder(order.id or truck, tuple(tuple(g) for g in groups)))
    return orders


def _stop(rng: random.Random, pallets: list[str], count: int) -> Stop:
    chosen: dict[str, int] = {}
    for _ in range(count):
        pallet = rng.choice(pallets)
        chosen[pallet] = chosen.get(pallet, 0) + 1
    return Stop(pallets=chosen)


def makespan(instance: Instance, planner: str, params: Params, seed: int) -> float | None:
    """Makespan of one clean run (None if it deadlocked or broke a rule)."""
    warehouse = _warehouse(instance.map_path)
    base = SimConfig()
    config = replace(
        base,
        supervisor=replace(
            base.supervisor, planner=planner, planner_params=dict(params), seed=seed
        ),
    )
    orders = truck_orders(instance)
    docks = [d.id for d in warehouse.docks][: instance.vehicles]
    engine = Engine(warehouse, orders, docks, config)
    outcome = engine.run()
    metrics = engine.supervisor.metrics
    delivered = metrics.pallets_delivered == sum(len(g) for o in orders for g in o.groups)
    clean = delivered and not outcome.deadlock and not outcome.violations
    return round(outcome.makespan_s, 2) if clean else None


def settings(grid: str) -> list[tuple[str, str, Params]]:
    """(label, planner, parameters): the paper's SA, then the grid's settings."""
    if grid == "quick":
        points = list(QUICK)
    else:
        axes = PRODUCT_GRIDS[grid]
        points = [dict(zip(axes, v, strict=True)) for v in itertools.product(*axes.values())]
    out: list[tuple[str, str, Params]] = [("paper", "munkres_sa", dict(PAPER_PARAMETERS))]
    for params in points:
        label = ",".join(f"{k}={v}" for k, v in params.items()) or "defaults"
        out.append((label, "munkres_sa", params))
    return out


def _job(job: tuple[Instance, str, Params, int]) -> float | None:
    return makespan(*job)


def _jobs(
    cases: list[Instance], grid: list[tuple[str, str, Params]], seeds: int
) -> Iterator[tuple[Instance, str, Params, int]]:
    for case in cases:
        yield case, "munkres", {}, 0
        for _, planner, params in grid:
            for seed in range(seeds):
                yield case, planner, params, seed


def summarise(
    cases: list[Instance],
    grid: list[tuple[str, str, Params]],
    seeds: int,
    spans: list[float | None],
) -> dict[str, Any]:
    it = iter(spans)
    munkres: dict[str, float | None] = {}
    runs: dict[str, dict[str, list[float | None]]] = {label: {} for label, _, _ in grid}
    for case in cases:
        munkres[case.label] = next(it)
        for label, _, _ in grid:
            runs[label][case.label] = [next(it) for _ in range(seeds)]
    table = {}
    for label, planner, params in grid:
        per_case: dict[str, Any] = {}
        ratios = []
        for case in cases:
            got = [s for s in runs[label][case.label] if s is not None]
            base = munkres[case.label]
            entry: dict[str, Any] = {"munkres_s": base, "failed": seeds - len(got)}
            if got and base:
                mean = statistics.fmean(got)
                ratios.append(mean / base)
                entry.update(
                    mean_s=round(mean, 2),
                    spread_s=round(max(got) - min(got), 2),
                    ratio=round(mean / base, 4),
                )
            per_case[case.label] = entry
        table[label] = {
            "planner": planner,
            "parameters": params,
            "mean_ratio_to_munkres": round(statistics.fmean(ratios), 4) if ratios else None,
            "instances_better": sum(r < 1 - 1e-9 for r in ratios),
            "instances_worse": sum(r > 1 + 1e-9 for r in ratios),
            "max_spread_s": max((e.get("spread_s", 0.0) for e in per_case.values()), default=0),
            "failed_runs": sum(e["failed"] for e in per_case.values()),
            "instances": per_case,
        }
    ranked = sorted(table, key=lambda k: table[k]["mean_ratio_to_munkres"] or 9.0)
    return {"ranking": ranked, "settings": table}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--grid", choices=GRIDS, default="quick")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--order-sets", type=int, default=RANDOM_ORDER_SETS)
    parser.add_argument("--large-only", action="store_true", help="8 and 16 AGVs on maps/large")
    args = parser.parse_args()
    cases, grid = instances(args.order_sets, args.large_only), settings(args.grid)
    jobs = list(_jobs(cases, grid, args.seeds))
    spans: list[float | None] = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for done, span in enumerate(pool.map(_job, jobs, chunksize=4), start=1):
            spans.append(span)
            if done % 20 == 0 or done == len(jobs):
                print(f"\r{done}/{len(jobs)} runs", end="", file=sys.stderr)
    print(file=sys.stderr)
    summary = summarise(cases, grid, args.seeds, spans)
    print(
        json.dumps(
            {
                "benchmark": "anneal_sweep",
                "grid": args.grid,
                "seeds": args.seeds,
                "instances": [c.label for c in cases],
                **summary,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
