"""A makespan lower bound, so a run's time can be judged against what no schedule could beat.

Two relaxations, each ignoring acceleration, turns and other vehicles:
- work: every pallet needs lift + travel loading->truck at top speed + drop, shared by the
  fleet at best evenly;
- chain: a truck's stop groups run one after another, each needs at least its quickest
  pallet's lift and trip, then one drop per pallet at the truck, one at a time.
"""

from __future__ import annotations

from collections.abc import Callable

from warehouse.orders.missions import Mission

Distance = Callable[[str, str], float]


def makespan_lower_bound(
    groups_by_order: list[tuple[tuple[Mission, ...], ...]],
    docks: list[str],
    distance: Distance,
    speed_m_s: float,
    lift_s: float,
    drop_s: float,
) -> float:
    missions = [m for groups in groups_by_order for g in groups for m in g]
    if not missions or not docks:
        return 0.0

    def carry(m: Mission) -> float:
        return lift_s + distance(m.loading_station, m.truck) / speed_m_s

    work = sum(carry(m) + drop_s for m in missions) / len(docks)
    chains = []
    for groups in groups_by_order:
        groups = tuple(g for g in groups if g)
        if not groups:
            continue
        first_reach = min(distance(d, m.loading_station) for d in docks for m in groups[0])
        chains.append(
            first_reach / speed_m_s
            + sum(min(carry(m) for m in g) + len(g) * drop_s for g in groups)
        )
    return max([work, *chains])
