"""Load a map once per process: floorplan plus lane graph, cached by file and mtime.

The supervisor, the simulators and every agent load the same map; the cache makes that one
build. A changed file (new mtime) is read again.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from pathlib import Path

from warehouse.drawn import drawn_two_way
from warehouse.floorplan import Floorplan
from warehouse.geometry_errors import geometry_errors
from warehouse.lanegraph import build_warehouse
from warehouse.mif import read_floorplan
from warehouse.model import Warehouse
from warehouse.oneway import LaneLayout, lay_out


@dataclass(frozen=True)
class MapBundle:
    floorplan: Floorplan
    warehouse: Warehouse
    path: Path
    build_s: float = 0.0  # seconds spent reading the files and building the lane graph


def load_map(path: Path, lanes: LaneLayout = LaneLayout.ONE_WAY) -> MapBundle:
    """The map at `path`, its lanes laid out as `lanes` says (`warehouse.oneway`); raises
    `MapError` (naming the file) if it cannot be used, also when GEOS fails on its geometry
    while the lane graph is built."""
    resolved = Path(path).resolve()
    try:
        mtime = resolved.stat().st_mtime_ns
    except OSError:
        mtime = -1
    return _load(resolved, mtime, str(path), LaneLayout(lanes))


@functools.lru_cache(maxsize=16)
def _load(resolved: Path, mtime_ns: int, shown: str, lanes: LaneLayout) -> MapBundle:
    del mtime_ns  # part of the cache key only
    started = time.perf_counter()
    floorplan = read_floorplan(Path(shown))
    with geometry_errors(shown):
        built = build_warehouse(floorplan)
        warehouse = lay_out(built, lanes, drawn_two_way(built, floorplan))
    return MapBundle(floorplan, warehouse, resolved, time.perf_counter() - started)
