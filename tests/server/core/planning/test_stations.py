"""Spreading idle vehicles over loading stations: the exact optimum of distance plus queue
charge, checked against brute force, and what it changes against plain distance."""

from __future__ import annotations

import itertools
import math
from collections import Counter

from hypothesis import given, settings
from hypothesis import strategies as st

from server.core.planning import MunkresPlanner, MunkresSAPlanner
from server.core.planning.lap import optimal_pairs
from server.core.planning.problem import AssignmentProblem, CostTable, MissionSlot, VehicleSlot
from server.core.planning.stations import FLOW_MAX_IDLE, spread_over_stations

# a line: the docks at 0 and 2, stations A, B and C at 10, 16 and 22, the truck at 12 (a
# mission costs 12 m from the dock through A, 20 m through B and 32 m through C), a second
# truck at 15
PLACES = {
    "dock": 0.0, "other-dock": 2.0, "A": 10.0, "B": 16.0, "C": 22.0, "truck": 12.0,
    "truck-2": 15.0,
}  # fmt: skip


def _problem(
    vehicles: list[VehicleSlot],
    stations: list[str],
    bound_for: dict[str, int] | None = None,
    trucks: list[str] | None = None,
    bound_to: dict[str, int] | None = None,
) -> AssignmentProblem:
    trucks = trucks or ["truck"] * len(stations)
    missions = tuple(
        MissionSlot(f"m{k}", s, t) for k, (s, t) in enumerate(zip(stations, trucks, strict=True))
    )
    return AssignmentProblem(
        vehicles=tuple(vehicles),
        missions=missions,
        distance=lambda u, v: abs(PLACES[u] - PLACES[v]),
        path=lambda u, v: [u, v],
        bound_for=bound_for or {},
        bound_to=bound_to or {},
    )


def _stations_of(problem: AssignmentProblem, decision: dict[str, str]) -> Counter[str]:
    by_id = {m.id: m for m in problem.missions}
    return Counter(by_id[m].loading_station for m in decision.values())


def _idle(count: int) -> list[VehicleSlot]:
    return [VehicleSlot(f"v{k}", "dock", True) for k in range(count)]


def test_distance_alone_sends_every_idle_vehicle_to_the_nearest_station() -> None:
    problem = _problem(_idle(4), ["A"] * 4 + ["B"] * 4)
    assert _stations_of(problem, MunkresPlanner().assign(problem)) == {"A": 4}


def test_a_queue_charge_spreads_them_where_the_wait_outweighs_the_detour() -> None:
    problem = _problem(_idle(4), ["A"] * 4 + ["B"] * 4)
    # A's slots cost 12, 22, 32, 42 m, B's 20, 30, 40 m: the four cheapest are two of each
    assert _stations_of(problem, MunkresPlanner(station_queue_m=10.0).assign(problem)) == {
        "A": 2,
        "B": 2,
    }


def test_vehicles_already_bound_for_a_station_count_as_ahead() -> None:
    problem = _problem(_idle(1), ["A", "C"], bound_for={"A": 2})
    assert _stations_of(problem, MunkresPlanner().assign(problem)) == {"A": 1}
    # C costs 20 m more than A: two vehicles ahead at A outweigh that at more than 10 m each
    assert _stations_of(problem, MunkresPlanner(station_queue_m=11.0).assign(problem)) == {"C": 1}
    assert _stations_of(problem, MunkresPlanner(station_queue_m=9.0).assign(problem)) == {"A": 1}


def test_a_queue_at_the_truck_counts_too() -> None:
    # through A to the truck 12 m, to truck-2 15 m: one charge of 10 m at the truck outweighs 3 m
    problem = _problem(_idle(2), ["A", "A", "A"], trucks=["truck", "truck", "truck-2"])
    trucks = {problem.missions[int(m[1:])].truck for m in MunkresPlanner().assign(problem).values()}
    assert trucks == {"truck"}
    spread = MunkresPlanner(station_queue_m=10.0).assign(problem)
    assert {problem.missions[int(m[1:])].truck for m in spread.values()} == {"truck", "truck-2"}
    one = _problem(_idle(1), ["A", "A"], trucks=["truck", "truck-2"], bound_to={"truck": 1})
    assert MunkresPlanner(station_queue_m=10.0).assign(one) == {"v0": "m1"}


def test_busy_vehicles_keep_the_missions_kept_for_them() -> None:
    vehicles = [VehicleSlot("busy", "A", False), VehicleSlot("idle", "dock", True)]
    problem = _problem(vehicles, ["A", "A", "B"])
    table = CostTable(problem)
    pairs = optimal_pairs(table.matrix(problem.vehicles, problem.missions))
    spread = spread_over_stations(problem, table, pairs, 50.0)
    assert [p for p in spread if p[0] == 0] == [p for p in pairs if p[0] == 0]
    assert len({j for _, j in spread}) == len(spread)


def test_the_annealing_planner_spreads_a_fleet_too_small_to_anneal() -> None:
    problem = _problem(_idle(4), ["A"] * 4 + ["B"] * 4)
    planner = MunkresSAPlanner(station_queue_m=10.0)  # min_vehicles 16: no annealing
    assert _stations_of(problem, planner.assign(problem)) == {"A": 2, "B": 2}


def _charged(problem: AssignmentProblem, pairs: list[tuple[int, int]], queue_m: float) -> float:
    table = CostTable(problem)
    total = sum(table.cost(problem.vehicles[i], problem.missions[j]) for i, j in pairs)
    for bound, place in ((problem.bound_for, "loading_station"), (problem.bound_to, "truck")):
        sent = Counter(getattr(problem.missions[j], place) for _, j in pairs)
        for station, count in sent.items():
            total += queue_m * sum(bound.get(station, 0) + k for k in range(count))
    return total


@settings(max_examples=150, deadline=None)
@given(
    idle=st.lists(st.sampled_from(["dock", "other-dock", "truck"]), min_size=1, max_size=4),
    missions=st.lists(
        st.tuples(st.sampled_from(["A", "B", "C"]), st.sampled_from(["truck", "truck-2"])),
        min_size=1,
        max_size=5,
    ),
    bound=st.dictionaries(st.sampled_from(["A", "B", "C", "truck", "truck-2"]), st.integers(0, 3)),
    queue_m=st.floats(0.5, 40.0),
)
def test_the_spread_is_the_exact_optimum_of_distance_plus_queue_charge(
    idle: list[str], missions: list[tuple[str, str]], bound: dict[str, int], queue_m: float
) -> None:
    vehicles = [VehicleSlot(f"v{k}", start, True) for k, start in enumerate(idle)]
    stations = [s for s, _ in missions]
    trucks = [t for _, t in missions]
    at_trucks = {k: v for k, v in bound.items() if k.startswith("truck")}
    at_stations = {k: v for k, v in bound.items() if k not in at_trucks}
    problem = _problem(vehicles, stations, at_stations, trucks, at_trucks)
    spread = spread_over_stations(problem, CostTable(problem), [], queue_m)
    assert len({i for i, _ in spread}) == len(spread) == min(len(idle), len(stations))
    assert len({j for _, j in spread}) == len(spread)
    best = math.inf
    for chosen in itertools.permutations(range(len(stations)), min(len(idle), len(stations))):
        rows = itertools.permutations(range(len(idle)), len(chosen))
        for row_order in rows:
            pairs = list(zip(row_order, chosen, strict=True))
            best = min(best, _charged(problem, pairs, queue_m))
    assert _charged(problem, spread, queue_m) <= best + 0.01 * (len(idle) + 1)  # centimetres


def test_more_idle_vehicles_than_the_flow_takes_are_spread_one_by_one() -> None:
    count = FLOW_MAX_IDLE + 6  # 70
    problem = _problem(_idle(count), ["A"] * count + ["B"] * count)
    decision = MunkresPlanner(station_queue_m=10.0).assign(problem)
    assert len(decision) == count and len(set(decision.values())) == count
    # the k-th at A costs 12 + 10k m, the k-th at B 20 + 10k m: the cheapest 70 places are
    # 35 at each (distance alone sends all 70 to A)
    assert _stations_of(problem, decision) == {"A": count // 2, "B": count // 2}
