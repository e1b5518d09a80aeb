"""An interference-free upper bound on a lifelong run's throughput in its window, so the
figure a run reports can be judged against what no schedule could beat.

Pallets delivered in the window [start, end] (span S) are at most the least of:
- fleet: every delivered mission took one vehicle at least its least cycle: the least empty
  leg from the truck it last dropped at to its loading station (a detour home to its dock
  only adds time), the lift, the least loaded leg to its truck, the drop (`LegTimes`:
  WAREHOUSim's speed profile and spot turns, other vehicles ignored). Only a vehicle's first
  mission may start at its dock instead, saving at most the largest such saving. A vehicle's
  missions delivered in the window fit in S plus the part of its first one begun before the
  window (at most the longest cycle), so the count is at most the most of the cheapest
  cycles that fit in N x (S + longest cycle + largest saving).
- trucks: a truck station holds one vehicle at a time, and two drops there are at least a
  drop and a turn round apart (the vehicle leaves the way it came in): per station at most
  S / (drop + turn) + 1, and never more than were ordered for it.
- loading stations: two lifts at one station are at least a lift and a turn round apart, and
  at least the pallet's respawn time; a lift counted in the window happened at most a loaded
  leg and a drop before its start: per station at most (S + that lead) / gap + 1, and never
  more than were ordered from it.
- orders: what was ordered by the end and not delivered before the start.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from warehouse.orders.missions import Mission
from warehousim.leg_times import LegTimes


@dataclass(frozen=True)
class ThroughputBound:
    """Most pallets deliverable in the window by each argument, and the least of them."""

    span_s: float
    fleet: int
    trucks: int
    loading: int
    ordered: int

    @property
    def pallets(self) -> int:
        return min(self.fleet, self.trucks, self.loading, self.ordered)

    @property
    def per_hour(self) -> float:
        return 3600.0 * self.pallets / self.span_s if self.span_s > 0 else math.inf

    @property
    def limit(self) -> str:
        """The argument that binds (the first of equals, in the order of the docstring)."""
        terms = {"fleet": self.fleet, "trucks": self.trucks, "loading": self.loading}
        terms["orders"] = self.ordered
        return min(terms, key=lambda name: terms[name])


def throughput_bound(
    missions: Sequence[Mission],
    delivered_before: int,
    vehicles: int,
    docks: Sequence[str],
    span_s: float,
    legs: LegTimes,
    lift_s: float,
    drop_s: float,
    respawn_s: float,
) -> ThroughputBound:
    """The bound for a window of `span_s` seconds; `missions` are those ordered by its end,
    `delivered_before` the pallets delivered before it began, `docks` the fleet's docks."""
    if not missions:
        return ThroughputBound(span_s, 0, 0, 0, 0)
    trucks = sorted({m.truck for m in missions})
    pairs = [_cycles(m, docks, trucks, legs, lift_s, drop_s) for m in missions]
    cycles = sorted(truck for truck, _ in pairs)
    saving = max(truck - dock for truck, dock in pairs)
    budget = vehicles * (span_s + cycles[-1] + saving)
    fleet = bisect.bisect_right(list(itertools.accumulate(cycles)), budget)
    truck_cap = sum(
        _per_station(count, span_s, drop_s + legs.turn_round_s(truck))
        for truck, count in Counter(m.truck for m in missions).items()
    )
    lead = max(legs.seconds(m.loading_station, m.truck) for m in missions) + drop_s
    loading_cap = sum(
        _per_station(count, span_s + lead, max(respawn_s, lift_s + legs.turn_round_s(station)))
        for station, count in Counter(m.loading_station for m in missions).items()
    )
    ordered = max(0, len(missions) - delivered_before)
    return ThroughputBound(span_s, fleet, truck_cap, loading_cap, ordered)


def _cycles(
    mission: Mission,
    docks: Sequence[str],
    trucks: Sequence[str],
    legs: LegTimes,
    lift_s: float,
    drop_s: float,
) -> tuple[float, float]:
    """Least busy time of one mission started at a truck (just arrived there), and at a dock
    (standing in it facing out) or a truck: to the loading station, the lift, on to the
    truck, the drop."""
    station = mission.loading_station
    own = lift_s + legs.seconds(station, mission.truck) + drop_s
    from_truck = min(legs.seconds(t, station) for t in trucks) + own
    from_dock = min(legs.seconds(d, station, legs.warehouse.station_pose(d)[2]) for d in docks)
    return from_truck, min(from_truck, from_dock + own)


def _per_station(ordered: int, span_s: float, gap_s: float) -> int:
    """Most of `ordered` events at one station, one after another at least `gap_s` apart,
    inside `span_s`."""
    return min(ordered, math.floor(span_s / gap_s) + 1) if gap_s > 0 else ordered
