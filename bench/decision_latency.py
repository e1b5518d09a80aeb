"""Decision latency of the modified Banker's test over whole WAREHOUSim runs, 4 to 500 vehicles.

Run `python -m bench.decision_latency [--fleets 4,16,64,100,500] [--max-calls N]`; prints JSON.
For each fleet size a WAREHOUSim run on a large map goes to the end (every pallet delivered,
or the engine's deadlock or time limit; with `--max-calls N`, to its N-th move question), and
every `admits_move(state, vehicle)` question the supervisor asks is
timed as it is asked, in CPU time of the thread (`time.thread_time_ns`: on a machine shared
with other work, wall-clock timing would mostly measure preemption), on the policy the
supervisor uses: its kept waits-for relations are as warm as in service (a state one or a
few changes from a kept one derives its relation; the first state of a run computes it
whole). The JSON gives, per fleet size, the median (`p50_us`), the 99th percentile and the
maximum in microseconds and the questions' CPU time in all, the same for `admits_state`
(route choices), the run's outcome (finished, deadlocked, or cut by WAREHOUSim's time
limit `max_time_s` while still delivering, and why it stopped) and its wall and CPU time
(simulator included), and which
map was used: `maps/large.mif` when it has a dock for every vehicle, otherwise a large
synthetic grid (`warehouse.synthetic`; past its 64 docks, as for 100 and 500 vehicles,
`bench.supervisor_load.docked_grid`, two docks per junction).
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.supervisor_load import docked_grid
from server.core.config import SupervisorConfig
from server.core.scheduling.fleet_state import FleetState
from server.core.scheduling.policies import ModifiedBankers, Verdict
from warehouse.lanegraph import build_warehouse
from warehouse.mif import read_floorplan
from warehouse.model import Warehouse
from warehouse.orders.missions import plan_missions
from warehouse.orders.model import Stop, TruckOrder
from warehouse.synthetic import GridSpec, grid_warehouse
from warehousim.engine import Engine, SimConfig, SimOrder

FLEETS = (4, 16, 64, 100, 500)
LARGE_MAP = Path(__file__).resolve().parent.parent / "maps" / "large.mif"
SYNTHETIC = GridSpec(
    columns=20, rows=17, spacing_m=8.0, docks=64, loading=3, trucks=2, capacity=2, seed=1
)
PALLETS_PER_VEHICLE = 2


class _Enough(Exception):
    """Raised by the recorder to end a run once it has timed `--max-calls` questions."""


@dataclass
class Recorder:
    """Stands in for the supervisor's policy and times every question it passes on."""

    policy: ModifiedBankers = field(default_factory=ModifiedBankers)
    name: str = "modified_bankers"
    move_ns: list[int] = field(default_factory=list)
    state_ns: list[int] = field(default_factory=list)
    fleet_sizes: list[int] = field(default_factory=list)
    max_calls: int = 0  # 0: the whole run

    def admits_move(self, state: FleetState, vehicle: str) -> Verdict:
        if self.max_calls and len(self.move_ns) >= self.max_calls:
            raise _Enough
        started = time.thread_time_ns()
        verdict = self.policy.admits_move(state, vehicle)
        self.move_ns.append(time.thread_time_ns() - started)
        self.fleet_sizes.append(len(state.positions))
        return verdict

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        started = time.thread_time_ns()
        verdict = self.policy.admits_state(state, vehicle)
        self.state_ns.append(time.thread_time_ns() - started)
        return verdict


def pick_map(vehicles: int) -> tuple[Warehouse, str]:
    if LARGE_MAP.exists():
        warehouse = build_warehouse(read_floorplan(LARGE_MAP))
        if len(warehouse.docks) >= vehicles:
            return warehouse, "maps/large.mif"
    if vehicles <= SYNTHETIC.docks:
        spec = SYNTHETIC
        return grid_warehouse(
            spec
        ), f"synthetic {spec.columns}x{spec.rows} grid, capacity {spec.capacity}"
    return docked_grid(vehicles), "bench.supervisor_load.docked_grid (two docks per junction)"


def orders_for(warehouse: Warehouse, pallets: int, rng: random.Random) -> list[SimOrder]:
    """Orders spread over all trucks, one or two stops each, `pallets` pallets in all."""
    kinds = sorted({n.pallet for n in warehouse.loading_stations if n.pallet})
    trucks = warehouse.trucks
    orders: list[SimOrder] = []
    for index, truck in enumerate(trucks):
        share = pallets // len(trucks) + (index < pallets % len(trucks))
        if share == 0:
            continue
        halves = [share - share // 2, share // 2] if share > 1 else [share]
        stops = [Stop(pallets={rng.choice(kinds): count}) for count in halves if count]
        order_id = f"O{index + 1}"
        groups = plan_missions(TruckOrder(truck=truck.id, stops=stops), order_id, warehouse)
        orders.append(SimOrder(order_id, tuple(tuple(g) for g in groups)))
    return orders


def record(vehicles: int, max_calls: int = 0) -> tuple[Recorder, str, dict[str, Any]]:
    """One whole run with `vehicles` vehicles (or its first `max_calls` move questions), every
    policy question timed; the run's wall and CPU time (the simulator's too) besides."""
    warehouse, source = pick_map(vehicles)
    orders = orders_for(warehouse, PALLETS_PER_VEHICLE * vehicles, random.Random(vehicles))
    config = SimConfig(supervisor=SupervisorConfig(policy="modified_bankers"))
    docks = [d.id for d in warehouse.docks[:vehicles]]
    engine = Engine(warehouse, orders, docks, config)
    recorder = Recorder(max_calls=max_calls)
    engine.supervisor.policy = recorder
    started, cpu = time.perf_counter(), time.process_time()
    try:
        outcome = engine.run()
        run: dict[str, Any] = {
            "finished": outcome.finished,
            "deadlock": outcome.deadlock,
            "time_limit": outcome.time_limit,
            "makespan_s": round(outcome.makespan_s, 1),
            "end_s": round(outcome.end_s, 1),
            "pallets_delivered": engine.supervisor.metrics.pallets_delivered,
            "pallets_ordered": engine.supervisor.book.pallets_ordered,
            "collisions": sum(1 for v in outcome.violations if v.kind == "collision"),
        }
        if not outcome.finished:  # which limit ended it: time, a stall, nobody able to move
            run["stopped"] = outcome.deadlock_detail.split(";")[0]
    except _Enough:
        run = {"stopped_at_s": round(engine.now, 1)}
    run["wall_s"] = round(time.perf_counter() - started, 1)
    run["cpu_s"] = round(time.process_time() - cpu, 1)
    return recorder, source, run


def spread(times_ns: list[int]) -> dict[str, Any]:
    """Count, median, 99th percentile and maximum, microseconds."""
    if len(times_ns) < 2:
        return {"count": len(times_ns)}
    times = [t / 1000.0 for t in times_ns]
    return {
        "count": len(times),
        "p50_us": round(statistics.median(times), 1),
        "p99_us": round(statistics.quantiles(times, n=100, method="inclusive")[98], 1),
        "max_us": round(max(times), 1),
    }


def case(vehicles: int, max_calls: int = 0) -> dict[str, Any]:
    recorder, source, run = record(vehicles, max_calls)
    moves = spread(recorder.move_ns)
    return {
        "vehicles": vehicles,
        "map": source,
        "simulation": run,
        "mean_vehicles_out_of_dock": round(statistics.fmean(recorder.fleet_sizes), 1),
        **{k: v for k, v in moves.items() if k != "count"},
        "admits_move_calls": moves["count"],
        "admits_move_cpu_s": round(sum(recorder.move_ns) / 1e9, 1),
        "admits_state": spread(recorder.state_ns),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.decision_latency", description=__doc__)
    parser.add_argument("--fleets", default=",".join(map(str, FLEETS)))
    parser.add_argument(
        "--max-calls", type=int, default=0, help="stop each run after N move questions (0: never)"
    )
    args = parser.parse_args(argv)
    fleets = [int(n) for n in args.fleets.split(",")]
    print(
        json.dumps(
            {
                "benchmark": "decision_latency",
                "policy": "modified_bankers",
                "timing": "every admits_move of a whole run, as asked; thread CPU time",
                "max_calls": args.max_calls,
                "cases": [case(n, args.max_calls) for n in fleets],
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
