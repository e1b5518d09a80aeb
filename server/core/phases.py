"""A vehicle's phase in the supervisor, and the only changes of phase there are.

Every change of phase goes through `check_transition`, so a transition the table below does
not name is a bug that shows up at once (h11's `_state.py` keeps its state machine the same
way). The run log and the run record use the phase values as state names: add members, never
rename one.
"""

from __future__ import annotations

from enum import StrEnum


class Phase(StrEnum):
    PARKED = "parked"  # in its dock, no mission
    TO_PICKUP = "to_pickup"
    LOADING = "loading"  # at the loading station: waiting for a pallet or lifting
    TO_DROP = "to_drop"
    UNLOADING = "unloading"
    HOMING = "homing"  # no mission, on its way to the dock
    # carrying a later stop group's pallet whose drop must wait for the earlier groups: it
    # lingers at the loading station while nobody needs it, else waits in its own dock
    WAITING_TO_DROP = "waiting_to_drop"


TRANSITIONS: dict[Phase, frozenset[Phase]] = {
    # a mission assigned; found out on the floor, or with a pallet on board, when it registers
    Phase.PARKED: frozenset({Phase.TO_PICKUP, Phase.HOMING, Phase.TO_DROP, Phase.WAITING_TO_DROP}),
    # at the loading station; mission handed over (lost) or replaced by a better one
    Phase.TO_PICKUP: frozenset({Phase.LOADING, Phase.HOMING, Phase.TO_PICKUP}),
    # lifted: off to the truck, or to wait for the earlier groups; handed over before lifting
    Phase.LOADING: frozenset({Phase.TO_DROP, Phase.WAITING_TO_DROP, Phase.HOMING}),
    # the earlier groups are delivered: off to the truck; the pallet vanished while lost
    Phase.WAITING_TO_DROP: frozenset({Phase.TO_DROP, Phase.HOMING}),
    # at the truck; the pallet vanished while lost
    Phase.TO_DROP: frozenset({Phase.UNLOADING, Phase.HOMING}),
    Phase.UNLOADING: frozenset({Phase.HOMING}),
    # in the dock; a new mission on the way home; a restored vehicle's mission or pallet
    Phase.HOMING: frozenset({Phase.PARKED, Phase.TO_PICKUP, Phase.TO_DROP, Phase.WAITING_TO_DROP}),
}
"""Phase -> the phases a vehicle may go to from it."""


def check_transition(vehicle: str, current: Phase, new: Phase) -> Phase:
    """`new` if the table allows `current` -> `new`; ValueError naming the vehicle otherwise."""
    if new not in TRANSITIONS[current]:
        raise ValueError(f"{vehicle} cannot go from phase {current} to {new}")
    return new
