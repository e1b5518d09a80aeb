"""Banker's algorithm for lane graphs: a state is safe if the vehicles can finish one by one.

"Finish" means drive the whole remaining route to the own dock while every other vehicle that
has not finished yet stands still. A vehicle that stands still is in the way of anybody whose
remaining route enters its lane or station, or who is queued behind it. So vehicle v can finish
once everybody in its way has finished, and the state is safe exactly when the "is in the way
of" relation has no cycle. Computing it once per vehicle makes the test O(total path length)
instead of the O(n^2) rounds of the textbook version.
"""

from __future__ import annotations

from collections.abc import Mapping
from collections.abc import Set as AbstractSet

from server.core.scheduling.fleet_state import FleetState, OnLane


def in_the_way(state: FleetState, vehicle: str) -> set[str]:
    """The vehicles that must finish before `vehicle` can drive its route alone."""
    blockers: set[str] = set()
    position = state.positions[vehicle]
    if isinstance(position, OnLane):
        queue = state.queues[position.lane]
        blockers.update(queue[: queue.index(vehicle)])
    lanes, stations = state.warehouse.path_resources(state.paths[vehicle])
    for lane_id in lanes & state.queues.keys():
        blockers.update(state.queues[lane_id])
    occupants = state.station_occupants
    for station in stations & occupants.keys():
        blockers.add(occupants[station])
    blockers.discard(vehicle)
    return blockers


def waits_for(state: FleetState) -> dict[str, set[str]]:
    """The "is in the way of" relation, as vehicle -> who must finish before it can."""
    return {v: in_the_way(state, v) for v in state.vehicles}


def cycles(relation: Mapping[str, AbstractSet[str]]) -> list[set[str]]:
    """The strongly connected groups of more than one vehicle (every cycle lies in one):
    Tarjan's algorithm, iterative, O(vehicles + edges)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[set[str]] = []
    for root in sorted(relation):
        if root in index:
            continue
        work = [(root, iter(sorted(relation[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, successors = work[-1]
            advanced = False
            for nxt in successors:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(relation[nxt]))))
                    advanced = True
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            if advanced:
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                group = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    group.add(member)
                    if member == node:
                        break
                if len(group) > 1:
                    found.append(group)
    return found


def order_of(relation: Mapping[str, AbstractSet[str]]) -> tuple[list[str], list[str]]:
    """(vehicles in an order they can finish one by one, vehicles that never can)."""
    blocking: dict[str, list[str]] = {v: [] for v in relation}
    pending = {v: len(blockers) for v, blockers in relation.items()}
    for v, blockers in relation.items():
        for b in blockers:
            blocking[b].append(v)
    ready = sorted(v for v, n in pending.items() if n == 0)
    order: list[str] = []
    while ready:
        v = ready.pop()
        order.append(v)
        for w in blocking[v]:
            pending[w] -= 1
            if pending[w] == 0:
                ready.append(w)
    done = set(order)
    return order, sorted(v for v in relation if v not in done)


def _finish(state: FleetState) -> tuple[list[str], list[str]]:
    return order_of(waits_for(state))


def finishing_order(state: FleetState) -> list[str] | None:
    """An order in which the vehicles can finish one by one, or None if there is none."""
    order, stuck = _finish(state)
    return None if stuck else order


def is_safe(state: FleetState) -> bool:
    return not _finish(state)[1]


def blocked_vehicles(state: FleetState) -> list[str]:
    """Vehicles that cannot finish in any one-by-one order (empty when the state is safe)."""
    return _finish(state)[1]
