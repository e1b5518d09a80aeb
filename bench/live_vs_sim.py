"""Live run against WAREHOUSim: the same scenario's makespan, in simulated seconds, both ways.

The live run is the whole stack on loopback (`loadmaster serve`, one pymunk agent per dock over
TCP) at one or more speed-ups; WAREHOUSim runs in-process. The ratio live / WAREHOUSim is what
the paper measured as USARSim / WHSim (about 3 for S1); ours should stay near 1 (aim <= 1.3)
while the speed-up is low enough for the agents to keep up: compare the ratio across speeds to
find the fastest faithful one. `--vehicles vda5050` runs the same orders through MQTT with
vda-5050-lib's virtual AGVs (bench.vda_stack) instead of, or beside, the pymunk agents. Run
`python -m bench.live_vs_sim [--speed 10 --speed 50] [--vehicles goto --vehicles vda5050]`;
prints JSON.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import platform
import time
from collections.abc import Sequence
from typing import Any

from bench.vda_stack import run_orders
from loadmaster.demo import PAPER_RATIO, follow, live_stack, post_orders
from warehouse.mapfile import load_map
from warehousim.runner import SCENARIOS, run_scenario, scenario_files

_KEYS = ("makespan_s", "distance_m", "idle_pct", "waiting_pct", "pallets_delivered")


def live(scenario: str, speed: float) -> dict[str, Any]:
    """One live run at `speed` simulated seconds per wall second.

    Its final /status (`makespan_s` from the orders, `wall_s` the service's) and
    `stack_wall_s`, the wall time of the whole run including start-up.
    """
    started = time.perf_counter()
    with live_stack(scenario, speed) as stack:
        status = follow(stack, post_orders(stack.service, stack.order_paths))
    wall_s = time.perf_counter() - started
    return {"speed": speed, **status, "stack_wall_s": round(wall_s, 2)}


def live_vda(scenario: str, speed: float) -> dict[str, Any]:
    """The same through MQTT: vda-5050-lib virtual AGVs, one per dock (bench.vda_stack)."""
    map_path, orders = scenario_files(scenario)
    vehicles = len(load_map(map_path).warehouse.docks)
    return {"speed": speed, **asyncio.run(run_orders(map_path, orders, vehicles, speed))}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=SCENARIOS, default="s1")
    parser.add_argument("--speed", type=float, action="append", help="repeatable; default 10")
    parser.add_argument(
        "--vehicles",
        choices=("goto", "vda5050"),
        action="append",
        help="repeatable: pymunk agents over GoTo/TCP (default) and/or vda-5050-lib over MQTT",
    )
    args = parser.parse_args(argv)
    sim = run_scenario(args.scenario)
    runs = []
    for kind, speed in ((k, v) for k in args.vehicles or ["goto"] for v in args.speed or [10.0]):
        result = live(args.scenario, speed) if kind == "goto" else live_vda(args.scenario, speed)
        result["vehicles_kind"] = kind
        result["makespan_ratio"] = (
            round(result["makespan_s"] / sim["makespan_s"], 3) if sim["makespan_s"] else None
        )
        runs.append(result)
    report = {
        "benchmark": "live_vs_sim",
        "scenario": args.scenario,
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
        "warehousim": {**{k: sim[k] for k in _KEYS}, "wall_s": sim["wall_s"]},
        "live": runs,
        "paper_ratio_usarsim_over_whsim": round(PAPER_RATIO, 3),
    }
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
