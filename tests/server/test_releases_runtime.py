"""The service's POSE hook: a leader's POSE moves its follower's release up on the wire."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from protocol import GoTo, Hello, Pose
from server.adapters.goto import MemoryLink
from server.core.commands import Proceed
from server.grants import LaneGeometry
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
