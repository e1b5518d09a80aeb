"""Rectangular Munkres (paper section V-A): the assignment of least total distance (`lap`),
then, if asked, the idle vehicles spread over the loading stations (`stations`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from server.core.planning.lap import optimal_pairs
from server.core.planning.problem import AssignmentProblem, CostTable, decision
from server.core.planning.stations import spread_over_stations


@dataclass
class MunkresPlanner:
    """Minimises the summed distance over all vehicles; returns the idle vehicles' pairs.

    `station_queue_m` > 0 then spreads the idle vehicles over the loading stations
    (`stations.spread_over_stations`); 0 is the paper's plain Munkres."""

    station_queue_m: float = 0.0
    name: str = field(default="munkres", init=False)

    def __post_init__(self) -> None:
        check_station_queue(self.name, self.station_queue_m)

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        """Optimal pairs for idle and busy vehicles alike, then X_t (idle ones only)."""
        if not problem.idle_vehicles or not problem.missions:
            return {}
        table = CostTable(problem)
        costs = table.matrix(problem.vehicles, problem.missions)
        pairs = spread_over_stations(problem, table, optimal_pairs(costs), self.station_queue_m)
        return decision(problem, pairs, costs)


def check_station_queue(planner: str, station_queue_m: float) -> None:
    """ValueError unless `station_queue_m` is a number >= 0."""
    if not (station_queue_m >= 0.0 and math.isfinite(station_queue_m)):
        raise ValueError(
            f"{planner}: station_queue_m must be a number >= 0, got {station_queue_m!r}"
        )
