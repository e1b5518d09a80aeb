"""Optimality gap of the planners on the annealing objective, against the exact MILP.

`python -m bench.assignment_gap` prints JSON. The problems are the assignment questions the
supervisor really asks during S1-S3 on maps/vmac2011 and maps/narrow and during one seeded order
set for 16 AGVs on maps/large (recorded by wrapping the planner of a default run), plus the
all-idle grid problems of bench.planning small enough for the MILP. For each planner setting
and overlap weight w, the gap is (its distance + w * overlap) / (the MILP optimum) - 1 over all
vehicles' pairs, busy ones included, as annealing optimises them; annealing here always anneals
(min_vehicles = 0), with the paper's T, alpha, I_max or with our defaults.
"""

from __future__ import annotations

import json
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.anneal_sweep import LARGE, Instance, truck_orders
from bench.planning import grid_problem
from server.core.planning import AssignmentProblem, MunkresSAPlanner
from server.core.planning.annealing import PAPER_PARAMETERS
from server.core.planning.lap import optimal_pairs
from server.core.planning.milp import objective, optimum
from server.core.planning.problem import CostTable, Planner
from warehouse.assets import REFERENCE_MAP, maps_dir
from warehouse.mapfile import load_map
from warehousim.engine import Engine, SimConfig, SimOrder
from warehousim.runner import SCENARIOS, load_truck_orders, scenario_files

GRID_CASES = ((4, 12), (8, 24))
WEIGHTS = (0.3, 1.0)  # our default, the paper's
SEEDS = range(3)
MILP_TIME_LIMIT_S = 20.0


@dataclass
class _Recorder:
    """Passes every question on to the real planner and keeps a copy."""

    inner: Planner
    name: str = "recorder"
    seen: list[AssignmentProblem] = field(default_factory=list)

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        self.seen.append(problem)
        return self.inner.assign(problem)


def recorded_problems(map_path: Path, orders: list[SimOrder]) -> list[AssignmentProblem]:
    """Every assignment question of a default run on `map_path`, all docks in use."""
    warehouse = load_map(map_path).warehouse
    docks = [d.id for d in warehouse.docks]
    engine = Engine(warehouse, orders, docks, SimConfig())
    recorder = _Recorder(engine.supervisor.planner)
    engine.supervisor.planner = recorder
    engine.run()
    return recorder.seen


def paper_scenario_problems() -> list[AssignmentProblem]:
    """The questions of S1-S3 on maps/vmac2011 and maps/narrow."""
    out: list[AssignmentProblem] = []
    for map_path in (REFERENCE_MAP, maps_dir() / "narrow.mif"):
        warehouse = load_map(map_path).warehouse
        for scenario in SCENARIOS:
            orders = load_truck_orders(scenario_files(scenario)[1], warehouse)
            out += recorded_problems(map_path, orders)
    return out


def _munkres_pairs(problem: AssignmentProblem) -> list[tuple[int, int]]:
    return optimal_pairs(CostTable(problem).matrix(problem.vehicles, problem.missions))


def gaps(problems: list[AssignmentProblem], weight: float) -> dict[str, Any]:
    """Per planner setting: mean and worst gap, and how often it found the optimum."""
    started = time.perf_counter()
    optima = [optimum(p, weight, time_limit_s=MILP_TIME_LIMIT_S) for p in problems]
    milp_s = time.perf_counter() - started
    settings: dict[str, list[list[tuple[int, int]]]] = {
        "munkres": [_munkres_pairs(p) for p in problems]
    }
    variants: tuple[tuple[str, dict[str, Any]], ...] = (
        ("munkres_sa/paper_T_alpha_I", {**PAPER_PARAMETERS, "overlap_weight": weight}),
        ("munkres_sa/default_T_alpha_I", {"overlap_weight": weight, "min_vehicles": 0}),
    )
    for label, params in variants:
        for seed in SEEDS:
            planner = MunkresSAPlanner(seed=seed, **params)
            settings.setdefault(label, []).extend(planner.pairs(p) for p in problems)
    out: dict[str, Any] = {
        "problems": len(problems),
        "proven_optimal": sum(o.proven for o in optima),
        "milp_ms_per_problem": round(1000 * milp_s / max(1, len(problems)), 2),
    }
    for label, answers in settings.items():
        repeats = len(answers) // len(problems)
        values = [
            objective(p, a, weight) / o.objective - 1 if o.objective > 0 else 0.0
            for p, o, a in zip(problems * repeats, optima * repeats, answers, strict=True)
        ]
        out[label] = {
            "mean_gap_pct": round(100 * statistics.fmean(values), 3),
            "max_gap_pct": round(100 * max(values), 3),
            "optimal_share": round(sum(v <= 1e-9 for v in values) / len(values), 3),
        }
    return out


def main() -> None:
    large = Instance("large/orders-0", LARGE, order_seed=0)
    grids = [grid_problem(v, m) for v, m in GRID_CASES]
    cases = {
        "recorded_s1_s3_vmac2011_narrow": paper_scenario_problems(),
        "recorded_large_16_agvs": recorded_problems(LARGE, truck_orders(large)),
        **{f"grid_{v}x{m}": [p] for (v, m), p in zip(GRID_CASES, grids, strict=True)},
    }
    report = {
        label: {f"overlap_weight={w}": gaps(problems, w) for w in WEIGHTS}
        for label, problems in cases.items()
    }
    out = {"benchmark": "assignment_gap", "seeds": len(SEEDS), "cases": report}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
