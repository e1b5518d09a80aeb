"""The convoy: who is on which lane, front first, as grants and marks move vehicles along."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from server.core.motion.convoy import Convoy, follow_limit, release_target
from server.core.motion.marks import MarkKind


def test_a_grant_queues_behind_and_the_old_lane_becomes_the_tail() -> None:
    convoy = Convoy()
    assert convoy.enter("v1", "ab") == 0
    assert convoy.enter("v2", "ab") == 1
    assert convoy.leader("v2", "ab") == "v1"
    assert convoy.follower("v1", "ab") == "v2"
    assert convoy.leader("v1", "ab") is None and convoy.follower("v2", "ab") is None
    convoy.enter("v1", "bt")
    assert convoy.tail["v1"] == "ab" and convoy.lane["v1"] == "bt"
    assert convoy.on("ab") == ["v1", "v2"]  # v1's body is still on ab


def test_clearing_leaves_the_tail_lane_and_arriving_the_lane_driven() -> None:
    convoy = Convoy()
    convoy.enter("v1", "ab")
    convoy.enter("v2", "ab")
    convoy.enter("v1", "bt")
    assert convoy.passed("v1", (MarkKind.IN_FRONT, "T")) is None
    assert convoy.passed("v1", (MarkKind.CLEARED, "b")) == "ab"
    assert convoy.on("ab") == ["v2"] and convoy.ahead("v2", "ab") == 0
    assert convoy.passed("v1", (MarkKind.CLEARED, "b")) is None  # once only
    assert convoy.passed("v1", (MarkKind.ARRIVED, "T")) == "bt"
    assert convoy.on("bt") == [] and "v1" not in convoy.lane


def test_restore_puts_a_vehicle_whose_tail_is_on_a_lane_in_front() -> None:
    convoy = Convoy()
    convoy.restore({"v1": ("ab", "b")}, {"ab": ("v2", "v3")})
    assert convoy.on("ab") == ["v1", "v2", "v3"]
    assert convoy.join("v3", "ab") == 2  # keeps its place
    assert convoy.join("v4", "ab") == 3
    assert convoy.forget("v1") == ["ab"] and "v1" not in convoy.tail


def test_a_follower_goes_up_to_its_end_but_a_slot_behind_its_leader() -> None:
    assert follow_limit(10.0, 1.5) == 8.5
    assert release_target(2.0, 12.0, follow_limit(10.0, 1.5)) == 8.5
    assert release_target(2.0, 6.0, follow_limit(10.0, 1.5)) == 6.0
    assert release_target(9.0, 12.0, follow_limit(10.0, 1.5)) == 9.0  # never backwards
    assert release_target(0.0, 12.0, math.inf) == 12.0


Step = tuple[str, str, str]  # (operation, vehicle, lane)
steps = st.lists(
    st.tuples(
        st.sampled_from(["enter", "cleared", "arrived", "forget"]),
        st.sampled_from(["v1", "v2", "v3"]),
        st.sampled_from(["ab", "bc", "cd"]),
    ),
    max_size=30,
)


@given(steps)
def test_every_vehicle_is_on_the_lane_it_drives_once_and_on_at_most_two_lanes(
    script: list[Step],
) -> None:
    convoy = Convoy()
    for operation, vehicle, lane in script:
        if operation == "enter":
            if vehicle not in convoy.tail:  # the core grants nothing before Cleared
                convoy.enter(vehicle, lane)
        elif operation == "forget":
            convoy.forget(vehicle)
        else:
            convoy.passed(vehicle, (MarkKind(operation), "n"))
        for each in ("v1", "v2", "v3"):
            lanes = [name for name, queue in convoy.queues.items() if each in queue]
            assert all(convoy.queues[name].count(each) == 1 for name in lanes)
            assert set(lanes) <= {convoy.lane.get(each), convoy.tail.get(each)}
            if each in convoy.lane:
                assert convoy.lane[each] in lanes
