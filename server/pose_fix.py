"""Where a vehicle stands in the core's terms, from its pose (after a supervisor restart).

A vehicle only ever stops at the end of what it was released: a station centre or the stop
point in front of a node. So the nearest of those points names its position: `AtStation(node)`
or `OnLane(lane, toward)`. A follower queued a slot further back maps to the same lane. The
points are computed once per map (two per lane plus the stations).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from server.core.motion.legs import LaneGeometry
from server.core.scheduling.fleet_state import AtStation, OnLane, Position
from warehouse.model import Point, Warehouse


def standing_points(
    warehouse: Warehouse, geometry: Callable[[str, str], LaneGeometry]
) -> list[tuple[Point, Position]]:
    """Every place a vehicle can be at rest, with the position it means."""
    points: list[tuple[Point, Position]] = [
        (node.position, AtStation(node.id)) for node in warehouse.nodes.values() if node.is_station
    ]
    for lane in warehouse.lanes.values():
        for via in (lane.a, lane.b):
            driven = geometry(lane.id, via)
            points.append((driven.point_at(driven.stop_s), OnLane(lane.id, driven.to)))
    return points


class PoseFixer:
    def __init__(self, warehouse: Warehouse, geometry: Callable[[str, str], LaneGeometry]) -> None:
        points = standing_points(warehouse, geometry)
        self._xy = np.array([p for p, _ in points], dtype=float)
        self._positions = [position for _, position in points]

    def position(self, x: float, y: float) -> Position:
        """The position whose standing point is nearest to (x, y)."""
        distances = np.hypot(self._xy[:, 0] - x, self._xy[:, 1] - y)
        return self._positions[int(np.argmin(distances))]
