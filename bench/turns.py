"""Spot turns against drive-through turns: S1-S3 in WAREHOUSim both ways, side by side.

`python -m bench.turns [--seeds 1]` prints JSON: per scenario and `timing.turns` the makespan,
waiting share, spot turns and arcs driven (over the fleet), collisions, deliveries and the
interference-free bound, and per scenario the arc / spot ratios of makespan and waiting. Every
other setting is the default tree's; seeds 0..n-1 of the planner, averaged where n > 1.
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from runrecord.result import is_clean
from server.core.settings import Settings
from warehouse.agv import Turns
from warehousim.engine import Engine
from warehousim.runner import SCENARIOS, run_scenario


def one(scenario: str, turns: Turns, seed: int) -> dict[str, Any]:
    """One run with `turns`, and what its vehicles did at bends."""
    base = Settings()
    settings = replace(base, timing=replace(base.timing, turns=turns))
    counted: dict[str, int] = {}

    def count(engine: Engine) -> None:
        vehicles = engine.vehicles.values()
        counted["spot_turns"] = sum(v.turns_taken for v in vehicles)
        counted["arcs"] = sum(len(v.track.arcs) for v in vehicles)

    result = run_scenario(scenario, settings=settings, seed=seed, inspect=count)
    return {
        "makespan_s": result["makespan_s"],
        "waiting_pct": result["waiting_pct"],
        **counted,
        "collisions": result["collisions"],
        "pallets_delivered": result["pallets_delivered"],
        "clean": is_clean(result),
        "lower_bound_s": result["lower_bound_s"],
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=1)
    args = parser.parse_args(argv)
    report: dict[str, Any] = {"benchmark": "turns", "seeds": args.seeds, "scenarios": {}}
    for scenario in SCENARIOS:
        row: dict[str, Any] = {}
        for turns in (Turns.SPOT, Turns.ARC):
            runs = [one(scenario, turns, seed) for seed in range(args.seeds)]
            row[str(turns)] = {
                "runs": len(runs),
                "clean": sum(r["clean"] for r in runs),
                **{
                    k: round(statistics.fmean(r[k] for r in runs), 2)
                    for k in runs[0]
                    if k != "clean"
                },
            }
        spot, arc = row["spot"], row["arc"]
        row["makespan_ratio_arc_to_spot"] = round(arc["makespan_s"] / spot["makespan_s"], 3)
        if spot["waiting_pct"]:
            row["waiting_ratio_arc_to_spot"] = round(arc["waiting_pct"] / spot["waiting_pct"], 3)
        report["scenarios"][scenario] = row
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
