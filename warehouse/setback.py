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

from collections.abc import Mapping

import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from warehouse.floorplan import StationMark

BAND_GAP_M = 1.6
"""Discs closer together than this (docks in a row) are joined into one band by the hull of
each pair, so the corridor lane runs straight past the row instead of weaving between them."""
MIN_PART_M2 = 1.0
"""Pieces of floor smaller than this (corners cut off by a disc) do not count as cut off."""


def set_back(
    space: BaseGeometry,
    chains: list[shapely.LineString],
    stations: tuple[StationMark, ...],
    radius: float,
    deeper: Mapping[str, float] | None = None,
) -> BaseGeometry:
    """`space` without a disc of `radius` (or of `deeper[name]` where that is larger: a row of
    fanned bays) round every station closer than that to `chains`, except discs that would
    split the space into more pieces. Stations of one kind (a row of docks) are cut out
    together, their discs joined into one band if that splits nothing, else as they are, else
    one by one; a row's deeper discs that split the space fall back to `radius`."""
    lines = shapely.multilinestrings(chains) if chains else shapely.MultiLineString()
    pieces = _pieces(space)
    kept = space
    deeper = deeper or {}
    for kind in sorted({mark.kind for mark in stations}):
        marks = sorted((m for m in stations if m.kind == kind), key=lambda m: m.name)
        sizes = [max(radius, deeper.get(m.name, 0.0)) for m in marks]
        if any(size > radius for size in sizes):
            deep = _discs(marks, sizes, lines)
            trial = kept.difference(_band(deep)) if deep else kept
            if _pieces(trial) <= pieces:
                kept = trial
        kept = _cut_out(kept, _discs(marks, [radius] * len(marks), lines), pieces)
    return kept


def _discs(marks: list[StationMark], sizes: list[float], lines: BaseGeometry) -> list[BaseGeometry]:
    """Discs of `sizes` round the stations closer than that to the corridor centres."""
    return [
        Point(mark.x, mark.y).buffer(size)
        for mark, size in zip(marks, sizes, strict=True)
        if lines.distance(Point(mark.x, mark.y)) < size
    ]


def _cut_out(space: BaseGeometry, discs: list[BaseGeometry], pieces: int) -> BaseGeometry:
    if not discs:
        return space
    together = shapely.union_all(discs)
    for cut in (_band(discs), together):
        trial = space.difference(cut)
        if _pieces(trial) <= pieces:
            return trial
    for disc in discs:
        trial = space.difference(disc)
        if _pieces(trial) <= pieces:
            space = trial
    return space


def _band(discs: list[BaseGeometry]) -> BaseGeometry:
    hulls = [
        one.union(two).convex_hull
        for i, one in enumerate(discs)
        for two in discs[i + 1 :]
        if one.distance(two) < BAND_GAP_M
    ]
    return shapely.union_all([*discs, *hulls])


def _pieces(space: BaseGeometry) -> int:
    return sum(1 for part in shapely.get_parts(space) if part.area >= MIN_PART_M2)
