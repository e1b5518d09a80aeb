"""Spreading the idle vehicles over the loading stations, so they do not queue at one.

A loading station serves one vehicle at a time (it lifts, and the next pallet is produced).
Distance alone sends every idle vehicle to the nearest station: in S1 all four AGVs leave
their docks for Loading-A, and the fourth lifts 60 s after the first, held on the dock row
meanwhile. So the idle vehicles are assigned once more, among the missions the busy vehicles
do not keep, with every vehicle charged `queue_m` metres for each vehicle ahead of it at its
station: those already bound there (`AssignmentProblem.bound_for`) and those sent there now.

The charge depends only on how many go to a station, not on which mission they take, so the
problem stays a linear assignment: a station offers slots 0, 1, 2, ... and slot p costs the
vehicle's distance to the station, the p-th shortest of its missions' loaded legs and
(bound + p) * queue_m. Slot costs grow with p, so the slots taken are always the first ones
and the answer is the exact optimum of distance plus charge.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from server.core.planning.lap import optimal_pairs
from server.core.planning.problem import AssignmentProblem, CostTable


def spread_over_stations(
    problem: AssignmentProblem,
    table: CostTable,
    pairs: list[tuple[int, int]],
    queue_m: float,
) -> list[tuple[int, int]]:
    """`pairs` (vehicle index, mission index) with the idle vehicles' missions chosen again,
    charging `queue_m` per vehicle ahead at a loading station; busy vehicles keep theirs."""
    idle = [i for i, v in enumerate(problem.vehicles) if v.idle]
    if queue_m <= 0.0 or not idle:
        return pairs
    kept = [(i, j) for i, j in pairs if not problem.vehicles[i].idle]
    taken = {j for _, j in kept}
    by_station: dict[str, list[int]] = defaultdict(list)
    for j, mission in enumerate(problem.missions):
        if j not in taken:
            by_station[mission.loading_station].append(j)
    slots: list[tuple[int, int]] = []  # (mission index, vehicles ahead) of each column
    for station, missions in by_station.items():
        missions.sort(key=lambda j: table.distance(station, problem.missions[j].truck))
        bound = problem.bound_for.get(station, 0)
        slots += [(j, bound + p) for p, j in enumerate(missions[: len(idle)])]
    if not slots:
        return kept
    costs = np.array(
        [
            [
                table.cost(problem.vehicles[i], problem.missions[j]) + ahead * queue_m
                for j, ahead in slots
            ]
            for i in idle
        ]
    )
    return kept + [(idle[row], slots[col][0]) for row, col in optimal_pairs(costs)]
