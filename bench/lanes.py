"""Two-way lanes against the one-way layout, side by side: `python -m bench.lanes [--seeds 5]`.

Runs WAREHOUSim on the paper's scenarios S1-S3 with both lane layouts (`--lanes two-way` and
the default `one-way`, see warehouse/oneway.py) over the same seeds, and prints JSON: per
scenario and layout the mean makespan, distance, waiting and idle shares, the one-way share of
lane length, whether every run was clean, and the one-way / two-way ratios.
"""

from __future__ import annotations

import argparse
import json
import statistics
from typing import Any

from runrecord.result import is_clean
from warehouse.mapfile import load_map
from warehouse.oneway import LaneLayout, one_way_share
from warehousim.runner import SCENARIOS, run_scenario, scenario_files

KEYS = ("makespan_s", "distance_m", "waiting_pct", "idle_pct")


def layout_runs(scenario: str, lanes: LaneLayout, seeds: int) -> dict[str, Any]:
    runs = [run_scenario(scenario, seed=seed, lanes=lanes) for seed in range(seeds)]
    map_path, _ = scenario_files(scenario)
    return {
        **{key: round(statistics.fmean(r[key] for r in runs), 2) for key in KEYS},
        "makespan_s_range": [
            min(r["makespan_s"] for r in runs),
            max(r["makespan_s"] for r in runs),
        ],
        "one_way_share": round(one_way_share(load_map(map_path, lanes).warehouse), 3),
        "all_clean": all(is_clean(r) for r in runs),
    }


def _range(values: list[float]) -> list[float]:
    return [min(values), max(values)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    results: dict[str, Any] = {}
    for scenario in SCENARIOS:
        two = layout_runs(scenario, LaneLayout.TWO_WAY, args.seeds)
        one = layout_runs(scenario, LaneLayout.ONE_WAY, args.seeds)
        results[scenario] = {
            "two-way": two,
            "one-way": one,
            "one_way_over_two_way": {
                key: round(one[key] / two[key], 3) for key in KEYS if two[key]
            },
        }
    print(
        json.dumps(
            {"benchmark": "lanes", "seeds": list(range(args.seeds)), "scenarios": results},
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
