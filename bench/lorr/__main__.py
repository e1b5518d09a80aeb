"""`python -m bench.lorr PROBLEM.json --steps N`: one LoRR run, printed as JSON.

`tasks_per_step` is the LoRR throughput (tasks finished / timesteps); `valid` is the referee's
verdict over every step; `start_kit_reference_tasks_per_step` is the start kit's own planner
on warehouse_small_200 measured on a 2-core machine (NOTES.md: 5.73 +- 0.11 over 1000 steps,
`-t 100`). The kit gives its planner 100 ms per step and makes agents wait when it runs over;
this shell is not time-bounded, so `steps_over_kit_time_limit` says how often it would have
run over, and those steps are not charged. `ratio_to_start_kit` is always taken against that
one figure, so on any other problem it gives a scale, not a side-by-side result.

With `--start-kit DIR` (MAPF-Competition/Start-Kit as `fetch` brings it, tag v2.1.2; see
`bench.lorr.start_kit`) the kit's default planner runs the same problem for the same steps
after ours, and `start_kit_tasks_per_step` and `ratio` (ours / the kit's) are that side-by-side
result; `start_kit` says what was built and run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from bench.lorr.pibt_shell import PibtShell
from bench.lorr.problem import LorrProblem, read_problem
from bench.lorr.rules import Referee
from bench.lorr.shell import CLAIMS, LorrShell, StepStats
from bench.lorr.start_kit import PLAN_TIME_LIMIT_MS, TAG, StartKitError, run_start_kit

START_KIT_TASKS_PER_STEP = 5.73  # warehouse_small_200, 1000 steps, start kit v2.1.2 (NOTES.md)
KIT_TIME_LIMIT_S = 0.1
RULES = "LoRR v2.1.2: F/R/C/W, vertex and edge conflicts; delays not modelled"
MOTIONS = ("claims", "pibt")


def _by_hundred(finished_at: list[int], steps: int) -> list[float]:
    """Throughput in each block of 100 timesteps (the kit's first 100 are a burst)."""
    blocks = [0] * ((steps + 99) // 100)
    for timestep in finished_at:
        blocks[(timestep - 1) // 100] += 1
    sizes = [min(100, steps - 100 * k) for k in range(len(blocks))]
    return [round(n / size, 2) for n, size in zip(blocks, sizes, strict=True)]


def run(
    path: Path,
    steps: int,
    planner: str,
    policy: str,
    seed: int,
    busy_take_part: bool = True,
    reroute_held: int = 0,
    max_active: int = 0,
    claims: str = "home",
    one_way: bool = False,
    hop: int = 0,
    motion: str = "claims",
    reassign: bool = False,
) -> dict[str, Any]:
    started = time.perf_counter()
    problem = read_problem(path)
    if motion == "pibt":
        return _run_pibt(path, problem, steps, planner, seed, reassign, one_way, started)
    shell = LorrShell(
        problem,
        planner,
        policy,
        seed,
        busy_take_part,
        reroute_held,
        max_active,
        claims=claims,
        one_way=one_way,
        hop=hop,
    )
    setup_s = time.perf_counter() - started
    shell.run(steps)
    stats = shell.stats
    out = {
        "problem": str(path),
        "agents": len(problem.starts),
        "steps": steps,
        "rules": RULES,
        "motion": "claims",
        "planner": planner,
        "policy": policy,
        "seed": seed,
        "busy_agents_in_assignment": busy_take_part,
        "reroute_held_after": reroute_held,
        "max_active": max_active,
        "claims_end_at": claims,
        "one_way": one_way,
        "hop": hop,
    }
    out |= _results(shell.referee, shell.finished, stats, steps)
    return out | {
        "initial_state_safe": shell.initial_state_safe,
        "blocked": stats.blocked,
        "routes_refused": stats.routes_refused,
        "agents_out_of_dock_at_end": len(shell.state.positions),
        "setup_s": round(setup_s, 3),
        "wall_s": round(time.perf_counter() - started, 3),
    }


def _run_pibt(
    path: Path,
    problem: LorrProblem,
    steps: int,
    planner: str,
    seed: int,
    reassign: bool,
    one_way: bool,
    started: float,
) -> dict[str, Any]:
    """`--motion pibt`: the core's assignment, one-step claims with priority inheritance."""
    shell = PibtShell(problem, planner, seed, reassign=reassign, one_way=one_way)
    setup_s = time.perf_counter() - started
    for _ in range(steps):
        shell.step()
    out = {
        "problem": str(path),
        "agents": len(problem.starts),
        "steps": steps,
        "rules": RULES,
        "motion": "pibt",
        "planner": planner,
        "seed": seed,
        "reassign": reassign,
        "one_way_guide": one_way,
    }
    out |= _results(shell.referee, shell.finished, shell.stats, steps)
    out |= {"setup_s": round(setup_s, 3), "wall_s": round(time.perf_counter() - started, 3)}
    return out


def _results(referee: Referee, shell_finished: int, stats: StepStats, steps: int) -> dict[str, Any]:
    """The figures every run reports: the referee's count and verdict, planning time, counters."""
    valid = referee.valid and referee.finished == shell_finished
    per_step = referee.finished / steps if steps else 0.0
    return {
        "tasks_finished": referee.finished,
        "tasks_per_step": round(per_step, 3),
        "start_kit_reference_tasks_per_step": START_KIT_TASKS_PER_STEP,
        "start_kit_reference_measured_on": "warehouse_small_200, 1000 steps",
        "ratio_to_start_kit": round(per_step / START_KIT_TASKS_PER_STEP, 3),
        "valid": valid,
        "validator_errors": referee.errors[:10],
        "shell_tasks_finished": shell_finished,
        "tasks_finished_in_place": stats.finished_in_place,
        "tasks_per_step_by_100_steps": _by_hundred(stats.finished_at, steps),
        "planning_s_per_step": round(statistics.fmean(stats.planning_s), 4) if steps else 0.0,
        "planning_s_max": round(max(stats.planning_s), 4) if steps else 0.0,
        "assignment_s_per_step": round(stats.assignment_s / steps, 4) if steps else 0.0,
        "steps_over_kit_time_limit": sum(1 for s in stats.planning_s if s > KIT_TIME_LIMIT_S),
        "moves": stats.moves,
        "turns": stats.turns,
        "holds": stats.holds,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.lorr", description=__doc__)
    parser.add_argument("problem", type=Path)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--planner", default="munkres_sa")
    parser.add_argument("--policy", default="modified_bankers")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--idle-only",
        action="store_true",
        help="assign among idle agents only (the supervisor also lets busy ones take part)",
    )
    parser.add_argument(
        "--reroute-held",
        type=int,
        default=0,
        metavar="K",
        help="an agent held K times in a row claims a route around standing agents (0: never)",
    )
    parser.add_argument(
        "--max-active",
        type=int,
        default=0,
        metavar="N",
        help="at most N agents out of their docks or busy at once (0: no cap)",
    )
    parser.add_argument(
        "--claims",
        choices=CLAIMS,
        default="home",
        help="where a claimed route ends: the agent's own dock, or its task's last errand",
    )
    parser.add_argument(
        "--one-way",
        action="store_true",
        help="rows and columns driven one way, alternating (no head-on meetings)",
    )
    parser.add_argument(
        "--hop",
        type=int,
        default=0,
        metavar="H",
        help="with --claims errand: claim at most H cells ahead at a time (0: the whole way)",
    )
    parser.add_argument(
        "--motion",
        choices=MOTIONS,
        default="claims",
        help="claims: routes claimed and moves admitted by the core's safety policy; pibt: "
        "one-step claims with priority inheritance (bench/lorr/pibt.py; --planner, --seed, "
        "--reassign and --one-way apply, the policy and claim options do not)",
    )
    parser.add_argument(
        "--reassign",
        action="store_true",
        help="with --motion pibt: every agent whose task is not opened takes part in each "
        "assignment, so tasks move to whoever is nearest now",
    )
    parser.add_argument(
        "--start-kit",
        type=Path,
        metavar="DIR",
        help="run the start kit's default planner (built from DIR, tag v2.1.2) on the same "
        "problem too, and give the ratio",
    )
    parser.add_argument(
        "--start-kit-plan-ms",
        type=int,
        default=PLAN_TIME_LIMIT_MS,
        metavar="MS",
        help="the kit's planning time per timestep (its -t; the competition's 100 ms by default)",
    )
    args = parser.parse_args(argv)
    result = run(
        args.problem,
        args.steps,
        args.planner,
        args.policy,
        args.seed,
        not args.idle_only,
        args.reroute_held,
        args.max_active,
        args.claims,
        args.one_way,
        args.hop,
        args.motion,
        args.reassign,
    )
    status = 0 if result["valid"] else 1
    if args.start_kit is not None:
        try:
            kit, plan_ms = args.start_kit, args.start_kit_plan_ms
            result |= _beside_start_kit(kit, plan_ms, args.problem, args.steps, result)
        except StartKitError as error:
            result["start_kit_error"] = str(error)
            status = 2
    json.dump(result, sys.stdout, indent=2)
    print()
    return status


def _beside_start_kit(
    kit: Path, plan_ms: int, problem: Path, steps: int, ours: dict[str, Any]
) -> dict[str, Any]:
    run = run_start_kit(kit, problem, steps, plan_ms=plan_ms)
    theirs = run.tasks_per_step
    return {
        "start_kit_tasks_per_step": round(theirs, 3),
        "ratio": round(ours["tasks_per_step"] / theirs, 3) if theirs else None,
        "start_kit": {
            "tag": TAG,
            "source": run.source,
            "tasks_finished": run.tasks_finished,
            "plan_time_limit_ms": plan_ms,
            "command": " ".join(run.command),
            "wall_s": run.wall_s,
        },
    }


if __name__ == "__main__":
    sys.exit(main())
