"""Spreading the idle vehicles over the stations, so that they do not queue at one.

A loading station serves one vehicle at a time (it lifts, and the next pallet is produced), and
so does a truck (one vehicle drops at a time). Distance alone sends every idle vehicle the same
way: in S1 all four AGVs left their docks for Loading-A, the fourth lifting 60 s after the
first, and then all carried their pallets to the nearer Truck-1, whose bay took them one by
one while Truck-2 stood empty for 170 s. So the idle vehicles' missions are chosen once more,
among those the busy vehicles do not keep, with every vehicle charged `queue_m` metres for each
vehicle ahead of it at its loading station and again at its truck: those already bound there
(`AssignmentProblem.bound_for`, `bound_to`) and those sent there now.

That is a min-cost flow, solved exactly: each idle vehicle sends one unit to the loading
station of its choice (its distance there), through the station's queue (the k-th unit costs
(bound + k) * queue_m), along a mission's loaded leg to its truck (as many units as the
station has missions for that truck), through the truck's queue, to the sink. The charge grows
with every vehicle added, so cheaper queue places are always filled first and the flow's cost
is the assignment's distance plus its charge. A single idle vehicle (the usual question) and
very many (`FLOW_MAX_IDLE`) take their missions one by one instead.
"""

from __future__ import annotations

from collections import Counter, defaultdict

import networkx as nx

from server.core.planning.problem import AssignmentProblem, CostTable

_CM = 100  # network simplex wants whole numbers: costs in centimetres
FLOW_MAX_IDLE = 64
"""More idle vehicles than this take their missions one by one instead of by the exact flow,
whose time grows fast with them (40 ms for 64 idle vehicles, 1.2 s for 500)."""


def spread_over_stations(
    problem: AssignmentProblem,
    table: CostTable,
    pairs: list[tuple[int, int]],
    queue_m: float,
) -> list[tuple[int, int]]:
    """`pairs` (vehicle index, mission index) with the idle vehicles' missions chosen again,
    charging `queue_m` per vehicle ahead at a station; busy vehicles keep theirs."""
    idle = [i for i, v in enumerate(problem.vehicles) if v.idle]
    if queue_m <= 0.0 or not idle:
        return pairs
    kept = [(i, j) for i, j in pairs if not problem.vehicles[i].idle]
    taken = {j for _, j in kept}
    kinds: dict[tuple[str, str], list[int]] = defaultdict(list)  # (station, truck) -> missions
    for j, mission in enumerate(problem.missions):
        if j not in taken and table.distance(mission.loading_station, mission.truck) < float("inf"):
            kinds[(mission.loading_station, mission.truck)].append(j)
    if len(idle) == 1 or len(idle) > FLOW_MAX_IDLE:
        return kept + _one_by_one(problem, table, idle, kinds, queue_m)
    flow = _flow(problem, table, idle, kinds, queue_m)
    sent: dict[tuple[str, str], int] = {
        kind: flow[("load", kind[0])].get(("truck", kind[1]), 0) for kind in kinds
    }
    # the vehicles at a station are alike after it: hand its missions out in order
    handed: dict[str, list[int]] = defaultdict(list)
    for kind in sorted(kinds):
        handed[kind[0]] += kinds[kind][: sent[kind]]
    out = list(kept)
    for i in idle:
        station = next((str(s) for (_, s), f in flow[("vehicle", i)].items() if f), None)
        if station is not None:
            out.append((i, handed[station].pop(0)))
    return out


def _one_by_one(
    problem: AssignmentProblem,
    table: CostTable,
    idle: list[int],
    kinds: dict[tuple[str, str], list[int]],
    queue_m: float,
) -> list[tuple[int, int]]:
    """Each idle vehicle in turn takes its cheapest mission, those before it counted in the
    queues: the flow's answer for one vehicle, and close to it for very many."""
    at_station = Counter(problem.bound_for)
    at_truck = Counter(problem.bound_to)
    out: list[tuple[int, int]] = []
    for i in idle:
        start = problem.vehicles[i].start
        offers: list[tuple[int, int, tuple[str, str]]] = []  # (centimetres, mission, kind)
        for (station, truck), missions in kinds.items():
            metres = table.distance(start, station) + table.distance(station, truck)
            if missions and metres < float("inf"):
                ahead = at_station[station] + at_truck[truck]
                offers.append((_cm(metres + ahead * queue_m), missions[0], (station, truck)))
        if offers:
            _, mission, (station, truck) = min(offers)
            at_station[station] += 1
            at_truck[truck] += 1
            kinds[(station, truck)].pop(0)
            out.append((i, mission))
    return out


def _flow(
    problem: AssignmentProblem,
    table: CostTable,
    idle: list[int],
    kinds: dict[tuple[str, str], list[int]],
    queue_m: float,
) -> dict[tuple[str, object], dict[tuple[str, object], int]]:
    """The min-cost flow of as many vehicles as can be given a mission (module docstring)."""
    graph = nx.DiGraph()
    stations = sorted({s for s, _ in kinds})
    trucks = sorted({t for _, t in kinds})
    for i in idle:
        graph.add_edge("source", ("vehicle", i), capacity=1, weight=0)
        for station in stations:
            d = table.distance(problem.vehicles[i].start, station)
            if d < float("inf"):
                graph.add_edge(("vehicle", i), ("queue", station), capacity=1, weight=_cm(d))
    at_station: Counter[str] = Counter()
    at_truck: Counter[str] = Counter()
    for (station, truck), missions in kinds.items():
        leg = _cm(table.distance(station, truck))
        graph.add_edge(("load", station), ("truck", truck), capacity=len(missions), weight=leg)
        at_station[station] += len(missions)
        at_truck[truck] += len(missions)
    for station in stations:
        places = min(len(idle), at_station[station])
        bound = problem.bound_for.get(station, 0)
        _queue(graph, ("queue", station), ("load", station), bound, places, queue_m)
    for truck in trucks:
        places = min(len(idle), at_truck[truck])
        _queue(graph, ("truck", truck), "sink", problem.bound_to.get(truck, 0), places, queue_m)
    if "sink" not in graph or "source" not in graph:
        return defaultdict(dict)
    result: dict[tuple[str, object], dict[tuple[str, object], int]] = defaultdict(dict)
    result.update(nx.max_flow_min_cost(graph, "source", "sink"))
    return result


def _queue(
    graph: nx.DiGraph, entry: object, leave: object, bound: int, places: int, queue_m: float
) -> None:
    """Arcs through a station's queue: the k-th vehicle sent costs (bound + k) * queue_m."""
    for k in range(places):
        place = ("place", entry, k)
        graph.add_edge(entry, place, capacity=1, weight=_cm((bound + k) * queue_m))
        graph.add_edge(place, leave, capacity=1, weight=0)


def _cm(metres: float) -> int:
    return round(metres * _CM)
