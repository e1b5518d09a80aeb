"""Optimality gap of the planners on the annealing objective, against the exact MILP.

`python -m bench.assignment_gap` prints JSON. The problems are the assignment questions the
supervisor really asks during S1-S3 on maps/vmac2011 and maps/narrow (recorded by wrapping the
planner of a Munkres run), plus the all-idle grid problems of bench.planning small enough for
the MILP. For each planner setting and overlap weight w, the gap is
(its distance + w * overlap) / (the MILP optimum) - 1 over all vehicles' pairs, busy ones
included, as annealing optimises them.
"""

from __future__ import annotations

import json
import statistics
import time
from dataclasses import dataclass, field
from typing import Any

from bench.planning import grid_problem
from server.core.planning import AssignmentProblem, MunkresSAPlanner
from server.core.planning.annealing import PAPER_PARAMETERS
from server.core.planning.milp import objective, optimum
from server.core.planning.munkres import optimal_pairs
from server.core.planning.problem import CostTable, Planner
from warehouse.mapfile import load_map
from warehousim.engine import Engine, SimConfig
from warehousim.runner import REFERENCE_MAP, REPO_ROOT, SCENARIOS, load_truck_orders, scenario_files

GRID_CASES = ((4, 12), (8, 24))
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


def recorded_problems() -> list[tuple[str, AssignmentProblem]]:
    """Every assignment question of a Munkres run of S1-S3 on both maps, labelled."""
    out: list[tuple[str, AssignmentProblem]] = []
    config = SimConfig()
    for map_path in (REFERENCE_MAP, REPO_ROOT / "maps" / "narrow.mif"):
        warehouse = load_map(map_path).warehouse
        docks = [d.id for d in warehouse.docks]
        for scenario in SCENARIOS:
            orders = load_truck_orders(scenario_files(scenario)[1], warehouse)
            engine = Engine(warehouse, orders, docks, config)
            recorder = _Recorder(engine.supervisor.planner)
            engine.supervisor.planner = recorder
            engine.run()
            out += [(f"{map_path.stem}/{scenario}", p) for p in recorder.seen]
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
        ("munkres_sa/paper", {**PAPER_PARAMETERS, "overlap_weight": weight}),
        ("munkres_sa/default", {"overlap_weight": weight}),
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
    recorded = recorded_problems()
    grids = [grid_problem(v, m) for v, m in GRID_CASES]
    cases = {
        "recorded_s1_s3": [p for _, p in recorded],
        **{f"grid_{v}x{m}": [p] for (v, m), p in zip(GRID_CASES, grids, strict=True)},
    }
    report = {
        label: {f"overlap_weight={w}": gaps(problems, w) for w in (0.1, 0.3, 1.0)}
        for label, problems in cases.items()
    }
    out = {"benchmark": "assignment_gap", "seeds": len(SEEDS), "cases": report}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
