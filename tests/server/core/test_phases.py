"""The vehicle phase table: every phase has its exits, and a change the table lacks is refused."""

from __future__ import annotations

import pytest

from server.core.phases import TRANSITIONS, Phase, check_transition
from server.core.supervisor import VehicleRecord


def test_every_phase_has_a_row_and_every_phase_is_reachable() -> None:
    assert set(TRANSITIONS) == set(Phase)
    reachable = {Phase.PARKED}
    frontier = [Phase.PARKED]
    while frontier:
        for following in TRANSITIONS[frontier.pop()]:
            if following not in reachable:
                reachable.add(following)
                frontier.append(following)
    assert reachable == set(Phase)


def test_the_run_log_names_of_the_phases_stay() -> None:
    names = {p.name: p.value for p in Phase}
    assert (
        names.items()
        >= {
            "PARKED": "parked",
            "TO_PICKUP": "to_pickup",
            "LOADING": "loading",
            "TO_DROP": "to_drop",
            "UNLOADING": "unloading",
            "HOMING": "homing",
        }.items()
    )


def test_a_vehicle_cannot_drop_without_having_loaded() -> None:
    record = VehicleRecord("v1", "Dock-1")
    record.enter(Phase.TO_PICKUP)
    with pytest.raises(ValueError, match="v1 cannot go from phase to_pickup to unloading"):
        record.enter(Phase.UNLOADING)
    assert record.phase is Phase.TO_PICKUP


def test_a_pallet_waiting_for_earlier_groups_goes_to_the_truck_only_through_to_drop() -> None:
    assert check_transition("v1", Phase.LOADING, Phase.WAITING_TO_DROP) is Phase.WAITING_TO_DROP
    with pytest.raises(ValueError):
        check_transition("v1", Phase.WAITING_TO_DROP, Phase.UNLOADING)
