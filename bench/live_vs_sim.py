"""Live run against WAREHOUSim: the same scenario's makespan, in simulated seconds, both ways.

The live run is the whole stack on loopback (`loadmaster serve`, one pymunk agent per dock over
TCP) at one or more speed-ups; WAREHOUSim runs in-process. The ratio live / WAREHOUSim is what
the paper measured as USARSim / WHSim (about 3 for S1); ours should stay near 1 (aim <= 1.3)
while the speed-up is low enough for the agents to keep up: compare the ratio across speeds to
find the fastest faithful one. `--vehicles vda5050` runs the same orders through MQTT
instead of, or beside, GoTo over TCP: with vda-5050-lib's virtual AGVs (`--agents node`,
bench.vda_stack, the supervisor in-process) and with our pymunk agents speaking VDA 5050
(`--agents pymunk`, the demo's stack: mosquitto, `loadmaster serve --mqtt`, `loadmaster agent
--protocol vda5050`); both unless `--agents` says. Run `python -m bench.live_vs_sim [--speed
10 --speed 50] [--vehicles goto --vehicles vda5050] [--agents node --agents pymunk]`; prints
JSON, one run per vehicle kind, agent kind and speed.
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


def live(scenario: str, speed: float, vehicles: str = "goto") -> dict[str, Any]:
    """One live run of the demo's stack at `speed` simulated seconds per wall second, the
    pymunk agents speaking `vehicles` ("goto" over TCP, "vda5050" over MQTT).

    Its final /status (`makespan_s` from the orders, `wall_s` the service's) and
    `stack_wall_s`, the wall time of the whole run including start-up.
    """
    started = time.perf_counter()
    with live_stack(scenario, speed, vehicles=vehicles) as stack:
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
    parser.add_argument(
        "--agents",
        choices=("node", "pymunk"),
        action="append",
        help="repeatable, for --vehicles vda5050: vda-5050-lib (node) and/or our pymunk agents",
    )
    args = parser.parse_args(argv)
    sim = run_scenario(args.scenario)
    runs = []
    kinds = [
        (vehicles, agents)
        for vehicles in args.vehicles or ["goto"]
        for agents in (["pymunk"] if vehicles == "goto" else args.agents or ["node", "pymunk"])
    ]
    for (kind, agents), speed in ((k, v) for k in kinds for v in args.speed or [10.0]):
        if agents == "node":
            result = live_vda(args.scenario, speed)
        else:
            result = live(args.scenario, speed, kind)
        result["vehicles_kind"] = kind
        result["agents"] = agents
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
