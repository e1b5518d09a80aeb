"""Lower bounds on a run's makespan and distance, so a result can be judged against what no
schedule could beat.

Both are relaxations of the real problem, never a simulated schedule: every quantity used is
a least value that any run must pay, and every choice is the best one over a superset of the
schedules WAREHOUSim can produce.

Makespan (time to the last delivery, orders at time 0), the larger of:
- work: a vehicle's busy time up to its last drop is at least the sum, over its missions, of
  the least empty leg from where it was (its dock, or the truck of its previous mission) to
  the loading station, the lift, the least loaded leg to the truck and the drop
  (`LegTimes`: WAREHOUSim's speed profile and spot turns, other vehicles ignored). Letting
  every mission pick its predecessor (a dock, or another mission) freely, each used at most
  once, is an assignment problem whose optimum W is at most the fleet's real busy time, which
  is at most vehicles x makespan. So makespan >= W / vehicles.
- chain: the mission book releases a truck's stop group only when the one before is delivered
  (server/core/missions.py, the paper's strict policy), and a truck holds one vehicle at a
  time, so its drops are one after another, each vehicle turning round before the next can
  come in. The first group's first drop needs a vehicle from a dock; each later group's first
  drop at least a lift and a loaded leg after the previous group's last drop. Pipelined
  (`pipeline_depth` > 0), a later group's pallet may already be on board and waiting, so only
  the turn round and the drop separate it from the previous group's last drop.
- the single most distant mission: some vehicle has to carry it, from a dock at best.

Distance (all driving, vehicles back at their docks at the end): each vehicle drives dock ->
missions -> its dock over shortest paths at best. Letting every mission pick its predecessor
and successor freely among docks and missions (an assignment over shortest distances: cycles
among missions and docks swapped between vehicles are allowed) only lowers that, so the
optimum is a lower bound on the distance driven.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from warehouse.orders.missions import Mission
from warehousim.leg_times import LegTimes

Distance = Callable[[str, str], float]
Groups = tuple[tuple[Mission, ...], ...]


@dataclass(frozen=True)
class MakespanBound:
    """The makespan bound (seconds) and the relaxations it is the largest of."""

    work_s: float
    chain_s: float
    longest_mission_s: float

    @property
    def seconds(self) -> float:
        return max(self.work_s, self.chain_s, self.longest_mission_s)


def makespan_bound(
    orders: Sequence[Groups],
    docks: Sequence[str],
    legs: LegTimes,
    lift_s: float,
    drop_s: float,
    pipelined: bool = False,
) -> MakespanBound:
    """Interference-free lower bound on the time to the last delivery of `orders`; `pipelined`
    when later stop groups may be fetched before the earlier ones are delivered."""
    missions = [m for groups in orders for g in groups for m in g]
    if not missions or not docks:
        return MakespanBound(0.0, 0.0, 0.0)

    def own(m: Mission) -> float:
        """Lift, loaded leg and drop: what mission `m` costs wherever it starts."""
        return lift_s + legs.seconds(m.loading_station, m.truck) + drop_s

    def from_dock(d: str, m: Mission) -> float:
        return legs.seconds(d, m.loading_station, _dock_heading(legs, d))

    def first(m: Mission) -> float:
        """Its least completion time when it is some vehicle's first mission."""
        return min(from_dock(d, m) for d in docks) + own(m)

    empty = np.array(
        [[from_dock(d, m) for m in missions] for d in docks]
        + [[legs.seconds(p.truck, m.loading_station) for m in missions] for p in missions]
    )
    np.fill_diagonal(empty[len(docks) :], math.inf)
    work = (_least_assignment(empty) + sum(own(m) for m in missions)) / len(docks)
    chains = [_chain(groups, legs, own, first, drop_s, pipelined) for groups in orders]
    return MakespanBound(work, max(chains, default=0.0), max(first(m) for m in missions))


def _chain(
    groups: Groups,
    legs: LegTimes,
    own: Callable[[Mission], float],
    first: Callable[[Mission], float],
    drop_s: float,
    pipelined: bool,
) -> float:
    """Least time to a truck's last drop with its groups dropped one after another."""
    groups = tuple(g for g in groups if g)
    if not groups:
        return 0.0
    truck = groups[0][0].truck
    turn = legs.turn_round_s(truck)
    done = min(first(m) for m in groups[0]) + (len(groups[0]) - 1) * (turn + drop_s)
    for group in groups[1:]:
        start = turn + drop_s if pipelined else min(own(m) for m in group)
        done += start + (len(group) - 1) * (turn + drop_s)
    return done


def distance_bound(orders: Sequence[Groups], docks: Sequence[str], distance: Distance) -> float:
    """Lower bound on the metres driven to carry out `orders` and park again."""
    missions = [m for groups in orders for g in groups for m in g]
    if not missions:
        return 0.0
    ends = [*docks, *(m.truck for m in missions)]  # where a vehicle stands before a step
    starts = [*docks, *(m.loading_station for m in missions)]  # where the step takes it
    costs = np.array([[distance(a, b) for b in starts] for a in ends], dtype=np.float64)
    n = len(docks)
    costs[:n, :n] = math.inf
    np.fill_diagonal(costs[:n, :n], 0.0)  # a vehicle that does nothing stays at home
    np.fill_diagonal(costs[n:, n:], math.inf)  # a mission cannot follow itself
    loaded = sum(distance(m.loading_station, m.truck) for m in missions)
    return _least_assignment(costs) + loaded


def _least_assignment(costs: np.ndarray) -> float:
    """Least total of a full assignment of every column (rows at most once each)."""
    finite = np.isfinite(costs)
    big = (float(costs[finite].max()) + 1.0) * (costs.shape[1] + 1) if finite.any() else 1.0
    rows, cols = linear_sum_assignment(np.where(finite, costs, big))
    total = float(costs[rows, cols].sum())
    return total if math.isfinite(total) else math.inf


def _dock_heading(legs: LegTimes, dock: str) -> float:
    """Vehicles start in their docks facing out (`Warehouse.station_pose`)."""
    return legs.warehouse.station_pose(dock)[2]
