"""Decision latency of the modified Banker's test on real fleet states, 4 to 100 vehicles.

Run `python -m bench.decision_latency`; prints JSON. For each fleet size a WAREHOUSim run on a
large map records the first `SAMPLES` `admits_move(state, vehicle)` questions the supervisor asks
(the real states of a fleet at work, with routes, queues and stations taken) and then stops: a
whole run with 64 vehicles takes too long. Afterwards each recorded question is timed alone,
best of a few repeats of a fresh policy (cold: the whole waits-for relation computed, as for
the first question about a state; the supervisor's later questions about it, and about a state
one move on, derive the relation and cost less), with `time.perf_counter_ns`. The JSON gives the
median and the 99th percentile in microseconds, and which map was used: `maps/large.mif` when it
has a dock for every vehicle, otherwise a large synthetic grid (`warehouse.synthetic`).
"""

from __future__ import annotations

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

FLEETS = (4, 16, 64, 100)
LARGE_MAP = Path(__file__).resolve().parent.parent / "maps" / "large.mif"
SYNTHETIC = GridSpec(
    columns=20, rows=17, spacing_m=8.0, docks=64, loading=3, trucks=2, capacity=2, seed=1
)
PALLETS_PER_VEHICLE = 2
SAMPLES = 200
REPEATS = 3


class _Enough(Exception):
    """Raised by the recorder to end the simulation once it holds enough questions."""


@dataclass
class Recorder:
    """Stands in for the supervisor's policy and keeps the first SAMPLES move questions."""

    policy: ModifiedBankers = field(default_factory=ModifiedBankers)
    name: str = "modified_bankers"
    asked: list[tuple[FleetState, str]] = field(default_factory=list)

    def admits_move(self, state: FleetState, vehicle: str) -> Verdict:
        if len(self.asked) >= SAMPLES:
            raise _Enough
        self.asked.append((state, vehicle))
        return self.policy.admits_move(state, vehicle)

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        return self.policy.admits_state(state, vehicle)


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


def record(vehicles: int) -> tuple[Recorder, str, dict[str, Any]]:
    warehouse, source = pick_map(vehicles)
    orders = orders_for(warehouse, PALLETS_PER_VEHICLE * vehicles, random.Random(vehicles))
    config = SimConfig(supervisor=SupervisorConfig(policy="modified_bankers"))
    docks = [d.id for d in warehouse.docks[:vehicles]]
    engine = Engine(warehouse, orders, docks, config)
    recorder = Recorder()
    engine.supervisor.policy = recorder
    try:
        outcome = engine.run()
        run = {"finished": outcome.finished, "makespan_s": round(outcome.makespan_s, 1)}
    except _Enough:
        run = {
            "stopped_at_s": round(engine.now, 1),
            "pallets_delivered": engine.supervisor.metrics.pallets_delivered,
        }
    return recorder, source, run


def time_decisions(samples: list[tuple[FleetState, str]]) -> list[float]:
    """Best-of-REPEATS time of each decision, microseconds, each asked of a fresh policy (the
    policy keeps the last state's waits-for relation, which would flatter the repeats)."""
    times: list[float] = []
    for state, vehicle in samples:
        best = None
        for _ in range(REPEATS):
            policy = ModifiedBankers()
            started = time.perf_counter_ns()
            policy.admits_move(state, vehicle)
            took = time.perf_counter_ns() - started
            best = took if best is None else min(best, took)
        assert best is not None
        times.append(best / 1000.0)
    return times


def case(vehicles: int) -> dict[str, Any]:
    recorder, source, run = record(vehicles)
    samples = recorder.asked
    times = time_decisions(samples)
    on_the_floor = [len(state.vehicles) for state, _ in samples]
    return {
        "vehicles": vehicles,
        "map": source,
        "simulation": run,
        "decisions_timed": len(times),
        "mean_vehicles_out_of_dock": round(statistics.fmean(on_the_floor), 1),
        "median_us": round(statistics.median(times), 1),
        "p99_us": round(statistics.quantiles(times, n=100)[98], 1),
        "max_us": round(max(times), 1),
    }


def main() -> None:
    print(
        json.dumps(
            {
                "benchmark": "decision_latency",
                "policy": "modified_bankers",
                "timing": f"best of {REPEATS} per recorded admits_move call, perf_counter_ns",
                "cases": [case(n) for n in FLEETS],
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
