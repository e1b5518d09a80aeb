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


class _AvoidsDeadlock:
    """A move is admitted when it is physically possible and leads to an admitted state."""

    def admits_move(self, state: FleetState, vehicle: str) -> Verdict:
        verdict = physical_verdict(state, vehicle)
        if not verdict.allowed:
            return verdict
        return self.admits_state(state.advanced(vehicle), vehicle)

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        raise NotImplementedError


class Bankers(_AvoidsDeadlock):
    name = "bankers"

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        stuck = bankers.blocked_vehicles(state)
        return _unsafe(stuck) if stuck else GRANTED


def reaches_safe_state_alone(
    state: FleetState, vehicle: str, relation: Mapping[str, set[str]]
) -> bool:
    """Can `vehicle`, moving alone along its route, reach a Banker's-safe state?

    A state is unsafe exactly when the waits-for relation has a cycle. While only `vehicle`
    moves, the edges among the others stay as they are, so: if they already form a cycle,
    moving cannot help; otherwise a cycle must run through `vehicle`, i.e. from someone it
    waits for, along the others' fixed edges, to someone waiting for it. The others'
    reachability is computed once; each step then costs a few set operations.
    """
    others = {w: b - {vehicle} for w, b in relation.items() if w != vehicle}
    if bankers.order_of(others)[1]:
        return False
    downstream = bankers.reachability(others)
    while state.step_is_possible(vehicle):
        state = state.advanced(vehicle)
        waiting_for_it = {w for w in others if bankers.stands_in_way(state, vehicle, w)}
        reached: set[str] = set()
        for blocker in bankers.in_the_way(state, vehicle):
            reached |= downstream[blocker]
        if not reached & waiting_for_it:
            return True
    return False


class ModifiedBankers(_AvoidsDeadlock):
    name = "modified_bankers"

    def admits_state(self, state: FleetState, vehicle: str) -> Verdict:
        relation = bankers.waits_for(state)
        blocked = bankers.order_of(relation)[1]
        if not blocked:
            return GRANTED
        # Only a vehicle on a cycle of the waits-for relation can break it by moving, and every
        # such vehicle is blocked: advancing any other changes no edge between blocked ones.
        candidates = [vehicle] if vehicle in blocked else []
        candidates += [v for v in blocked if v != vehicle]
        for mover in candidates:
            if reaches_safe_state_alone(state, mover, relation):
                return Verdict(True, f"granted: safe once {mover} advances")
        return _unsafe(blocked)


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
