"""The service's POSE hook: a leader's POSE moves its follower's release up on the wire."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from protocol import GoTo, Hello, Pose
from server.adapters.goto import MemoryLink
from server.core.commands import Proceed
from server.core.motion.legs import LaneGeometry, Leg
from server.runtime import Service


async def test_leader_pose_sends_its_follower_a_goto_to_a_slot_behind_it(
    db_path: Path, make_service: Callable[..., Service]
) -> None:
    service = make_service(db_path)
    links = {}
    for vehicle in ("v1", "v2"):
        dock = service.goto.admit(Hello(vehicle))
        assert dock.pose is not None
        links[vehicle] = MemoryLink()
        service.goto.connected(vehicle, links[vehicle])
        service.goto.pose(vehicle, Pose(0.0, dock.pose[0], dock.pose[1], 0.0))
    lane = next(lane for lane in service.warehouse.lanes.values() if lane.capacity > 1)
    geometry = LaneGeometry.of(service.warehouse, service.agv, lane.id, lane.a)
    for vehicle in ("v1", "v2"):
        service.goto.releases.grant(Proceed(vehicle, "cross", lane.a, lane.id, lane.b))
    assert not [c for c in links["v2"].commands if isinstance(c, GoTo)]
    leader_s = geometry.stop_s - 1.0
    service.goto.pose("v1", Pose(1.0, *geometry.point_at(leader_s), 0.0))
    sent = [c for c in links["v2"].commands if isinstance(c, GoTo)]
    assert sent and sent[0].waypoints[0] == pytest.approx(geometry.point_at(0.0))
    assert sent[-1].waypoints[-1] == pytest.approx(
        geometry.point_at(leader_s - service.agv.slot_m), abs=1e-3
    )
    await service.stop()


async def test_a_leg_too_long_for_one_line_goes_out_as_several_gotos_and_ends_with_the_last(
    db_path: Path, make_service: Callable[..., Service]
) -> None:
    service = make_service(db_path)
    link = MemoryLink()
    dock = service.goto.admit(Hello("agv-1"))
    service.goto.connected("agv-1", link)
    assert dock.pose is not None
    service.goto.pose("agv-1", Pose(0.0, dock.pose[0], dock.pose[1], 0.0))
    wiggle = tuple((dock.pose[0] + 0.01 * i, dock.pose[1]) for i in range(70))
    service.goto._queue("agv-1", Leg(wiggle))  # a lane drawn with 70 vertices gives such legs
    sent = [c for c in link.commands if isinstance(c, GoTo)]
    assert [len(c.waypoints) for c in sent] == [30, 30, 10]
    assert service.goto.states["agv-1"].undone[-1].waypoints == wiggle
    service.goto.done("agv-1", 2)  # the middle line's DONE finishes nothing
    assert service.goto.states["agv-1"].undone
    service.goto.done("agv-1", 3)
    assert not service.goto.states["agv-1"].undone
    await service.stop()
