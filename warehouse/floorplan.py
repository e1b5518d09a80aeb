"""A floorplan as read from a MIF/MID file, before any lane graph exists.

Geometry is in metres (the reader converts from the file's units). sim2d builds its static
walls from `obstacles`; the lane-graph builder erodes `free_space` by the AGV's clearance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from shapely.geometry import mapping
from shapely.geometry.base import BaseGeometry

from warehouse.model import NodeKind


@dataclass(frozen=True)
class StationMark:
    """A station Point in the file. `object_no` is the 1-based MIF object (= MID row)."""

    name: str
    kind: NodeKind
    x: float
    y: float
    pallet: str | None
    object_no: int


@dataclass(frozen=True)
class LaneRule:
    """What the file says about one explicit lane (maps/README.md, "Explicit lanes"): `line`
    runs in the direction of travel when `oneway` is True; `oneway` None means the file gives
    no direction (the one-way layout may choose one), False that the lane is two-way as drawn.
    `capacity` caps the AGVs on each lane the polyline becomes (None: as many as fit)."""

    line: BaseGeometry
    oneway: bool | None
    capacity: int | None
    object_no: int


@dataclass(frozen=True)
class Floorplan:
    source: str
    floor: BaseGeometry  # the drivable floor before obstacles are cut out
    obstacles: BaseGeometry  # walls and obstacles, unioned (may be empty)
    stations: tuple[StationMark, ...]
    lanes: tuple[BaseGeometry, ...] = ()  # explicit lane lines, if the file has any
    lane_rules: tuple[LaneRule, ...] = ()  # direction and capacity of the explicit lanes

    @property
    def free_space(self) -> BaseGeometry:
        return self.floor.difference(self.obstacles)

    def to_geojson(self) -> dict[str, Any]:
        """The floor and the obstacles as GeoJSON polygons (kind "floor" / "obstacles")."""
        features = [
            {"type": "Feature", "geometry": mapping(geometry), "properties": {"kind": kind}}
            for kind, geometry in (("floor", self.floor), ("obstacles", self.obstacles))
            if not geometry.is_empty
        ]
        return {"type": "FeatureCollection", "features": features}


def floorplan_geojson(plan: Floorplan | None) -> dict[str, Any]:
    """What `/map/floorplan` serves: the plan's polygons, none for a lane graph alone."""
    return plan.to_geojson() if plan is not None else {"type": "FeatureCollection", "features": []}
