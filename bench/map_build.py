"""Time to read and build the lane graph of every map in maps/ (aim: large map under 2 s).

Run `python -m bench.map_build`; prints one JSON object with, per map, the best of a few
builds in seconds (reading the MIF/MID excluded), node and lane counts.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from warehouse.lanegraph import build_warehouse
from warehouse.mif import read_floorplan

MAPS = Path(__file__).resolve().parent.parent / "maps"
REPEATS = 3


def main() -> None:
    results = {}
    for path in sorted(MAPS.glob("*.mif")):
        floorplan = read_floorplan(path)
        times = []
        for _ in range(REPEATS):
            started = time.perf_counter()
            warehouse = build_warehouse(floorplan)
            times.append(time.perf_counter() - started)
        results[path.stem] = {
            "build_s": round(min(times), 4),
            "nodes": len(warehouse.nodes),
            "lanes": len(warehouse.lanes),
        }
    print(json.dumps({"benchmark": "map_build", "repeats": REPEATS, "maps": results}, indent=2))


if __name__ == "__main__":
    main()
