"""Safety policies: may this vehicle make its next move, may it take this route?

Every policy first checks the physical rules (front of its lane, room on the next lane, nobody
coming the other way, station free). Then:
- `mutex` stops there: mutual exclusion only, what openTCS's default scheduler does. It can
  deadlock; it exists so the checkers and tests can show that avoidance matters.
- `bankers` also requires the resulting state to be Banker's-safe (vehicles can finish one by
  one).
- `modified_bankers` (the paper's, after Kalinovcic et al. 2011) also admits a state from which
  one vehicle, advancing alone along its route, reaches a Banker's-safe state: the mover first,
  then any other vehicle. Either way the admitted state has a witness schedule that finishes
  every route, so it is truly safe (sound by construction; the exhaustive oracle checks it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

from server.core.scheduling import bankers
from server.core.scheduling.fleet_state import AtStation, FleetState


@dataclass(frozen=True)
class Verdict:
    allowed: bool
    reason: str


GRANTED = Verdict(True, "granted")


class SafetyPolicy(Protocol):
    name: str

    def admits_move(self, state: FleetState, vehicle: str) -> Verdict:
        """May `vehicle` make the next move of its path from `state`?"""
        ...

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        """May the fleet be in `state`, where `vehicle` just took a new route?"""
        ...


def physical_verdict(state: FleetState, vehicle: str) -> Verdict:
    """Why the move is physically impossible now, or GRANTED (the rule is
    `FleetState.step_is_possible`; this only explains a refusal)."""
    if state.step_is_possible(vehicle):
        return GRANTED
    target = state.next_step(vehicle)
    if target is None:
        return Verdict(False, "route ends here")
    if not state.is_front(vehicle):
        return Verdict(False, "queued behind another vehicle")
    if isinstance(target, AtStation):
        return Verdict(
            False, f"station {target.node} occupied by {state.station_occupant(target.node)}"
        )
    others = [v for v in state.queues.get(target.lane, ()) if v != vehicle]
    return Verdict(False, f"lane {target.lane} taken by {', '.join(others)}")


def _unsafe(stuck: list[str]) -> Verdict:
    return Verdict(False, f"unsafe: {', '.join(stuck)} could not finish")


class Mutex:
    name = "mutex"

    def admits_move(self, state: FleetState, vehicle: str) -> Verdict:
        return physical_verdict(state, vehicle)

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        return GRANTED


@dataclass
class _Known:
    """A state's waits-for relation and whether it has no cycle (None: not known yet; a policy
    that finds out records it)."""

    state: FleetState
    relation: dict[str, set[str]]
    acyclic: bool | None


class _AvoidsDeadlock:
    """A move is admitted when it is physically possible and leads to an admitted state.

    The supervisor (and the LoRR shell) asks about several vehicles' moves from one state in a
    row, and each new state it keeps is made from the last by moving or rerouting one vehicle.
    So the relations of the last few states asked about are kept, and that of a state a few
    changes away from one of them is derived (`bankers.waits_for_after_move`): the same
    relation, computed only where each change touched it. A change alters only edges at the
    vehicle that changed, so when the kept relation had no cycle, the derived one has one only
    through that vehicle (`bankers.on_a_cycle`): the common "safe, granted" answer costs no
    pass over the whole relation.
    """

    KEPT = 4  # states whose relation is kept (the current one and route candidates)
    CHAIN = 4  # changes a state may be away from a kept one to be derived from it

    def __init__(self) -> None:
        self._kept: list[_Known] = []

    def admits_move(self, state: FleetState, vehicle: str) -> Verdict:
        verdict = physical_verdict(state, vehicle)
        if not verdict.allowed:
            return verdict
        known = self._known(state)
        after = state.advanced(vehicle)
        return self._admits(after, vehicle, _derive(known, after, vehicle))

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        return self._admits(state, vehicle, self._known(state))

    def _known(self, state: FleetState) -> _Known:
        """The relation of `state`: kept, derived from a kept state's, or computed anew."""
        changes: list[tuple[FleetState, str]] = []
        current, found = state, self._find(state)
        while found is None and len(changes) < self.CHAIN:
            origin = current.origin()
            if origin is None:
                break
            changes.append((current, origin[1]))
            current = origin[0]
            found = self._find(current)
        if found is None:
            known = _Known(state, bankers.waits_for(state), None)
        else:
            known = found
            for child, vehicle in reversed(changes):
                known = _derive(known, child, vehicle)
        self._kept = [known, *(k for k in self._kept if k.state is not state)][: self.KEPT]
        return known

    def _find(self, state: FleetState) -> _Known | None:
        return next((k for k in self._kept if k.state is state), None)

    def _admits(self, state: FleetState, vehicle: str, known: _Known) -> Verdict:
        raise NotImplementedError


def _derive(known: _Known, after: FleetState, vehicle: str) -> _Known:
    """The relation of `after`, made from `known.state` by changing only `vehicle`."""
    relation = bankers.waits_for_after_move(known.state, known.relation, after, vehicle)
    acyclic = None
    if known.acyclic:
        acyclic = vehicle not in relation or not bankers.on_a_cycle(relation, vehicle)
    return _Known(after, relation, acyclic)


class Bankers(_AvoidsDeadlock):
    name = "bankers"

    def _admits(self, state: FleetState, vehicle: str, known: _Known) -> Verdict:
        if known.acyclic:
            return GRANTED
        stuck = bankers.order_of(known.relation)[1]
        known.acyclic = not stuck
        return _unsafe(stuck) if stuck else GRANTED


def reaches_safe_state_alone(
    state: FleetState, vehicle: str, relation: Mapping[str, set[str]]
) -> bool:
    """Can `vehicle`, moving alone along its route, reach a Banker's-safe state?

    A state is unsafe exactly when the waits-for relation has a cycle. While only `vehicle`
    moves, the edges among the others stay as they are, so: if they already form a cycle,
    moving cannot help; otherwise a cycle must run through `vehicle`, i.e. from someone it
    waits for, along the others' fixed edges, to someone waiting for it. The others'
    reachability is computed once, as bit sets; each step then costs a few integer operations.
    """
    others = {w: b - {vehicle} for w, b in relation.items() if w != vehicle}
    bit = {w: 1 << i for i, w in enumerate(sorted(others))}
    downstream = bankers.reach_bits(others, bit)
    if downstream is None:  # the others' fixed edges already close a cycle
        return False
    while state.step_is_possible(vehicle):
        state = state.advanced(vehicle)
        waiting_for_it = 0
        for w in others:
            if bankers.stands_in_way(state, vehicle, w):
                waiting_for_it |= bit[w]
        reached = 0
        for blocker in bankers.in_the_way(state, vehicle):
            reached |= downstream[blocker]
        if not reached & waiting_for_it:
            return True
    return False


class ModifiedBankers(_AvoidsDeadlock):
    name = "modified_bankers"

    def _admits(self, state: FleetState, vehicle: str, known: _Known) -> Verdict:
        if known.acyclic:
            return GRANTED
        relation = known.relation
        groups = bankers.cycles(relation)
        known.acyclic = not groups
        if not groups:
            return GRANTED
        # Only a vehicle on every cycle can break them all by moving (the others' edges stay),
        # so with two separate groups of cycles nobody can, and otherwise only their members.
        if len(groups) == 1:
            (group,) = groups
            candidates = [vehicle] if vehicle in group else []
            candidates += sorted(v for v in group if v != vehicle)
            for mover in candidates:
                if reaches_safe_state_alone(state, mover, relation):
                    return Verdict(True, f"granted: safe once {mover} advances")
        return _unsafe(bankers.order_of(relation)[1])


POLICIES: dict[str, type[Mutex] | type[Bankers] | type[ModifiedBankers]] = {
    "modified_bankers": ModifiedBankers,
    "bankers": Bankers,
    "mutex": Mutex,
}
POLICY_NAMES = tuple(POLICIES)


def make_policy(name: str) -> SafetyPolicy:
    try:
        return POLICIES[name]()
    except KeyError:
        raise ValueError(
            f"unknown policy {name!r}; choose one of {', '.join(POLICY_NAMES)}"
        ) from None
