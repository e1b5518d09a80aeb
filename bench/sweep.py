"""Many seeded WAREHOUSim runs across scenarios, planners and policies, summarised.

`python -m bench.sweep [--runs 1000] [--workers 2]` prints JSON: per (planner, policy) the mean
and standard deviation of each metric, how many runs were clean (all delivered, in order, no
collision or deadlock), and the ratio of each mean to the default strategy's. Seeds are
0..n-1 per combination, so any run can be repeated with `loadmaster sim --seed`.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from runrecord.result import is_clean
from server.core.planning import PLANNER_NAMES
from server.core.scheduling.policies import POLICY_NAMES
from warehousim.runner import SCENARIOS, run_scenario

PLANNERS = PLANNER_NAMES
POLICIES = tuple(p for p in POLICY_NAMES if p != "mutex")  # mutex deadlocks by design
METRICS = ("makespan_s", "distance_m", "idle_pct", "waiting_pct", "moves_held", "wall_s")


def _one(job: tuple[str, str, str, int]) -> dict[str, Any]:
    scenario, planner, policy, seed = job
    result = run_scenario(scenario, planner=planner, policy=policy, seed=seed)
    return {"job": job, "clean": is_clean(result), **{k: result[k] for k in METRICS}}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    combos = list(itertools.product(SCENARIOS, PLANNERS, POLICIES))
    seeds = max(1, -(-args.runs // len(combos)))  # at least --runs in all
    jobs = [(s, p, q, seed) for (s, p, q) in combos for seed in range(seeds)]
    results = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for done, result in enumerate(pool.map(_one, jobs, chunksize=4), start=1):
            results.append(result)
            if done % 10 == 0 or done == len(jobs):
                bar = "#" * (30 * done // len(jobs))
                print(f"\r[{bar:<30}] {done}/{len(jobs)} runs", end="", file=sys.stderr)
    print(file=sys.stderr)
    summary: dict[str, Any] = {}
    for planner, policy in itertools.product(PLANNERS, POLICIES):
        rows = [r for r in results if r["job"][1] == planner and r["job"][2] == policy]
        summary[f"{planner}/{policy}"] = {
            "runs": len(rows),
            "clean": sum(r["clean"] for r in rows),
            **{
                k: {
                    "mean": round(statistics.fmean(r[k] for r in rows), 3),
                    "stdev": round(statistics.pstdev(r[k] for r in rows), 3),
                }
                for k in METRICS
            },
        }
    base = summary["munkres_sa/modified_bankers"]
    for entry in summary.values():
        entry["makespan_ratio_to_default"] = round(
            entry["makespan_s"]["mean"] / base["makespan_s"]["mean"], 3
        )
    print(
        json.dumps(
            {
                "benchmark": "sweep",
                "runs": len(results),
                "seeds_per_combination": seeds,
                "scenarios": list(SCENARIOS),
                "summary": summary,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
