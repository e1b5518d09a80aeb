"""Paper Table III beside ours, for two presets: S1-S3 in WAREHOUSim with `default` (today's
choices) and with `paper` (the paper's: its annealing parameters, strict stop groups, lanes
driven both ways; `server.core.settings.PAPER`).

`python -m bench.table3` prints JSON. The paper's WAREHOUSim numbers come from its own layout
(VMAC 2011, Fig. 1), which was never published; maps/vmac2011.mif is modelled on its description,
so distances and times are comparable in size, not equal. Ratios are ours / paper's; `ratios`
puts both presets' side by side, and `paper_preset_within_10pct` says whether the paper preset's
makespans are within +-10 % of the paper's. Beside the paper, each scenario shows our lower
bounds (warehousim/bounds.py: interference-free makespan, least distance) and the gaps to them,
and the makespan over seeds 0-4 (the planner's seed), so a change of strategy is judged on more
than one draw.
"""

from __future__ import annotations

import json
import statistics
import time
from typing import Any

from runrecord.result import is_clean
from server.core.settings import PRESETS, Settings
from warehousim.runner import run_scenario

PAPER_WHSIM = {
    "s1": {"distance_m": 818, "makespan_s": 6 * 60 + 51, "idle_pct": 0.0, "waiting_pct": 11.64},
    "s2": {"distance_m": 793, "makespan_s": 7 * 60 + 56, "idle_pct": 1.78, "waiting_pct": 14.74},
    "s3": {"distance_m": 814, "makespan_s": 7 * 60 + 33, "idle_pct": 3.43, "waiting_pct": 15.33},
}
KEYS = ("distance_m", "makespan_s", "idle_pct", "waiting_pct")
BOUND_KEYS = (
    "lower_bound_s",
    "gap_to_lower_bound_pct",
    "distance_bound_m",
    "gap_to_distance_bound_pct",
    "bounds",
)
SEEDS = range(5)
SHOWN = ("default", "paper")  # presets, side by side


def s1_wall_seconds(repeats: int = 5) -> dict[str, float]:
    """Wall time of one whole S1 run (map cached after the first), median of `repeats`."""
    run_scenario("s1")
    samples = []
    for _ in range(repeats):
        started = time.perf_counter()
        run_scenario("s1")
        samples.append(time.perf_counter() - started)
    return {"median_s": round(statistics.median(samples), 4), "max_s": round(max(samples), 4)}


def over_seeds(scenario: str, settings: Settings) -> dict[str, float | list[float]]:
    """Makespan of `settings` for each planner seed in `SEEDS`, with mean and spread."""
    spans = [run_scenario(scenario, seed=seed, settings=settings)["makespan_s"] for seed in SEEDS]
    return {
        "seeds": len(spans),
        "mean_s": round(statistics.fmean(spans), 2),
        "stdev_s": round(statistics.pstdev(spans), 2),
        "min_s": min(spans),
        "max_s": max(spans),
        "each_s": spans,
    }


def preset_row(scenario: str, settings: Settings) -> dict[str, Any]:
    """One preset's run of `scenario` beside the paper's row."""
    ours = run_scenario(scenario, settings=settings)
    paper = PAPER_WHSIM[scenario]
    return {
        "ours": {k: ours[k] for k in (*KEYS, "pallets_delivered", *BOUND_KEYS, "moves_held")},
        "ratio": {k: round(ours[k] / paper[k], 3) if paper[k] else None for k in KEYS},
        "makespan_over_seeds": over_seeds(scenario, settings),
        "clean": is_clean(ours),
    }


def main() -> None:
    rows: dict[str, dict[str, Any]] = {
        name: {"paper": paper, **{p: preset_row(name, PRESETS[p]) for p in SHOWN}}
        for name, paper in PAPER_WHSIM.items()
    }
    ratios = {
        name: {key: {p: row[p]["ratio"][key] for p in SHOWN} for key in KEYS}
        for name, row in rows.items()
    }
    within = all(abs(r["makespan_s"]["paper"] - 1) <= 0.10 for r in ratios.values())
    s1 = rows["s1"]["default"]["ours"]["makespan_s"]
    print(
        json.dumps(
            {
                "benchmark": "table3",
                "note": "layouts differ: ours is modelled on the paper's description of Fig. 1",
                "map": "maps/vmac2011.mif",
                "ratios": ratios,
                "paper_preset_within_10pct": within,
                "scenarios": rows,
                "settings": {p: PRESETS[p].recorded() for p in SHOWN},
                "s1_run_wall": s1_wall_seconds(),
                "s1_simulated_s": s1,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
