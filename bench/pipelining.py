"""Pipelined loading: S1-S3 in WAREHOUSim with pipeline depth 0 (the paper's strict stop
groups), 1 and 2, side by side.

`python -m bench.pipelining [--seeds 5]` prints JSON: for each scenario and depth the figures
of seed 0 and the mean makespan over seeds 0..n-1 (the planner's seed), each depth's ratio to
depth 0, and whether every run was clean (all delivered, in loading order, no collision or
deadlock). The drop order is checked by WAREHOUSim's own loading-order checker.
"""

from __future__ import annotations

import argparse
import json
import statistics
from dataclasses import replace
from typing import Any

from server.core.config import SupervisorConfig
from warehousim.engine import SimConfig
from warehousim.runner import SCENARIOS, is_clean, run_scenario

DEPTHS = (0, 1, 2)
KEYS = ("makespan_s", "waiting_pct", "idle_pct", "distance_m", "moves_held")


def run(scenario: str, depth: int, seed: int) -> dict[str, Any]:
    """One default-strategy run of `scenario` with the given pipeline depth."""
    config = SimConfig(supervisor=replace(SupervisorConfig(), pipeline_depth=depth))
    return run_scenario(scenario, seed=seed, config=config)


def compare(scenario: str, seeds: int) -> dict[str, Any]:
    rows: dict[str, Any] = {}
    for depth in DEPTHS:
        results = [run(scenario, depth, seed) for seed in range(seeds)]
        rows[str(depth)] = {
            **{k: results[0][k] for k in KEYS},
            "makespan_mean_s": round(statistics.fmean(r["makespan_s"] for r in results), 2),
            "clean": sum(is_clean(r) for r in results),
            "runs": len(results),
        }
    strict = rows["0"]
    for row in rows.values():
        row["makespan_ratio_to_depth_0"] = round(row["makespan_s"] / strict["makespan_s"], 3)
        row["mean_ratio_to_depth_0"] = round(row["makespan_mean_s"] / strict["makespan_mean_s"], 3)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    table = {scenario: compare(scenario, args.seeds) for scenario in SCENARIOS}
    print(json.dumps({"benchmark": "pipelining", "depths": DEPTHS, "scenarios": table}, indent=2))


if __name__ == "__main__":
    main()
