"""Followers on a shared lane: released a slot behind where the vehicle ahead really is.

The vehicle ahead may stand short of its stop point (still accelerating, or turning on the spot
at a sharp vertex after being granted onward), so a follower's release is measured from the
leader's latest POSE, not from the stop point, and grows as that POSE moves forward.
"""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from server.core.commands import Proceed
from server.core.motion.legs import LaneGeometry, Leg
from server.core.motion.marks import MarkKind
from server.releases import FOLLOW_STEP_M, Releases
from warehouse.agv import AGV
from warehouse.model import Lane, Node, NodeKind, Point, Warehouse

SLOT = AGV.slot_m


def corridor(bend: bool = False) -> Warehouse:
    """S -> a -> b -> T with a 12 m lane a-b for two vehicles; `bend` turns it 90 deg at 6 m."""
    far = (6.0, 6.0) if bend else (12.0, 0.0)
    nodes = {
        "S": Node("S", NodeKind.DOCK, -3.0, 0.0),
        "a": Node("a", NodeKind.INTERSECTION, 0.0, 0.0),
        "b": Node("b", NodeKind.INTERSECTION, *far),
        "T": Node("T", NodeKind.UNLOADING, far[0] + 3.0, far[1]),
    }
    middle = ((0.0, 0.0), (6.0, 0.0), far) if bend else ((0.0, 0.0), far)
    lanes = {
        "sa": Lane("sa", "S", "a", ((-3.0, 0.0), (0.0, 0.0))),
        "ab": Lane("ab", "a", "b", middle, 2),
        "bt": Lane("bt", "b", "T", (far, (far[0] + 3.0, far[1]))),
    }
    return Warehouse(nodes, lanes)


def cross_ab(releases: Releases, vehicle: str) -> list[Leg]:
    return releases.grant(Proceed(vehicle, "cross", "a", "ab", "b"))


def geometry_of(releases: Releases) -> LaneGeometry:
    return LaneGeometry.of(releases.warehouse, AGV, "ab", "a")


def at(releases: Releases, s: float) -> Point:
    return geometry_of(releases).point_at(s)


def released(releases: Releases, vehicle: str) -> float:
    return releases.tracks[vehicle].released_s


def test_follower_behind_a_leader_stopped_1_m_short_is_released_a_slot_behind_the_leader() -> None:
    releases = Releases(corridor(), AGV)
    stop = geometry_of(releases).stop_s
    cross_ab(releases, "v1")
    releases.leader_moved("v1", *at(releases, stop - 1.0))
    follower = cross_ab(releases, "v2")
    assert follower[-1].end_s == pytest.approx(stop - 1.0 - SLOT)
    assert follower[-1].waypoints[-1][0] == pytest.approx(stop - 1.0 - SLOT)
    assert follower[-1].end_s < geometry_of(releases).slot_s(1, SLOT)


def test_follower_of_a_leader_not_yet_seen_on_the_lane_is_released_nothing() -> None:
    releases = Releases(corridor(), AGV)
    cross_ab(releases, "v1")
    assert cross_ab(releases, "v2") == []


def test_follower_release_grows_as_the_leader_poses_advance() -> None:
    releases = Releases(corridor(), AGV)
    cross_ab(releases, "v1")
    cross_ab(releases, "v2")
    ends = []
    for s in (3.0, 5.0, 7.0, 9.0):
        outcome = releases.leader_moved("v1", *at(releases, s))
        assert {vehicle for vehicle, _ in outcome.releases} == {"v2"}
        ends.append(outcome.releases[-1][1].end_s)
    assert ends == pytest.approx([s - SLOT for s in (3.0, 5.0, 7.0, 9.0)])


def test_first_leg_of_a_held_back_crossing_starts_at_the_node_centre() -> None:
    releases = Releases(corridor(), AGV)
    cross_ab(releases, "v1")
    cross_ab(releases, "v2")
    outcome = releases.leader_moved("v1", *at(releases, 2.0))
    first = outcome.releases[0][1]
    assert first.waypoints[0] == (0.0, 0.0)
    assert releases.leader_moved("v1", *at(releases, 4.0)).releases[0][1].waypoints[0] != (0, 0)


def test_cleared_mark_waits_until_the_follower_is_released_past_the_clear_point() -> None:
    releases = Releases(corridor(), AGV)
    clear = geometry_of(releases).clear_s
    cross_ab(releases, "v1")
    cross_ab(releases, "v2")
    short = releases.leader_moved("v1", *at(releases, clear + SLOT - 0.5))
    assert [leg.marks for _, leg in short.releases] == [[]]
    past = releases.leader_moved("v1", *at(releases, clear + SLOT + 1.0))
    assert [leg.marks for _, leg in past.releases] == [[(MarkKind.CLEARED, "a")], []]
    assert past.releases[0][1].end_s == pytest.approx(clear)


def test_leader_creeping_less_than_a_step_sends_no_new_leg() -> None:
    releases = Releases(corridor(), AGV)
    cross_ab(releases, "v1")
    cross_ab(releases, "v2")
    releases.leader_moved("v1", *at(releases, 5.0))
    assert releases.leader_moved("v1", *at(releases, 5.0 + FOLLOW_STEP_M / 2)).releases == []
    grown = releases.leader_moved("v1", *at(releases, 5.0 + 2 * FOLLOW_STEP_M))
    assert grown.releases[-1][1].end_s == pytest.approx(5.0 + 2 * FOLLOW_STEP_M - SLOT)


def test_follower_reaches_its_slot_even_when_the_last_step_is_small() -> None:
    releases = Releases(corridor(), AGV)
    stop = geometry_of(releases).stop_s
    cross_ab(releases, "v1")
    cross_ab(releases, "v2")
    releases.leader_moved("v1", *at(releases, stop - FOLLOW_STEP_M / 2))
    releases.leader_moved("v1", *at(releases, stop))
    assert released(releases, "v2") == pytest.approx(geometry_of(releases).slot_s(1, SLOT))


def test_leader_granted_onward_still_holds_the_follower_until_it_moves() -> None:
    releases = Releases(corridor(), AGV)
    stop = geometry_of(releases).stop_s
    cross_ab(releases, "v1")
    releases.leader_moved("v1", *at(releases, stop - 1.0))
    cross_ab(releases, "v2")
    releases.grant(Proceed("v1", "cross", "b", "bt", "T"))
    assert releases.leader_moved("v1", *at(releases, stop - 1.0)).releases == []
    assert released(releases, "v2") == pytest.approx(stop - 1.0 - SLOT)
    releases.leader_moved("v1", 12.0, 0.0)  # in node b, turning onto bt
    assert released(releases, "v2") == pytest.approx(geometry_of(releases).slot_s(1, SLOT))


def test_leader_turning_at_a_sharp_vertex_holds_the_follower_a_slot_before_the_vertex() -> None:
    releases = Releases(corridor(bend=True), AGV)
    cross_ab(releases, "v1")
    releases.leader_moved("v1", 6.0, 0.0)  # stopped on the vertex, turning on the spot
    follower = cross_ab(releases, "v2")
    assert follower[-1].waypoints[-1] == pytest.approx((6.0 - SLOT, 0.0))
    releases.leader_moved("v1", 6.0, 0.0)
    assert released(releases, "v2") == pytest.approx(6.0 - SLOT)


def test_leader_leaving_the_lane_gives_the_follower_the_stop_point_and_its_in_front() -> None:
    releases = Releases(corridor(), AGV)
    geometry = geometry_of(releases)
    for leg in cross_ab(releases, "v1"):
        releases.done("v1", leg)
    releases.leader_moved("v1", *at(releases, geometry.stop_s - 3.0))
    follower = cross_ab(releases, "v2")
    leader = releases.grant(Proceed("v1", "cross", "b", "bt", "T"))
    assert all((MarkKind.IN_FRONT, "b") not in leg.marks for leg in follower)
    outcome = releases.done("v1", leader[0])  # v1 has cleared b: it left lane ab
    follower += [leg for vehicle, leg in outcome.releases if vehicle == "v2"]
    assert follower[-1].end_s == pytest.approx(geometry.stop_s)
    in_front = [leg for leg in follower if (MarkKind.IN_FRONT, "b") in leg.marks]
    assert len(in_front) == 1 and in_front[0].end_s == pytest.approx(geometry.approach_s)
    assert releases.leader_moved("v1", 13.0, 0.0).releases == []  # no longer ahead of v2


def test_in_front_of_a_follower_already_past_the_approach_point_rides_on_its_open_leg() -> None:
    releases = Releases(corridor(), AGV)
    geometry = geometry_of(releases)
    cross_ab(releases, "v1")
    releases.leader_moved("v1", *at(releases, geometry.stop_s))
    follower = cross_ab(releases, "v2")
    assert follower[-1].end_s > geometry.approach_s
    leader = releases.grant(Proceed("v1", "cross", "b", "bt", "T"))
    outcome = releases.done("v1", leader[0])
    assert ("v2", (MarkKind.IN_FRONT, "b")) not in outcome.marks
    assert (MarkKind.IN_FRONT, "b") in follower[-1].marks
    assert releases.done("v2", follower[-1]).marks[-1] == ("v2", (MarkKind.IN_FRONT, "b"))


@given(st.lists(st.floats(0.0, 12.0), min_size=1, max_size=30))
def test_follower_is_never_released_within_a_slot_of_where_the_leader_was_seen(
    poses: list[float],
) -> None:
    releases = Releases(corridor(), AGV)
    geometry = geometry_of(releases)
    cross_ab(releases, "v1")
    cross_ab(releases, "v2")
    furthest = 0.0
    for s in sorted(poses):  # the leader only moves forward
        furthest = s
        for _vehicle, leg in releases.leader_moved("v1", *at(releases, s)).releases:
            assert all(x <= s - SLOT + 1e-6 for x, _ in leg.waypoints[1:])
    behind = min(geometry.slot_s(1, SLOT), furthest - SLOT)
    assert released(releases, "v2") <= max(0.0, behind) + 1e-6
    assert released(releases, "v2") >= behind - FOLLOW_STEP_M


def test_a_leader_of_another_adapter_holds_our_follower_behind_where_it_is_seen() -> None:
    """A mixed fleet: v1 speaks VDA 5050 (its adapter drives it), v2 follows it on lane ab."""
    releases = Releases(corridor(), AGV)
    geometry = geometry_of(releases)
    releases.foreign_granted(Proceed("v1", "cross", "a", "ab", "b"))
    follower = cross_ab(releases, "v2")
    assert max((leg.end_s for leg in follower), default=0.0) <= 0.0  # v1 not yet seen
    moved = releases.leader_moved("v1", *at(releases, geometry.stop_s - 2.0))
    follower += [leg for vehicle, leg in moved.releases if vehicle == "v2"]
    assert follower[-1].end_s == pytest.approx(geometry.stop_s - 2.0 - SLOT)
    releases.foreign_granted(Proceed("v1", "cross", "b", "bt", "T"))
    assert releases.foreign_passed("v1", (MarkKind.IN_FRONT, "b")).releases == []
    left = releases.foreign_passed("v1", (MarkKind.CLEARED, "b"))  # v1 has left lane ab
    follower += [leg for vehicle, leg in left.releases if vehicle == "v2"]
    assert follower[-1].end_s == pytest.approx(geometry.stop_s)
    assert left.marks == []  # the core heard v1's marks from its own adapter
