"""Grants on the wire: how a core Proceed is split into GOTO legs whose DONEs are core events."""

from __future__ import annotations

import pytest

from server.core.commands import Proceed
from server.core.motion.legs import LaneGeometry, lane_legs
from server.core.motion.marks import MarkKind
from server.releases import Releases
from warehouse.agv import AGV
from warehouse.model import Lane, Node, NodeKind, Warehouse


def corridor(length: float = 12.0, capacity: int = 3) -> Warehouse:
    nodes = {
        "S": Node("S", NodeKind.DOCK, -3.0, 0.0),
        "a": Node("a", NodeKind.INTERSECTION, 0.0, 0.0),
        "b": Node("b", NodeKind.INTERSECTION, length, 0.0),
        "T": Node("T", NodeKind.UNLOADING, length + 3.0, 0.0),
    }
    lanes = {
        "sa": Lane("sa", "S", "a", ((-3.0, 0.0), (0.0, 0.0))),
        "ab": Lane("ab", "a", "b", ((0.0, 0.0), (length, 0.0)), capacity),
        "bt": Lane("bt", "b", "T", ((length, 0.0), (length + 3.0, 0.0))),
    }
    return Warehouse(nodes, lanes)


def test_cross_becomes_clear_approach_and_stop_legs_from_the_node_centre() -> None:
    geometry = LaneGeometry.of(corridor(), AGV, "ab", "a")
    legs = lane_legs(geometry, ahead=0, slot_m=AGV.slot_m, from_node=True)
    assert [leg.marks for leg in legs] == [
        [(MarkKind.CLEARED, "a")],
        [(MarkKind.IN_FRONT, "b")],
        [],
    ]
    assert legs[0].waypoints[0] == (0.0, 0.0)
    assert legs[0].waypoints[-1][0] == pytest.approx(0.6 + AGV.length_m / 2)
    assert legs[2].waypoints[-1][0] == pytest.approx(12.0 - 0.6 - AGV.length_m / 2)
    braking = AGV.max_speed_m_s**2 / (2 * AGV.max_accel_m_s2) + 0.5
    assert legs[1].waypoints[-1][0] == pytest.approx(legs[2].end_s - braking)


def test_short_lane_reports_cleared_and_in_front_on_one_done() -> None:
    geometry = LaneGeometry.of(corridor(length=3.0, capacity=1), AGV, "ab", "a")
    legs = lane_legs(geometry, ahead=0, slot_m=AGV.slot_m, from_node=False)
    assert legs[0].marks == [(MarkKind.CLEARED, "a"), (MarkKind.IN_FRONT, "b")]


def test_follower_stops_a_slot_behind_and_asks_once_the_leader_has_left() -> None:
    releases = Releases(corridor(), AGV)
    releases.grant(Proceed("v1", "cross", "a", "ab", "b"))
    ahead = releases.tracks["v1"].geometry
    releases.leader_moved("v1", *ahead.point_at(ahead.stop_s))  # v1 waits at its stop point
    follower = releases.grant(Proceed("v2", "cross", "a", "ab", "b"))
    assert all((MarkKind.IN_FRONT, "b") not in leg.marks for leg in follower)
    geometry = releases.tracks["v2"].geometry
    assert follower[-1].end_s == pytest.approx(geometry.stop_s - AGV.slot_m)
    for leg in follower:
        releases.done("v2", leg)
    leader = releases.grant(Proceed("v1", "cross", "b", "bt", "T"))
    outcome = releases.done("v1", leader[0])  # v1 has cleared b: it left lane ab
    assert ("v2", (MarkKind.IN_FRONT, "b")) in outcome.marks
    assert outcome.releases[-1][1].end_s == pytest.approx(geometry.stop_s)
