"""The mission assignment problem (paper section V): who could do what, and at which cost.

A problem is a snapshot: the vehicles (idle or busy), the unassigned missions and two callables
over the lane graph. Planners read it and return the decision function X_t: pairs for vehicles
that are idle now. Busy vehicles take part with the node where their current mission ends, so a
mission they are best placed for is kept for them instead of going to a worse idle vehicle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt

Distance = Callable[[str, str], float]
PathFinder = Callable[[str, str], Sequence[str]]


@dataclass(frozen=True)
class VehicleSlot:
    """A vehicle as the planner sees it.

    `start` is the node where its next mission would start: its current node if idle, the end of
    its current mission if busy.
    """

    id: str
    start: str
    idle: bool


@dataclass(frozen=True)
class MissionSlot:
    """One pallet to carry from a loading station to a truck (both node ids)."""

    id: str
    loading_station: str
    truck: str


@dataclass(frozen=True)
class AssignmentProblem:
    """Vehicles, unassigned missions and the lane graph's shortest distance and path (metres).

    `distance` may return `math.inf` for an unreachable pair; such a pair is never assigned.
    `path` gives the node ids of a shortest path, both ends included; it is only used to measure
    how much routes overlap. `bound_for`: loading station -> vehicles already on their way to
    lift a pallet there (or lifting), which a new one would queue behind; `bound_to`: truck ->
    vehicles with a mission that ends there, not yet dropped.
    """

    vehicles: tuple[VehicleSlot, ...]
    missions: tuple[MissionSlot, ...]
    distance: Distance
    path: PathFinder
    bound_for: Mapping[str, int] = field(default_factory=dict)
    bound_to: Mapping[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        _require_unique("vehicle", (v.id for v in self.vehicles))
        _require_unique("mission", (m.id for m in self.missions))

    @property
    def idle_vehicles(self) -> tuple[VehicleSlot, ...]:
        """Vehicles that may be given a mission now."""
        return tuple(v for v in self.vehicles if v.idle)


class Planner(Protocol):
    """An assignment strategy. It may keep state across calls, so each supervisor owns its own."""

    name: str

    def assign(self, problem: AssignmentProblem) -> dict[str, str]:
        """Return idle vehicle id -> mission id; each mission at most once."""
        ...


def _require_unique(kind: str, ids: Iterable[str]) -> None:
    seen: set[str] = set()
    for item in ids:
        if item in seen:
            raise ValueError(f"duplicate {kind} id {item!r} in assignment problem")
        seen.add(item)


@dataclass
class CostTable:
    """Pair costs c(v, m) for one problem, with each distance asked of the graph only once.

    c(v, m) = distance(v.start, m.loading_station) + distance(m.loading_station, m.truck).
    An unreachable pair (infinite or NaN distance) costs `math.inf`.
    """

    problem: AssignmentProblem
    _memo: dict[tuple[str, str], float] = field(default_factory=dict, init=False, repr=False)

    def distance(self, u: str, v: str) -> float:
        """Shortest distance, cached; NaN and negative answers count as unreachable."""
        key = (u, v)
        if key not in self._memo:
            d = float(self.problem.distance(u, v))
            self._memo[key] = d if d >= 0.0 and not math.isnan(d) else math.inf
        return self._memo[key]

    def cost(self, vehicle: VehicleSlot, mission: MissionSlot) -> float:
        """Distance to drive for `vehicle` to carry out `mission`."""
        to_load = self.distance(vehicle.start, mission.loading_station)
        return to_load + self.distance(mission.loading_station, mission.truck)

    def matrix(
        self, vehicles: Sequence[VehicleSlot], missions: Sequence[MissionSlot]
    ) -> npt.NDArray[np.float64]:
        """Rows are vehicles, columns missions; unreachable pairs are `inf`.

        The graph is asked once per distinct (start, loading station) and (station, truck).
        """
        starts = {s: k for k, s in enumerate(dict.fromkeys(v.start for v in vehicles))}
        loads = {s: k for k, s in enumerate(dict.fromkeys(m.loading_station for m in missions))}
        to_load = np.array(
            [[self.distance(s, ls) for ls in loads] for s in starts], dtype=np.float64
        ).reshape(len(starts), len(loads))
        leg = np.array([self.distance(m.loading_station, m.truck) for m in missions])
        rows = np.array([starts[v.start] for v in vehicles], dtype=np.intp)
        cols = np.array([loads[m.loading_station] for m in missions], dtype=np.intp)
        return to_load[np.ix_(rows, cols)] + leg.reshape(1, len(missions))


def decision(
    problem: AssignmentProblem, pairs: Iterable[tuple[int, int]], costs: npt.NDArray[np.float64]
) -> dict[str, str]:
    """The decision function X_t: the feasible (vehicle, mission) index pairs of idle vehicles."""
    out: dict[str, str] = {}
    for i, j in pairs:
        vehicle = problem.vehicles[i]
        if vehicle.idle and math.isfinite(costs[i, j]):
            out[vehicle.id] = problem.missions[j].id
    return out
