"""The `paper` preset's one fitted parameter: how long a lift and a drop take.

The paper gives the AGV's size and wheel speed (Table I) but not its lift and drop times, its
acceleration or its turn rate, and its Table III makespans depend on them. `python -m
bench.paper_fit [--times 10 12 14 16 18]` runs S1-S3 in WAREHOUSim with the `paper` preset and
each lift-and-drop time, over the planner seeds 0-4, and prints JSON: per time, each scenario's
mean makespan over the seeds and its ratio to the paper's WHSim makespan, the worst ratio's
distance from 1 (`worst_off`) and whether all three are within +-10 %. `best` is the time
with the smallest `worst_off`: the value `server.core.settings.PAPER` uses. Acceleration and
turn rate keep our defaults (one parameter fitted to three figures, not three).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from typing import Any

from bench.table3 import PAPER_WHSIM, SEEDS, over_seeds
from server.core.settings import PAPER, Settings

SCENARIOS = ("s1", "s2", "s3")


def with_load_time(settings: Settings, seconds: float) -> Settings:
    return replace(settings, timing=replace(settings.timing, lift_s=seconds, drop_s=seconds))


def fit_row(seconds: float) -> dict[str, Any]:
    """S1-S3 with lifts and drops of `seconds`, each over the planner seeds."""
    settings = with_load_time(PAPER, seconds)
    scenarios: dict[str, Any] = {}
    for scenario in SCENARIOS:
        spans = over_seeds(scenario, settings)
        mean = float(spans["mean_s"])  # type: ignore[arg-type]
        scenarios[scenario] = {
            "makespan_mean_s": mean,
            "makespan_each_s": spans["each_s"],
            "ratio": round(mean / PAPER_WHSIM[scenario]["makespan_s"], 3),
        }
    worst = max(abs(row["ratio"] - 1.0) for row in scenarios.values())
    return {
        "lift_and_drop_s": seconds,
        "scenarios": scenarios,
        "worst_off": round(worst, 3),
        "within_10pct": worst <= 0.10,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.paper_fit", description=__doc__)
    parser.add_argument("--times", type=float, nargs="+", default=[10, 12, 14, 16, 18])
    args = parser.parse_args(argv)
    rows = [fit_row(seconds) for seconds in args.times]
    best = min(rows, key=lambda row: row["worst_off"])
    out = {
        "benchmark": "paper_fit",
        "preset": "paper",
        "seeds": list(SEEDS),
        "paper_whsim_makespan_s": {s: PAPER_WHSIM[s]["makespan_s"] for s in SCENARIOS},
        "preset_lift_and_drop_s": PAPER.timing.lift_s,
        "rows": rows,
        "best": best["lift_and_drop_s"],
    }
    json.dump(out, sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
