"""Lane occupancy as the vehicles' reported poses show it, against the lane rules (sans-I/O).

The scheduler only knows what it granted; this checks what the vehicles say about themselves:
a pose on a lane's centre line (within `on_lane_m`, outside both end nodes' zones) puts the
vehicle on that lane, heading toward the end it faces (when its heading is within `aligned_rad`
of the lane's direction; a vehicle turning on the spot keeps the direction it had). A lane
holding more vehicles than its capacity, or vehicles heading both ways, is a violation, counted
once per episode like the footprint monitor's encounters. It reports; it does not stop anybody.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from shapely import STRtree
from shapely.geometry import LineString
from shapely.geometry import Point as ShapelyPoint

from warehouse.footprint import Pose
from warehouse.model import Warehouse


@dataclass(frozen=True)
class LaneViolation:
    lane: str
    vehicles: tuple[str, ...]
    reason: str


@dataclass
class LaneMonitor:
    warehouse: Warehouse
    on_lane_m: float = 0.3
    aligned_rad: float = math.radians(25)
    violations: int = 0
    _lines: list[LineString] = field(default_factory=list)
    _ids: list[str] = field(default_factory=list)
    _tree: STRtree | None = None
    _on: dict[str, tuple[str, str | None]] = field(default_factory=dict)  # vehicle -> lane, to
    _open: set[tuple[str, str]] = field(default_factory=set)  # (lane, reason kind)

    def __post_init__(self) -> None:
        for lane in self.warehouse.lanes.values():
            self._lines.append(LineString(lane.geometry))
            self._ids.append(lane.id)
        self._tree = STRtree(self._lines)

    def observe(self, vehicle: str, pose: Pose) -> list[LaneViolation]:
        """A vehicle's pose: the violations it starts on the lane it is on now."""
        placed = self._place(vehicle, pose)
        if placed is None:
            self._on.pop(vehicle, None)
            self._close_settled()
            return []
        self._on[vehicle] = placed
        found = self._check(placed[0])
        self._close_settled()
        return found

    def _place(self, vehicle: str, pose: Pose) -> tuple[str, str | None] | None:
        point = ShapelyPoint(pose[0], pose[1])
        assert self._tree is not None
        index = self._tree.query_nearest(point, max_distance=self.on_lane_m)
        if len(index) == 0:
            return None
        best = min(index, key=lambda i: self._lines[i].distance(point))
        lane = self.warehouse.lanes[self._ids[best]]
        for end in (lane.a, lane.b):
            node = self.warehouse.nodes[end]
            if math.hypot(node.x - pose[0], node.y - pose[1]) <= node.radius_m:
                return None  # in a node's zone: the node lock covers it
        line = self._lines[best]
        s = line.project(point)
        ahead = line.interpolate(min(line.length, s + 0.05))
        behind = line.interpolate(max(0.0, s - 0.05))
        tangent = math.atan2(ahead.y - behind.y, ahead.x - behind.x)
        off = math.remainder(pose[2] - tangent, math.tau)
        previous = self._on.get(vehicle)
        if abs(off) <= self.aligned_rad:
            toward: str | None = lane.b
        elif abs(off) >= math.pi - self.aligned_rad:
            toward = lane.a
        else:
            toward = previous[1] if previous is not None and previous[0] == lane.id else None
        return lane.id, toward

    def _check(self, lane_id: str) -> list[LaneViolation]:
        here = sorted(v for v, (lane, _) in self._on.items() if lane == lane_id)
        lane = self.warehouse.lanes[lane_id]
        found: list[LaneViolation] = []
        if len(here) > lane.capacity and (lane_id, "capacity") not in self._open:
            self._open.add((lane_id, "capacity"))
            reason = f"{len(here)} vehicles on lane {lane_id} of capacity {lane.capacity}"
            found.append(LaneViolation(lane_id, tuple(here), reason))
        heads = {to for v, (lane, to) in self._on.items() if lane == lane_id and to is not None}
        if len(heads) > 1 and (lane_id, "direction") not in self._open:
            self._open.add((lane_id, "direction"))
            reason = f"vehicles drive lane {lane_id} both ways ({', '.join(here)})"
            found.append(LaneViolation(lane_id, tuple(here), reason))
        self.violations += len(found)
        return found

    def _close_settled(self) -> None:
        """An episode ends when its lane is back within the rules."""
        still = set()
        for lane_id, kind in self._open:
            on = [to for lane, to in self._on.values() if lane == lane_id]
            capacity = self.warehouse.lanes[lane_id].capacity
            broken = len(on) > capacity if kind == "capacity" else len({t for t in on if t}) > 1
            if broken:
                still.add((lane_id, kind))
        self._open = still
