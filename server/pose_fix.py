"""Where a vehicle stands in the core's terms, from its pose (after a supervisor restart).

A vehicle only ever stops at the end of what it was released: a station centre or the stop
point in front of a node. So the nearest of those points names its position: `AtStation(node)`
or `OnLane(lane, toward)`. A follower queued a slot further back maps to the same lane.
"""

from __future__ import annotations

import math

from server.core.scheduling.fleet_state import AtStation, OnLane, Position
from server.grants import LaneGeometry
from warehouse.agv import AgvSpec
from warehouse.model import Point, Warehouse


def standing_points(warehouse: Warehouse, agv: AgvSpec) -> list[tuple[Point, Position]]:
    """Every place a vehicle can be at rest, with the position it means."""
    points: list[tuple[Point, Position]] = [
        (node.position, AtStation(node.id)) for node in warehouse.nodes.values() if node.is_station
    ]
    for lane in warehouse.lanes.values():
        for via in (lane.a, lane.b):
            geometry = LaneGeometry.of(warehouse, agv, lane.id, via)
            points.append((geometry.point_at(geometry.stop_s), OnLane(lane.id, geometry.to)))
    return points


def position_from_pose(warehouse: Warehouse, agv: AgvSpec, x: float, y: float) -> Position:
    """The position whose standing point is nearest to (x, y)."""
    _, position = min(standing_points(warehouse, agv), key=lambda item: math.dist(item[0], (x, y)))
    return position
