"""The service object without sockets: lost and returning vehicles, resends after a reconnect."""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from pathlib import Path

from protocol import GoTo, Hello, Pose
from server.adapters.goto import MemoryLink
from server.runtime import Service


async def test_silent_vehicle_is_lost_and_comes_back_when_heard_again(
    db_path: Path, make_service: Callable[..., Service]
) -> None:
    service = make_service(db_path, lost_after_s=0.05, housekeeping_s=0.01)
    await service.start()
    dock = service.goto.admit(Hello("agv-1"))
    assert dock.pose is not None
    x, y, _ = dock.pose
    service.goto.connected("agv-1", MemoryLink())
    service.goto.pose("agv-1", Pose(0.0, x, y, 0.0))
    await asyncio.sleep(0.2)
    assert "agv-1" in service.lost and service.core.vehicles["agv-1"].lost_since is not None
    service.goto.pose("agv-1", Pose(1.0, x, y, 0.0))
    assert "agv-1" not in service.lost and service.core.vehicles["agv-1"].lost_since is None
    await service.stop()


async def test_reconnected_vehicle_is_released_its_grant_again_from_where_it_stands(
    db_path: Path, make_service: Callable[..., Service], order_xml: bytes
) -> None:
    service = make_service(db_path)
    dock = service.goto.admit(Hello("agv-1"))
    first = MemoryLink()
    service.goto.connected("agv-1", first)
    assert dock.pose is not None
    service.goto.pose("agv-1", Pose(0.0, dock.pose[0], dock.pose[1], 0.0))
    service.desk.add(order_xml, "xml", "test")
    sent = [c for c in first.commands if isinstance(c, GoTo)]
    assert sent, "the vehicle was released a path"
    service.goto.disconnected("agv-1", first)
    assert "agv-1" in service.lost
    second = MemoryLink()
    service.goto.admit(Hello("agv-1"))
    service.goto.connected("agv-1", second)
    assert second.commands == [], "nothing stale is resent before the vehicle says where it is"
    service.goto.pose("agv-1", Pose(1.0, dock.pose[0], dock.pose[1], 0.0))
    assert [c.waypoints for c in second.commands if isinstance(c, GoTo)] == [
        c.waypoints for c in sent
    ]
    assert "agv-1" not in service.lost
    await service.stop()


async def test_an_event_stamped_before_the_clock_moved_on_happens_now(
    db_path: Path, make_service: Callable[..., Service]
) -> None:
    """An adapter stamps a batch when it reads it; feeding the first may feed others first (a
    follower's marks) and move the core's clock past the rest, which must not be refused."""
    from server.core import events as ev

    service = make_service(db_path)
    service.feed(ev.Tick(10.0))
    service.feed(ev.Tick(9.5))  # would raise in the core: older than its clock
    assert service.core.now == 10.0
