"""After a restart, a vehicle's pose names where it stands in the core's terms."""

from __future__ import annotations

from server.core.motion.legs import LaneGeometry
from server.core.scheduling.fleet_state import AtStation, OnLane
from server.pose_fix import PoseFixer
from server.releases import Releases
from warehouse.agv import AGV
from warehouse.synthetic import GridSpec, grid_warehouse


def test_station_centre_means_at_station() -> None:
    warehouse = grid_warehouse(GridSpec(seed=3))
    dock = warehouse.nodes["Dock-2"]
    assert PoseFixer(warehouse, Releases(warehouse, AGV).geometry).position(
        dock.x + 0.05, dock.y
    ) == AtStation("Dock-2")


def test_stop_point_means_on_lane_toward_that_node() -> None:
    warehouse = grid_warehouse(GridSpec(seed=3))
    lane = next(lane for lane in warehouse.lanes.values() if lane.a.startswith("n"))
    geometry = LaneGeometry.of(warehouse, AGV, lane.id, lane.a)
    x, y = geometry.point_at(geometry.stop_s)
    assert PoseFixer(warehouse, Releases(warehouse, AGV).geometry).position(x, y - 0.02) == OnLane(
        lane.id, lane.b
    )
