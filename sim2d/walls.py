"""Floorplan geometry -> static pymunk wall segments.

Walls are thin: every polygon ring and line of the floorplan becomes a chain of `Segment`s of
radius `WALL_RADIUS_M`, so a wall's collision surface lies that far outside its drawn line. A
polygon obstacle is hollow to pymunk (only its outline collides); the floor's own boundary is a
wall too, which keeps the AGV inside the hall.
"""

from __future__ import annotations

from collections.abc import Iterator
from itertools import pairwise

import pymunk
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry, BaseMultipartGeometry

WALL_RADIUS_M = 0.01
WALL_FRICTION = 0.5


def wall_shapes(geometry: BaseGeometry, body: pymunk.Body) -> list[pymunk.Shape]:
    """Static shapes on `body` (the space's static body) for every outline in `geometry`."""
    shapes: list[pymunk.Shape] = []
    for part in _simple_parts(geometry):
        if isinstance(part, Point):
            shapes.append(pymunk.Circle(body, WALL_RADIUS_M, (part.x, part.y)))
        else:
            shapes.extend(_segments(part, body))
    return shapes


def _simple_parts(geometry: BaseGeometry) -> Iterator[BaseGeometry]:
    """Points, lines and rings, with multi-part geometries and polygons taken apart."""
    if geometry.is_empty:
        return
    if isinstance(geometry, BaseMultipartGeometry):
        for part in geometry.geoms:
            yield from _simple_parts(part)
    elif isinstance(geometry, Polygon):
        yield geometry.exterior
        yield from geometry.interiors
    else:
        yield geometry


def _segments(line: BaseGeometry, body: pymunk.Body) -> Iterator[pymunk.Segment]:
    """One segment per non-degenerate edge of a line or ring (z is dropped)."""
    for (ax, ay, *_), (bx, by, *_) in pairwise(line.coords):
        if (ax, ay) != (bx, by):
            yield pymunk.Segment(body, (ax, ay), (bx, by), WALL_RADIUS_M)
