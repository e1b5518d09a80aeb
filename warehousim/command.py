"""`loadmaster sim`: one WAREHOUSim run, printed as a Table III row or as JSON.

Exit status 1 when the run deadlocked, collided or broke the loading order; 2 for bad input.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

from warehouse.errors import InputError
from warehousim import table
from warehousim.runner import is_clean, run_simulation, scenario_files


def run(args: argparse.Namespace) -> int:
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
            planner=args.planner,
            policy=args.policy,
            seed=args.seed,
            log=log,
            lanes=args.lanes,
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
            print(f"deadlock: {result['deadlock_detail']}")
        for violation in result["safety_violations"][:10]:
            print(
                f"violation at {violation['time']:.1f}s: {violation['kind']}: {violation['detail']}"
            )
    return 0 if is_clean(result) else 1
