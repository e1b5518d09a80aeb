"""Rows of stations side by side closer than their junctions can be: bays fanned out.

Every station is a leaf with a junction of its own, and junctions along a corridor need
`JUNCTION_GAP_M` (2.35 m) between them. Docks in a row closer than that still fit: their
straight bays fan out from the row's middle, so their junctions are `JUNCTION_GAP_M` apart on a
corridor set back far enough. Two neighbouring bays then lean by different angles, and the
corridors of the two lanes (half the AGV's diagonal plus 5 cm each side, any heading) must not
touch: bays `d` apart may lean at most acos(`BAY_GAP_M` / d). The deepest bay of a row of k
leans sideways by ((k - 1) / 2)(2.35 - d), which sets how far back the corridor must run.
Stations closer than `BAY_GAP_M` cannot both have a bay: parked vehicles turning on the spot
and vehicles on the neighbouring bay would touch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx
import numpy as np

from warehouse.floorplan import StationMark

JUNCTION_GAP_M = 2.35
"""Junctions along a corridor at least this far apart: two right-angle T junctions (zones of
0.77 m) with one AGV (0.76 m) between their zones."""
BAY_GAP_M = 1.12
"""Least centre distance of two bays side by side: two lane corridors of half the AGV's
diagonal plus 5 cm (1.096 m) and 2.4 cm to spare for the polygon approximation."""
MAX_LEAN = math.radians(40)
"""A fanned bay leans at most this far off square (it meets the corridor at 50 degrees)."""
IN_LINE_M = 0.3
"""Stations this close to the line through a row's two ends stand in that row."""


@dataclass(frozen=True)
class Row:
    """Stations in a straight row, closer than `JUNCTION_GAP_M`, in order along it."""

    names: tuple[str, ...]
    spacing_m: float

    @property
    def lean(self) -> float:
        """How far a bay may lean off square here (0 when bays do not fit side by side)."""
        if self.spacing_m < BAY_GAP_M:
            return 0.0
        return min(MAX_LEAN, math.acos(BAY_GAP_M / self.spacing_m))

    @property
    def depth_m(self) -> float:
        """How far from the row the corridor must run for the fanned bays (inf: none fit)."""
        shift = (len(self.names) - 1) / 2 * (JUNCTION_GAP_M - self.spacing_m)
        lean = self.lean
        return shift / math.tan(lean) if lean > 0 else math.inf

    def middle_out(self) -> list[str]:
        """The middle station first, then its neighbours alternately outward: each bay leans
        only as far as its place in the row needs."""
        middle = (len(self.names) - 1) // 2
        order = [self.names[middle]]
        for step in range(1, len(self.names)):
            for index in (middle + step, middle - step):
                if 0 <= index < len(self.names):
                    order.append(self.names[index])
        return order


def tight_rows(stations: tuple[StationMark, ...]) -> list[Row]:
    """Groups of stations chained by neighbours closer than `JUNCTION_GAP_M` that stand in a
    straight line (other crowded groups are left to the bay search)."""
    graph = nx.Graph()
    marks = {mark.name: mark for mark in stations}
    for i, one in enumerate(stations):
        for two in stations[i + 1 :]:
            if math.dist((one.x, one.y), (two.x, two.y)) < JUNCTION_GAP_M:
                graph.add_edge(one.name, two.name)
    rows = []
    for group in sorted(nx.connected_components(graph), key=sorted):
        row = _in_line([marks[name] for name in sorted(group)])
        if row is not None:
            rows.append(row)
    return rows


def _in_line(marks: list[StationMark]) -> Row | None:
    points = np.array([(m.x, m.y) for m in marks])
    gaps = np.linalg.norm(points[:, None] - points[None], axis=2)
    first, last = np.unravel_index(int(np.argmax(gaps)), gaps.shape)
    axis = points[last] - points[first]
    length = float(np.hypot(*axis))
    if length < 1e-9:
        return None  # all in one place: the station checks refuse that
    axis = axis / length
    offsets = points - points[first]
    across = np.abs(offsets[:, 0] * axis[1] - offsets[:, 1] * axis[0])
    if across.max() > IN_LINE_M:
        return None
    along = offsets @ axis
    order = np.argsort(along, kind="stable")
    spacing = float(np.diff(along[order]).min())
    return Row(tuple(marks[i].name for i in order), spacing)
