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
from server.core.scheduling.waits_for import WaitsFor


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


class _AvoidsDeadlock:
    """A move is admitted when it is physically possible and leads to an admitted state.

    The supervisor (and the LoRR shell) asks about several vehicles' moves from one state in a
    row, and each new state it keeps is made from the last by moving or rerouting one vehicle.
    So the waits-for relations of the last few states asked about are kept, and that of a state
    a few changes away from one of them is derived (`WaitsFor.after`): the same relation and
    cycles, computed only where each change touched them.
    """

    KEPT = 4  # states whose relation is kept (the current one and route candidates)
    CHAIN = 4  # changes a state may be away from a kept one to be derived from it

    def __init__(self) -> None:
        self._kept: list[WaitsFor] = []

    def admits_move(self, state: FleetState, vehicle: str) -> Verdict:
        verdict = physical_verdict(state, vehicle)
        if not verdict.allowed:
            return verdict
        after = state.advanced(vehicle)
        return self._admits(self._known(state).after(after, vehicle), vehicle)

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        return self._admits(self._known(state), vehicle)

    def _known(self, state: FleetState) -> WaitsFor:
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
            known = WaitsFor.of(state)
        else:
            known = found
            for child, vehicle in reversed(changes):
                known = known.after(child, vehicle)
        self._kept = [known, *(k for k in self._kept if k.state is not state)][: self.KEPT]
        return known

    def _find(self, state: FleetState) -> WaitsFor | None:
        return next((k for k in self._kept if k.state is state), None)

    def _admits(self, relation: WaitsFor, vehicle: str) -> Verdict:
        raise NotImplementedError


class Bankers(_AvoidsDeadlock):
    name = "bankers"

    def _admits(self, relation: WaitsFor, vehicle: str) -> Verdict:
        return GRANTED if relation.acyclic else _unsafe(relation.stuck())


def reaches_safe_state_alone(relation: WaitsFor, vehicle: str, group: frozenset[str]) -> bool:
    """Can `vehicle`, on the cycle `group` of `relation`, reach a Banker's-safe state moving
    alone along its route?

    A state is unsafe exactly when the waits-for relation has a cycle. While only `vehicle`
    moves, the edges among the others stay as they are, so: if they already form a cycle
    (one would lie in `group`, the only place any cycle is), moving cannot help; otherwise a
    cycle must run through `vehicle`, i.e. from someone it waits for, along the others' fixed
    edges, to someone waiting for it. Who the others reach is worked out once per vehicle
    reached, as bit sets; each step then costs a few integer operations.
    """
    if relation.cyclic_without(vehicle, group):
        return False
    reach = _Reach(relation.edges, vehicle)
    state = relation.state
    while state.step_is_possible(vehicle):
        after = state.advanced(vehicle)
        reached = 0
        for blocker in bankers.in_the_way(after, vehicle):
            reached |= reach.of(blocker)
        waiting = 0  # a vehicle not reached has no bit yet, and none is needed
        for w in relation.in_way_of(after, vehicle):
            waiting |= reach.bit.get(w, 0)
        if not reached & waiting:
            return True
        # only now let the state before go: `after` worked out its station occupants from it
        # (`FleetState.origin` is weak), not from every position
        state = after
    return False


class _Reach:
    """Each vehicle's bit set of itself and everybody it waits for, directly or through
    others, along `edges` without `mover` (which must have no cycle), worked out on demand."""

    def __init__(self, edges: Mapping[str, frozenset[str]], mover: str) -> None:
        self.edges, self.mover = edges, mover
        self.bit: dict[str, int] = {}
        self._bits: dict[str, int] = {}

    def of(self, vehicle: str) -> int:
        stack = [vehicle]
        while stack:
            top = stack[-1]
            if top in self._bits:
                stack.pop()
                continue
            pending = [w for w in self.edges[top] if w != self.mover and w not in self._bits]
            if pending:
                stack.extend(pending)
                continue
            bits = self.bit.setdefault(top, 1 << len(self.bit))
            for w in self.edges[top]:
                if w != self.mover:
                    bits |= self._bits[w]
            self._bits[top] = bits
            stack.pop()
        return self._bits[vehicle]


class ModifiedBankers(_AvoidsDeadlock):
    name = "modified_bankers"

    def _admits(self, relation: WaitsFor, vehicle: str) -> Verdict:
        if relation.acyclic:
            return GRANTED
        # Only a vehicle on every cycle can break them all by moving (the others' edges stay),
        # so with two separate groups of cycles nobody can, and otherwise only their members.
        if len(relation.groups) == 1:
            (group,) = relation.groups
            candidates = [vehicle] if vehicle in group else []
            candidates += sorted(v for v in group if v != vehicle)
            for mover in candidates:
                if reaches_safe_state_alone(relation, mover, group):
                    return Verdict(True, f"granted: safe once {mover} advances")
        return _unsafe(relation.stuck())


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
