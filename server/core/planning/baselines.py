"""Simple assignment strategies to compare Munkres + annealing against (paper section V).

The paper tried cyclic selection of stations and "the station with the most requested pallets"
before settling on Munkres; greedy is what openTCS's dispatcher does. All three decide for idle
vehicles only, never assign an unreachable pair, and break ties by the order vehicles and
missions appear in the problem (missions first in the problem are the more urgent ones).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from server.core.planning.problem import AssignmentProblem, CostTable, MissionSlot, VehicleSlot


@dataclass
class GreedyPlanner:
    """Repeatedly takes the globally cheapest pair of a free idle vehicle and a free mission."""

    name: str = field(default="greedy", init=False)

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        """Pairs in ascending cost; ties go to the earlier vehicle, then the earlier mission.

        A stable sort of the row-major matrix gives exactly that tie order.
        """
        vehicles, missions = problem.idle_vehicles, problem.missions
        costs = CostTable(problem).matrix(vehicles, missions)
        flat = costs.ravel()
        order = np.argsort(flat, kind="stable")
        out: dict[str, str] = {}
        taken: set[int] = set()
        for k in order[np.isfinite(flat[order])].tolist():
            if len(out) == min(len(vehicles), len(missions)):
                break
            i, j = divmod(k, len(missions))
            if vehicles[i].id not in out and j not in taken:
                out[vehicles[i].id] = missions[j].id
                taken.add(j)
        return out


@dataclass
class CyclicPlanner:
    """Each idle vehicle takes the next loading station, round-robin, that has missions waiting.

    Stations go round in order of their node ids, and the pointer (the station served last)
    is kept across calls, so successive decisions spread vehicles over the stations. A vehicle
    skips stations it cannot reach; at a station it takes the first waiting mission.
    """

    name: str = field(default="cyclic", init=False)
    _last_station: str | None = field(default=None, init=False, repr=False)

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        """Walk the idle vehicles in order, each advancing the round-robin pointer."""
        table = CostTable(problem)
        waiting = list(problem.missions)
        out: dict[str, str] = {}
        for vehicle in problem.idle_vehicles:
            mission = self._next_mission(table, vehicle, waiting)
            if mission is not None:
                out[vehicle.id] = mission.id
                waiting.remove(mission)
                self._last_station = mission.loading_station
        return out

    def _next_mission(
        self, table: CostTable, vehicle: VehicleSlot, waiting: list[MissionSlot]
    ) -> MissionSlot | None:
        stations = sorted({m.loading_station for m in waiting})
        last = self._last_station
        turn = [s for s in stations if last is None or s > last] + [
            s for s in stations if last is not None and s <= last
        ]
        for station in turn:
            for mission in waiting:
                if mission.loading_station == station and math.isfinite(
                    table.cost(vehicle, mission)
                ):
                    return mission
        return None


@dataclass
class MostRequestedPlanner:
    """The station with the most waiting missions goes first, served by its nearest idle vehicle.

    Ties between stations go to the one whose first waiting mission comes earlier; "nearest"
    is the cheapest full mission cost c(v, m), ties to the earlier vehicle.
    """

    name: str = field(default="most_requested", init=False)

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        """Serve stations by demand until idle vehicles or reachable missions run out."""
        table = CostTable(problem)
        free = list(problem.idle_vehicles)
        waiting = list(problem.missions)
        out: dict[str, str] = {}
        while free and waiting:
            demand = Counter(m.loading_station for m in waiting)
            mission = max(waiting, key=lambda m: demand[m.loading_station])
            waiting.remove(mission)
            vehicle = min(free, key=lambda v: table.cost(v, mission))
            if math.isfinite(table.cost(vehicle, mission)):
                out[vehicle.id] = mission.id
                free.remove(vehicle)
        return out
