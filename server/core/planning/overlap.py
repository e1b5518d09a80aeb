"""Route overlap (paper section V-B): how much lane length a route shares with the others.

A route is start -> loading station -> truck along shortest paths. Its lanes are its consecutive
node pairs, undirected and counted once per route. Two routes overlap by the total length of the
lanes both use, a lane's length being the graph distance between its two (adjacent) nodes.

`LaneLoad` keeps, for a set of routes, how many of them use each lane. The overlap cost (each
route's overlap with every other route, summed) is then sum(length * n * (n - 1)) over lanes used
by n routes, so adding or removing one route changes it by a sum over that route's lanes only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from server.core.planning.problem import CostTable, MissionSlot, VehicleSlot

LaneKey = tuple[str, str]


def lanes_of(path: Sequence[str]) -> set[LaneKey]:
    """Undirected lanes of a node path; repeated nodes (a zero-length step) are no lane."""
    return {(u, v) if u < v else (v, u) for u, v in zip(path, path[1:], strict=False) if u != v}


Route = tuple[tuple[LaneKey, float], ...]


@dataclass
class RouteBook:
    """Routes as (lane, length) pairs for one problem, asking the graph for each path only once.

    Routes are kept per (start, loading station, truck), so missions between the same stations
    share one. An unreachable pair has an empty route: `path` is only asked for reachable ends.
    """

    table: CostTable
    _paths: dict[tuple[str, str], dict[LaneKey, float]] = field(default_factory=dict, init=False)
    _routes: dict[tuple[str, str, str], Route] = field(default_factory=dict, init=False)

    def route(self, vehicle: VehicleSlot, mission: MissionSlot) -> Route:
        """Lanes, with their lengths, that `vehicle` would drive to carry out `mission`."""
        key = (vehicle.start, mission.loading_station, mission.truck)
        route = self._routes.get(key)
        if route is None and not math.isfinite(self.table.cost(vehicle, mission)):
            route = self._routes[key] = ()
        if route is None:
            lanes = dict(self._segment(vehicle.start, mission.loading_station))
            lanes.update(self._segment(mission.loading_station, mission.truck))
            route = self._routes[key] = tuple(lanes.items())
        return route

    def _segment(self, u: str, v: str) -> dict[LaneKey, float]:
        segment = self._paths.get((u, v))
        if segment is None:
            lanes = sorted(lanes_of(self.table.problem.path(u, v)))
            segment = self._paths[(u, v)] = {lane: self._length(lane) for lane in lanes}
        return segment

    def _length(self, lane: LaneKey) -> float:
        length = self.table.distance(*lane)
        if not math.isfinite(length):
            raise ValueError(f"path uses lane {lane[0]}-{lane[1]} but distance says unreachable")
        return length


@dataclass
class LaneLoad:
    """How many routes use each lane, and the resulting overlap cost."""

    cost: float = 0.0
    _count: dict[LaneKey, int] = field(default_factory=dict, init=False)

    def add(self, route: Route) -> None:
        """Count one more route; each lane it shares with n routes adds 2 * n * length."""
        count = self._count
        for lane, length in route:
            n = count.get(lane, 0)
            if n:
                self.cost += 2.0 * n * length
            count[lane] = n + 1

    def remove(self, route: Route) -> None:
        """Forget one route previously added."""
        count = self._count
        for lane, length in route:
            n = count[lane] - 1
            if n:
                self.cost -= 2.0 * n * length
                count[lane] = n
            else:
                del count[lane]


def overlap_length(a: Route, b: Route) -> float:
    """Total length of the lanes two routes share."""
    shared = {lane for lane, _ in a} & {lane for lane, _ in b}
    return sum(length for lane, length in a if lane in shared)
