"""How many truly safe moves each safety policy admits, measured against the exhaustive oracle.

Run `python -m bench.permissiveness [--instances N] [--seed S]`; prints JSON. Each instance is
a small generated grid (3..4 x 3 intersections, 2..4 vehicles, capacity 1..2, some lanes
dropped) with random routes dock -> loading -> truck -> own dock. States are the ones reached by
random walks, half under mutex (which also wanders into unsafe states) and half under modified
Banker's. From every truly safe state reached, every physically possible move is judged by each
policy and by the oracle. Reported per policy: the share of truly safe moves it admits
(permissiveness) and the share of its admissions that were unsafe (mutex: how often it lets a
vehicle into a deadlock; the Banker's policies must be at 0). Seeds are recorded so a run can be
repeated exactly.
"""

from __future__ import annotations

import argparse
import json
import random
from collections import Counter
from collections.abc import Hashable, Iterator, Sequence
from typing import Any

from server.core.routing import Router
from server.core.scheduling.fleet_state import AtStation, FleetState
from server.core.scheduling.oracle import Oracle, state_key
from server.core.scheduling.policies import POLICY_NAMES, SafetyPolicy, make_policy
from warehouse.model import Warehouse
from warehouse.synthetic import GridSpec, grid_warehouse

WALK_STEPS = 60
ORACLE_LIMIT = 200_000


def instance(seed: int) -> GridSpec:
    rng = random.Random(seed)
    return GridSpec(
        columns=rng.choice([3, 4]),
        rows=3,
        spacing_m=8.0,
        docks=rng.choice([2, 3, 4]),
        loading=2,
        trucks=2,
        capacity=rng.choice([1, 2]),
        drop_fraction=rng.choice([0.0, 0.2, 0.4]),
        seed=seed,
    )


def start(warehouse: Warehouse, rng: random.Random, vehicles: int) -> FleetState:
    """Every vehicle leaves its dock on a random route dock -> loading -> truck -> own dock."""
    router = Router(warehouse, k=3)
    positions: dict[str, AtStation] = {}
    paths: dict[str, tuple[str, ...]] = {}
    for index, dock in enumerate(d.id for d in warehouse.docks[:vehicles]):
        loading = rng.choice(warehouse.loading_stations).id
        truck = rng.choice(warehouse.trucks).id
        first = rng.choice(router.candidates(dock, loading, truck))
        home = rng.choice(router.candidates(truck, dock, dock))
        positions[f"v{index + 1}"] = AtStation(dock)
        paths[f"v{index + 1}"] = first + home[1:]
    return FleetState.build(warehouse, positions, paths)


def walk(state: FleetState, rng: random.Random, policy: SafetyPolicy) -> Iterator[FleetState]:
    """The states passed by random moves that `policy` admits, the start included."""
    yield state
    for _ in range(WALK_STEPS):
        movers = [v for v in state.vehicles if policy.admits_move(state, v).allowed]
        if not movers:
            return
        state = state.advanced(rng.choice(movers))
        yield state


def measure(seed: int, policies: Sequence[SafetyPolicy]) -> tuple[Counter[str], bool]:
    """Counts for one instance; the flag says the oracle gave up somewhere (counts kept)."""
    spec = instance(seed)
    warehouse = grid_warehouse(spec)
    rng = random.Random(seed)
    oracle = Oracle(max_states=ORACLE_LIMIT)
    counts: Counter[str] = Counter()
    judged: set[tuple[Hashable, str]] = set()
    gave_up = False
    for driver in (make_policy("mutex"), make_policy("modified_bankers")):
        for state in walk(start(warehouse, rng, spec.docks), rng, driver):
            try:
                if not oracle.is_truly_safe(state):
                    continue
                for vehicle in state.vehicles:
                    if (state_key(state), vehicle) in judged:
                        continue
                    judged.add((state_key(state), vehicle))
                    _judge(state, vehicle, policies, oracle, counts)
            except RuntimeError:
                gave_up = True
    return counts, gave_up


def _judge(
    state: FleetState,
    vehicle: str,
    policies: Sequence[SafetyPolicy],
    oracle: Oracle,
    counts: Counter[str],
) -> None:
    if not state.step_is_possible(vehicle):
        return
    safe = oracle.is_truly_safe(state.advanced(vehicle))
    counts["moves"] += 1
    counts["safe_moves"] += safe
    for policy in policies:
        if policy.admits_move(state, vehicle).allowed:
            counts[f"{policy.name}:admitted"] += 1
            counts[f"{policy.name}:{'safe' if safe else 'unsafe'}"] += 1


def _ratio(numerator: int, denominator: int) -> float | None:
    return round(numerator / denominator, 4) if denominator else None


def report(seeds: Sequence[int]) -> dict[str, Any]:
    policies = [make_policy(name) for name in POLICY_NAMES]
    totals: Counter[str] = Counter()
    gave_up: list[int] = []
    for seed in seeds:
        counts, incomplete = measure(seed, policies)
        totals.update(counts)
        if incomplete:
            gave_up.append(seed)
    table = {
        p.name: {
            "admitted": totals[f"{p.name}:admitted"],
            "admitted_safe": totals[f"{p.name}:safe"],
            "admitted_unsafe": totals[f"{p.name}:unsafe"],
            "share_of_safe_moves_admitted": _ratio(totals[f"{p.name}:safe"], totals["safe_moves"]),
            "unsafe_admission_rate": _ratio(
                totals[f"{p.name}:unsafe"], totals[f"{p.name}:admitted"]
            ),
        }
        for p in policies
    }
    return {
        "benchmark": "permissiveness",
        "instances": len(seeds),
        "seeds": list(seeds),
        "instance_rule": "bench.permissiveness.instance(seed): GridSpec drawn from the seed",
        "walk_steps": WALK_STEPS,
        "moves_from_truly_safe_states": totals["moves"],
        "truly_safe_moves": totals["safe_moves"],
        "oracle_gave_up_on_seeds": gave_up,
        "policies": table,
    }


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.permissiveness")
    parser.add_argument("--instances", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0, help="first seed; seeds run consecutively")
    args = parser.parse_args(argv)
    seeds = list(range(args.seed, args.seed + args.instances))
    print(json.dumps(report(seeds), indent=2))


if __name__ == "__main__":
    main()
