"""The waits-for relation of a fleet state, kept up to date as the fleet changes.

`bankers.in_the_way` says who must finish before a vehicle can drive its route alone. A change
to one vehicle (a move, a new route, parking) alters only the edges at that vehicle: everybody
else's route and place in their queue stay, so for them only whether the changed vehicle is in
their way can differ. `WaitsFor.after` therefore redoes just that vehicle's edges: who it waits
for (its own route, computed anew) and who waits for it (looked up in an index of who claims
each lane and station, not by asking every vehicle). The cycles follow the same way: those not
through the changed vehicle are the old ones (a group it was in may split), and a cycle
through it is found from it alone. So a question costs about the size of the part of the
relation the change reaches, not the whole fleet's routes, and the answer equals a
computation from scratch (`WaitsFor.of`; a property test holds the two together).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from server.core.scheduling import bankers
from server.core.scheduling.fleet_state import FleetState, OnLane

Index = Mapping[str, frozenset[str]]


@dataclass(frozen=True)
class WaitsFor:
    """The relation of `state` and what keeps it cheap to update. Values never change: a
    derived relation shares the sets it did not alter with the one it came from."""

    state: FleetState
    edges: Index  # vehicle -> who must finish before it can
    waiters: Index  # vehicle -> who waits for it (the reverse of `edges`)
    lane_users: Index  # lane -> vehicles whose remaining route drives it
    station_users: Index  # station -> vehicles whose remaining route enters it
    groups: frozenset[frozenset[str]]  # strongly connected groups of more than one vehicle
    # vehicle -> does its group still hold a cycle without it; shared by relations whose
    # groups and the edges inside them are the same
    _cyclic_without: dict[str, bool] = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def of(cls, state: FleetState) -> WaitsFor:
        """The relation computed whole."""
        edges = {v: frozenset(bankers.in_the_way(state, v)) for v in state.positions}
        waiters: dict[str, set[str]] = {v: set() for v in edges}
        for vehicle, blockers in edges.items():
            for blocker in blockers:
                waiters[blocker].add(vehicle)
        lane_users: dict[str, set[str]] = {}
        station_users: dict[str, set[str]] = {}
        for vehicle, path in state.paths.items():
            lanes, stations = state.warehouse.path_resources(path)
            for lane in lanes:
                lane_users.setdefault(lane, set()).add(vehicle)
            for station in stations:
                station_users.setdefault(station, set()).add(vehicle)
        return cls(
            state,
            edges,
            _frozen(waiters),
            _frozen(lane_users),
            _frozen(station_users),
            frozenset(frozenset(g) for g in bankers.cycles(edges)),
        )

    @property
    def acyclic(self) -> bool:
        return not self.groups

    def after(self, state: FleetState, vehicle: str) -> WaitsFor:
        """The relation of `state`, made from `self.state` by changing only `vehicle`."""
        warehouse = state.warehouse
        old_path, new_path = self.state.paths.get(vehicle), state.paths.get(vehicle)
        old_lanes, old_stations = warehouse.path_resources(old_path) if old_path else _NONE
        new_lanes, new_stations = warehouse.path_resources(new_path) if new_path else _NONE
        lane_users = _claims(self.lane_users, vehicle, old_lanes, new_lanes)
        station_users = _claims(self.station_users, vehicle, old_stations, new_stations)
        edges, waiters = dict(self.edges), dict(self.waiters)
        old_out = self.edges.get(vehicle, frozenset())
        old_in = self.waiters.get(vehicle, frozenset())
        present = vehicle in state.positions
        if present:
            new_out = frozenset(bankers.in_the_way(state, vehicle))
            new_in = _in_way_of(state, vehicle, lane_users, station_users)
            edges[vehicle], waiters[vehicle] = new_out, new_in
        else:
            new_out = new_in = frozenset()
            del edges[vehicle], waiters[vehicle]
        _toggle(edges, old_in - new_in, new_in - old_in, vehicle)
        _toggle(waiters, old_out - new_out, new_out - old_out, vehicle)
        groups = _groups_after(self.groups, edges, waiters, vehicle, present)
        # the edges inside the groups are those of a vehicle in none of them: still the same
        same_inside = groups == self.groups and not any(vehicle in g for g in groups)
        memo = self._cyclic_without if same_inside else {}
        return WaitsFor(state, edges, waiters, lane_users, station_users, groups, memo)

    def cyclic_without(self, vehicle: str, group: frozenset[str]) -> bool:
        """Does `group`, the cycle group `vehicle` is in, still hold a cycle without it?"""
        known = self._cyclic_without.get(vehicle)
        if known is None:
            known = self._cyclic_without[vehicle] = _has_cycle(self.edges, group - {vehicle})
        return known

    def stuck(self) -> list[str]:
        """The vehicles that cannot finish in any one-by-one order (`bankers.order_of`'s
        second list): those on a cycle and everybody waiting for them, directly or not."""
        seen: set[str] = set().union(*self.groups)
        return sorted(_closure(self.waiters, seen, seen))

    def in_way_of(self, state: FleetState, vehicle: str) -> frozenset[str]:
        """Who `vehicle` is in the way of in `state`, which differs from `self.state` at most
        in `vehicle`'s place and route."""
        return _in_way_of(state, vehicle, self.lane_users, self.station_users)


_NONE: tuple[frozenset[str], frozenset[str]] = (frozenset(), frozenset())


def _frozen(index: Mapping[str, set[str]]) -> dict[str, frozenset[str]]:
    return {key: frozenset(values) for key, values in index.items()}


def _claims(index: Index, vehicle: str, old: frozenset[str], new: frozenset[str]) -> Index:
    """`index` with `vehicle` claiming `new` instead of `old` (a resource nobody claims has
    no entry)."""
    if old == new:
        return index
    changed = dict(index)
    for key in old - new:
        rest = changed[key] - {vehicle}
        if rest:
            changed[key] = rest
        else:
            del changed[key]
    for key in new - old:
        changed[key] = changed.get(key, frozenset()) | {vehicle}
    return changed


def _toggle(
    index: dict[str, frozenset[str]], lose: Iterable[str], gain: Iterable[str], vehicle: str
) -> None:
    for key in lose:
        index[key] = index[key] - {vehicle}
    for key in gain:
        index[key] = index[key] | {vehicle}


def _in_way_of(
    state: FleetState, vehicle: str, lane_users: Index, station_users: Index
) -> frozenset[str]:
    """Who `vehicle`, where it stands now, is in the way of: everybody whose route enters its
    lane or station, and whoever is queued behind it."""
    position = state.positions[vehicle]
    if isinstance(position, OnLane):
        queue = state.queues[position.lane]
        behind = queue[queue.index(vehicle) + 1 :]
        found = lane_users.get(position.lane, frozenset()).union(behind)
    else:
        found = station_users.get(position.node, frozenset())
    return found - {vehicle}


def _closure(
    relation: Index, start: Iterable[str], seen: set[str], within: set[str] | None = None
) -> set[str]:
    """`seen` grown by everything reachable from `start` along `relation` (through vehicles
    in `within` only, if given)."""
    stack = list(start)
    while stack:
        for nxt in relation[stack.pop()]:
            if nxt not in seen and (within is None or nxt in within):
                seen.add(nxt)
                stack.append(nxt)
    return seen


def _has_cycle(edges: Index, within: frozenset[str]) -> bool:
    """Do the edges among the vehicles `within` close a cycle? (Depth first, stopping at the
    first edge back to a vehicle still being explored.)"""
    done: set[str] = set()
    for root in within:
        if root in done:
            continue
        open_, stack = {root}, [(root, iter(edges[root] & within))]
        while stack:
            node, successors = stack[-1]
            nxt = next(successors, None)
            if nxt is None:
                stack.pop()
                open_.discard(node)
                done.add(node)
            elif nxt in open_:
                return True
            elif nxt not in done:
                open_.add(nxt)
                stack.append((nxt, iter(edges[nxt] & within)))
    return False


def _groups_after(
    groups: frozenset[frozenset[str]],
    edges: Index,
    waiters: Index,
    vehicle: str,
    present: bool,
) -> frozenset[frozenset[str]]:
    """The cycle groups once only `vehicle`'s edges changed. Without it the relation is the
    old one without it: groups it was not in stay, one it was in may split. A group through
    it is everybody it reaches who also reaches it, and takes in the groups it meets."""
    kept: set[frozenset[str]] = set()
    for group in groups:
        if vehicle not in group:
            kept.add(group)
            continue
        rest = group - {vehicle}
        kept.update(frozenset(g) for g in bankers.cycles({w: edges[w] & rest for w in rest}))
    if not present:
        return frozenset(kept)
    ahead = _closure(edges, edges[vehicle], set(edges[vehicle]))
    if vehicle not in ahead:
        return frozenset(kept)
    through = frozenset(_closure(waiters, [vehicle], {vehicle}, ahead))
    return frozenset({g for g in kept if not g & through} | {through})
