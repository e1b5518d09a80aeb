"""Corridor lanes set back from stations, so every station can have a short bay of its own.

The corridor centres run down the middle of the floor; docks in a row along a wall, or a
station beside a corridor, then sit too close to the lane for a straight access lane (about
2.1 m) and too close for a vehicle parked there to keep out of the lane. Cutting a disc of
the access length around each such station out of the space the roadmap is drawn in moves the
corridor lane off the stations where the floor is wide enough; each station then sees its
corridor across a bay of about that length. A disc that would cut a corridor in two (a narrow
corridor) is left out: the lane must stay, and the station is refused if it crowds it.
"""

from __future__ import annotations

import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from warehouse.floorplan import StationMark

CLOSE_M = 1.6
"""Discs closer together than twice this are joined into one band (docks in a row), so the
corridor lane runs straight past the row instead of weaving between the discs."""
MIN_PART_M2 = 1.0
"""Pieces of floor smaller than this (corners cut off by a disc) do not count as cut off."""


def set_back(
    space: BaseGeometry,
    chains: list[shapely.LineString],
    stations: tuple[StationMark, ...],
    radius: float,
) -> BaseGeometry:
    """`space` without a disc of `radius` round every station closer than that to `chains`,
    except discs that would split the space into more pieces (first all, closed into bands,
    then all, then one by one)."""
    lines = shapely.multilinestrings(chains) if chains else shapely.MultiLineString()
    near = [
        Point(mark.x, mark.y)
        for mark in sorted(stations, key=lambda m: m.name)
        if lines.distance(Point(mark.x, mark.y)) < radius
    ]
    if not near:
        return space
    pieces = _pieces(space)
    discs = [point.buffer(radius) for point in near]
    band = shapely.union_all(discs).buffer(CLOSE_M).buffer(-CLOSE_M)
    for cut in (band, shapely.union_all(discs)):
        every = space.difference(cut)
        if _pieces(every) <= pieces:
            return every
    kept = space
    for disc in discs:
        trial = kept.difference(disc)
        if _pieces(trial) <= pieces:
            kept = trial
    return kept


def _pieces(space: BaseGeometry) -> int:
    return sum(1 for part in shapely.get_parts(space) if part.area >= MIN_PART_M2)
