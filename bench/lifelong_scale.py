"""Whole lifelong runs with large fleets: wall and CPU time, memory, throughput, safety.

`python -m bench.lifelong_scale [--vehicles 25 50 100] [--horizon 3600] [--stream 200]
[--seed 0]` prints JSON. No floorplan in the repository has a hundred docks, so the lane graph
is a synthetic grid (`warehouse.synthetic`: 8 m between intersections, capacity-2 lanes,
stations as leaves around the border) sized for the fleet: one dock per vehicle, eight
loading stations and eight trucks. Orders are a seeded random stream (`--stream` orders per
hour, the default mix of stops and pallets); the run is WAREHOUSim's lifelong mode with the
default settings to the horizon, figures after a warm-up of a tenth of it.

Each fleet runs in a process of its own so its peak resident memory is its own. Besides the
lifelong figures (throughput, lead times, utilisation, waiting, collisions, deadlock) it
reports `offered_pallets_per_hour` (pallets in the orders released after the warm-up, per
hour): throughput cannot exceed it in steady state, so the ratio says whether the fleet or
the demand is the limit.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from collections.abc import Sequence
from typing import Any

from server.core.settings import Settings
from warehouse.synthetic import GridSpec, grid_warehouse
from warehousim.arrivals import random_stream
from warehousim.lifelong_run import run_lifelong_on

STATIONS = 8  # loading stations, and trucks
SPACING_M = 8.0


def grid_for(vehicles: int) -> GridSpec:
    """The smallest grid about 1.2:1 whose border holds a dock per vehicle and the stations."""
    needed = vehicles + 2 * STATIONS
    columns = 4
    while True:
        rows = max(3, round(columns / 1.2))
        if 2 * (columns + rows) - 4 >= needed:
            break
        columns += 1
    return GridSpec(
        columns=columns,
        rows=rows,
        spacing_m=SPACING_M,
        docks=vehicles,
        loading=STATIONS,
        trucks=STATIONS,
        capacity=2,
        seed=1,
    )


def run_one(vehicles: int, horizon_s: float, stream: float, seed: int) -> dict[str, Any]:
    spec = grid_for(vehicles)
    warehouse = grid_warehouse(spec)
    warmup_s = horizon_s / 10
    settings = Settings().overridden(seed=seed)
    started, cpu = time.perf_counter(), time.process_time()
    result = run_lifelong_on(
        warehouse,
        warehouse.name,
        horizon_s,
        stream=stream,
        warmup_s=warmup_s,
        vehicles=vehicles,
        settings=settings,
    )
    wall, cpu = time.perf_counter() - started, time.process_time() - cpu
    arrivals = random_stream(warehouse, stream, horizon_s, seed)
    offered = sum(len(group) for a in arrivals if a.at >= warmup_s for group in a.order.groups) / (
        (horizon_s - warmup_s) / 3600
    )
    keys = (
        "throughput_pallets_per_hour",
        "throughput_bound_pallets_per_hour",
        "throughput_bound_limit",
        "bound_over_throughput",
        "lead_time_p50_s",
        "lead_time_p95_s",
        "utilisation_pct",
        "waiting_pct",
        "idle_pct",
        "orders_released",
        "orders_loaded",
        "pallets_delivered",
        "collisions",
        "deadlock",
        "order_violations",
        "decisions",
    )
    return {
        "vehicles": vehicles,
        "grid": f"{spec.columns}x{spec.rows}",
        "nodes": len(warehouse.nodes),
        "lanes": len(warehouse.lanes),
        "horizon_s": horizon_s,
        "warmup_s": warmup_s,
        "orders_per_hour": stream,
        "seed": seed,
        "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1),
        "peak_rss_mib": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "offered_pallets_per_hour": round(offered, 1),
        "throughput_over_offered": round(result["throughput_pallets_per_hour"] / offered, 3)
        if offered and math.isfinite(offered)
        else None,
        **{key: result[key] for key in keys},
    }


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, nargs="+", default=[25, 50, 100])
    parser.add_argument("--horizon", type=float, default=3600.0, help="simulated seconds")
    parser.add_argument("--stream", type=float, default=200.0, help="orders per hour")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(run_one(args.vehicles[0], args.horizon, args.stream, args.seed)))
        return
    runs = []
    for vehicles in args.vehicles:
        command = [sys.executable, "-m", "bench.lifelong_scale", "--one", "--vehicles"]
        command += [str(vehicles), "--horizon", str(args.horizon), "--stream", str(args.stream)]
        command += ["--seed", str(args.seed)]
        done = subprocess.run(command, capture_output=True, text=True, check=True)
        runs.append(json.loads(done.stdout))
    print(json.dumps({"benchmark": "lifelong_scale", "runs": runs}, indent=2))


if __name__ == "__main__":
    main()
