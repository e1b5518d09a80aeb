"""A vehicle on a new connection is released the rest of its grant from where it stands, and
a pose that does not fit what it holds is refused with the reason."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from server.core.motion.marks import MarkKind
from server.core.scheduling.fleet_state import AtStation, OnLane
from server.releases import Claim, Misplaced, Releases
from warehouse.agv import AGV
from warehouse.model import Warehouse


@pytest.fixture
def corridor(make_corridor: Callable[[int], Warehouse]) -> Warehouse:
    return make_corridor(3)


def _queued(corridor: Warehouse) -> Releases:
    releases = Releases(corridor, AGV)
    releases.restore({}, {"main": ("lead", "follow")})
    return releases


def test_a_vehicle_braked_mid_lane_is_released_to_its_slot_from_where_it_stands(
    corridor: Warehouse,
) -> None:
    releases = _queued(corridor)
    outcome = releases.resume("lead", Claim(OnLane("main", "east")), (8.0, 0.02), "Dock-1")
    assert outcome.releases, "the rest of the lane is released"
    first = outcome.releases[0][1]
    assert first.waypoints[0][0] > 8.0, "it drives on, never back"
    last = outcome.releases[-1][1]
    assert last.waypoints[-1][0] == pytest.approx(releases.geometry("main", "west").stop_s)
    assert [m for _, leg in outcome.releases for m in leg.marks] == [(MarkKind.IN_FRONT, "east")]


def test_a_follower_waits_for_its_leader_to_be_seen_and_then_keeps_a_slot_behind(
    corridor: Warehouse,
) -> None:
    releases = _queued(corridor)
    alone = releases.resume("follow", Claim(OnLane("main", "east")), (5.0, 0.0), "Dock-1")
    assert alone.releases == [], "nothing before the leader says where it is"
    releases.resume("lead", Claim(OnLane("main", "east")), (9.0, 0.0), "Dock-1")
    moved = releases.leader_moved("lead", 9.0, 0.0)
    (leg,) = [leg for v, leg in moved.releases if v == "follow"]
    assert leg.waypoints[-1][0] <= 9.0 - AGV.slot_m + 1e-6


def test_a_follower_reported_ahead_of_its_leader_is_misplaced(corridor: Warehouse) -> None:
    releases = _queued(corridor)
    releases.resume("lead", Claim(OnLane("main", "east")), (6.0, 0.0), "Dock-1")
    with pytest.raises(Misplaced, match="follow should be behind lead"):
        releases.resume("follow", Claim(OnLane("main", "east")), (12.0, 0.0), "Dock-1")


def test_a_vehicle_off_its_lane_is_misplaced(corridor: Warehouse) -> None:
    releases = _queued(corridor)
    with pytest.raises(Misplaced, match="lead holds lane main toward east but stands 3.00 m"):
        releases.resume("lead", Claim(OnLane("main", "east")), (10.0, 3.0), "Dock-1")


def test_a_vehicle_still_on_its_tail_lane_drives_through_the_node_and_clears_it(
    corridor: Warehouse,
) -> None:
    releases = Releases(corridor, AGV)
    releases.restore({"v": ("bay", "west")}, {"main": ("v",)})
    claim = Claim(OnLane("main", "east"), clearing=True)
    outcome = releases.resume("v", claim, (-1.2, 0.0), "Dock-1")
    legs = [leg for _, leg in outcome.releases]
    assert legs[0].waypoints[0] == (0.0, 0.0), "through the node centre first"
    assert legs[0].marks == [(MarkKind.CLEARED, "west")]
    assert outcome.marks == []


def test_a_vehicle_that_reached_the_station_while_nobody_listened_has_arrived(
    corridor: Warehouse,
) -> None:
    releases = Releases(corridor, AGV)
    releases.restore({"v": ("truck", "Truck-1")}, {})
    claim = Claim(AtStation("Truck-1"), clearing=True, tail_lane="truck")
    outcome = releases.resume("v", claim, (22.9, 0.0), "Dock-1")
    assert outcome.marks == [("v", (MarkKind.ARRIVED, "Truck-1"))]
    assert releases.convoy.on("truck") == []


def test_a_parked_vehicle_away_from_its_dock_is_misplaced(corridor: Warehouse) -> None:
    releases = Releases(corridor, AGV)
    with pytest.raises(Misplaced, match="should stand in its dock"):
        releases.resume("v", Claim(AtStation("Dock-1")), (10.0, 0.0), "Dock-1")
