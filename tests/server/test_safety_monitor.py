"""The live safety monitor: reported poses checked against each other, once per encounter."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from protocol import Hello, Pose, Stop
from server.adapters.goto import MemoryLink
from server.runtime import Service
from server.safety_monitor import SafetyMonitor, Severity
from warehouse.agv import AGV


def test_two_vehicles_queued_a_slot_apart_raise_nothing() -> None:
    monitor = SafetyMonitor(AGV)
    assert monitor.observe("a", (0.0, 0.0, 0.0), 0.0) == []
    assert monitor.observe("b", (AGV.slot_m, 0.0, 0.0), 0.0) == []
    assert monitor.overlaps == monitor.near_misses == 0


def test_an_overlap_is_counted_once_per_encounter() -> None:
    monitor = SafetyMonitor(AGV)
    monitor.observe("a", (0.0, 0.0, 0.0), 0.0)
    (encounter,) = monitor.observe("b", (0.5, 0.0, 0.0), 0.1)
    assert encounter.severity is Severity.OVERLAP and encounter.vehicles == ("a", "b")
    assert encounter.gap_m < 0
    assert monitor.observe("b", (0.45, 0.0, 0.0), 0.2) == []  # the same encounter goes on
    monitor.observe("b", (3.0, 0.0, 0.0), 0.3)  # apart again
    assert len(monitor.observe("b", (0.5, 0.0, 0.0), 0.4)) == 1
    assert monitor.overlaps == 2


def test_a_near_miss_that_becomes_an_overlap_counts_as_both() -> None:
    monitor = SafetyMonitor(AGV, near_miss_m=0.1)
    monitor.observe("a", (0.0, 0.0, 0.0), 0.0)
    (first,) = monitor.observe("b", (AGV.length_m + 0.05, 0.0, 0.0), 0.0)
    assert first.severity is Severity.NEAR_MISS
    (second,) = monitor.observe("b", (AGV.length_m - 0.1, 0.0, 0.0), 0.1)
    assert second.severity is Severity.OVERLAP
    assert (monitor.near_misses, monitor.overlaps) == (1, 1)


def test_a_stale_pose_is_not_compared() -> None:
    monitor = SafetyMonitor(AGV, stale_s=2.0)
    monitor.observe("a", (0.0, 0.0, 0.0), 0.0)
    assert monitor.observe("b", (0.1, 0.0, 0.0), 5.0) == []


async def test_an_overlap_reported_live_halts_the_fleet_and_counts_in_status(
    db_path: Path, make_service: Callable[..., Service]
) -> None:
    from server.status import status

    service = make_service(db_path)
    links = {}
    for vehicle in ("agv-1", "agv-2"):
        dock = service.goto.admit(Hello(vehicle))
        links[vehicle] = MemoryLink()
        service.goto.connected(vehicle, links[vehicle])
        assert dock.pose is not None
        service.goto.pose(vehicle, Pose(0.0, dock.pose[0], dock.pose[1], 0.0))
    x, y = service.poses["agv-1"].x, service.poses["agv-1"].y
    service.goto.pose("agv-2", Pose(1.0, x + 0.2, y, 0.0))  # driven into agv-1, say by hand
    view = status(service)
    assert view["footprint_overlaps"] == 1 and view["halted"] is not None
    assert all(isinstance(link.commands[-1], Stop) for link in links.values())
    assert b"loadmaster_footprint_overlaps_total 1.0" in service.telemetry.render()
    service.resume_fleet()
    assert status(service)["halted"] is None
    await service.stop()
