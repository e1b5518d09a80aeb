"""`loadmaster sim`: one WAREHOUSim run, printed as a Table III row or as JSON.

With `--stream RATE` or `--arrivals FILE` and `--horizon S` it runs lifelong (orders over
time, trucks coming and going) and reports throughput and lead times after `--warmup`.
`args.tree` is the settings tree the command line resolved (`loadmaster.cli`).
Exit status 1 when the run deadlocked, collided or broke the loading order; 2 for bad input.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

from runrecord import table
from runrecord.result import is_clean, is_safe
from warehouse.errors import InputError
from warehousim.lifelong_run import run_lifelong
from warehousim.runner import run_simulation, scenario_files


def run(args: argparse.Namespace) -> int:
    if args.stream is not None or args.arrivals is not None:
        return _run_lifelong(args)
    map_path: Path | None = args.map
    order_paths: list[Path] | None = args.orders
    if args.scenario:
        scenario_map, scenario_orders = scenario_files(args.scenario)
        map_path = map_path or scenario_map
        order_paths = order_paths or scenario_orders
    if map_path is None or not order_paths:
        raise InputError("--scenario", "give --scenario, or --map and --orders")
    with contextlib.ExitStack() as stack:
        log = stack.enter_context(open(args.log, "w", encoding="utf-8")) if args.log else None
        result = run_simulation(
            map_path,
            order_paths,
            vehicles=args.vehicles,
            log=log,
            settings=args.tree,
        )
    if args.scenario:
        result["scenario"] = args.scenario
    if args.json:
        json.dump(result, sys.stdout, indent=2)
        print()
    else:
        label = args.scenario or Path(map_path).stem
        print(table.render([table.row(label, result)]))
        print(
            f"{result['vehicles']} vehicles, planner {result['planner']}, policy "
            f"{result['policy']}, seed {result['seed']}; {result['decisions']} decisions; "
            f"{result['wall_s'] * 1000:.0f} ms wall"
        )
        if result["deadlock_detail"]:
            print(f"{'deadlock' if result['deadlock'] else 'stopped'}: {result['deadlock_detail']}")
        for violation in result["safety_violations"][:10]:
            print(
                f"violation at {violation['time']:.1f}s: {violation['kind']}: {violation['detail']}"
            )
    return 0 if is_clean(result) else 1


def _run_lifelong(args: argparse.Namespace) -> int:
    if args.map is None or args.horizon is None:
        raise InputError("loadmaster sim", "a lifelong run needs --map and --horizon")
    with contextlib.ExitStack() as stack:
        log = stack.enter_context(open(args.log, "w", encoding="utf-8")) if args.log else None
        result = run_lifelong(
            args.map,
            args.horizon,
            stream=args.stream,
            arrivals_path=args.arrivals,
            warmup_s=args.warmup,
            vehicles=args.vehicles,
            log=log,
            settings=args.tree,
        )
    if args.json:
        json.dump(result, sys.stdout, indent=2)
        print()
    else:
        print(
            f"{result['throughput_pallets_per_hour']} pallets/h, lead time p50 "
            f"{result['lead_time_p50_s']} s p95 {result['lead_time_p95_s']} s, utilisation "
            f"{result['utilisation_pct']}%, waiting {result['waiting_pct']}%; "
            f"{result['orders_loaded']}/{result['orders_released']} orders loaded, "
            f"{result['collisions']} collisions, deadlock {result['deadlock']}"
        )
        if result["deadlock_detail"]:
            print(f"deadlock: {result['deadlock_detail']}")
    return 0 if is_safe(result) else 1
