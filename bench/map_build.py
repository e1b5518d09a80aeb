"""Time to read and build the lane graph of the maps in maps/ and of generated 150 m halls.

Run `python -m bench.map_build [--halls N] [--hall-seed S] [--repeats R] [--profile K]`;
prints one JSON object. Per map: `build_s` (the best of `--repeats` runs of what `load_map`
does: read the MIF/MID, build the lane graph, lay out its one-way lanes; the issue's target is
a 150 x 60 m hall under 2 s), the three steps apart (`read_s`, `graph_s`, `layout_s`), the
process CPU seconds of that run (`cpu_s`: steadier than wall time on a shared machine), node
and lane counts. The halls are `--halls` generated halls (`warehouse.generator`, seeds from
`--hall-seed`) 150 m long and 55-60 m wide, written in the generator's random units and MIF
convention; a hall the builder refuses is listed with its reason. `halls` gives the median
and max of their `build_s` and `cpu_s`. With `--profile K`, one more build of every map under
cProfile gives the `K` warehouse functions with the most cumulative time and the `K` functions
(GEOS calls included) with the most time of their own: where the time goes.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import pstats
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from warehouse.drawn import drawn_two_way
from warehouse.errors import MapError
from warehouse.generator import HallOptions, generate_hall, write_hall
from warehouse.lanegraph import build_warehouse
from warehouse.mif import read_floorplan
from warehouse.oneway import LaneLayout, lay_out

MAPS = Path(__file__).resolve().parent.parent / "maps"
HALL_OPTIONS = HallOptions(
    length_m=(150.0, 150.0), width_m=(55.0, 60.0), max_docks=40, max_loading=4, max_trucks=4
)
"""The issue's hall: 150 m long, about 60 m wide, a long row of docks."""


def build_once(path: Path) -> dict[str, Any]:
    """Seconds for each step `load_map` takes on `path` (uncached), and the graph's size."""
    cpu = time.process_time()
    started = time.perf_counter()
    floorplan = read_floorplan(path)
    read = time.perf_counter()
    built = build_warehouse(floorplan)
    graph = time.perf_counter()
    warehouse = lay_out(built, LaneLayout.ONE_WAY, drawn_two_way(built, floorplan))
    done = time.perf_counter()
    return {
        "build_s": done - started,
        "cpu_s": time.process_time() - cpu,
        "read_s": read - started,
        "graph_s": graph - read,
        "layout_s": done - graph,
        "nodes": len(warehouse.nodes),
        "lanes": len(warehouse.lanes),
    }


def time_map(path: Path, repeats: int) -> dict[str, Any]:
    """The best of `repeats` builds (by `build_s`), or the builder's refusal."""
    try:
        runs = [build_once(path) for _ in range(repeats)]
    except MapError as error:
        return {"refused": error.what}
    best = min(runs, key=lambda run: run["build_s"])
    return {k: round(v, 4) if isinstance(v, float) else v for k, v in best.items()}


def hall_files(count: int, first_seed: int, directory: Path) -> dict[str, Path]:
    """The generated 150 m halls of seeds `first_seed..`, written under `directory`."""
    files = {}
    for seed in range(first_seed, first_seed + count):
        hall = generate_hall(seed, HALL_OPTIONS)
        mif, _orders = write_hall(hall, directory / f"hall-{seed}")
        files[f"hall-{seed} ({hall.units}, {hall.convention})"] = mif
    return files


def profile(paths: list[Path], top: int) -> dict[str, list[dict[str, Any]]]:
    """One build of each of `paths` under cProfile: the `top` warehouse functions by
    cumulative seconds and the `top` functions of any module by their own seconds."""
    profiler = cProfile.Profile()
    for path in paths:
        profiler.enable()
        try:
            build_once(path)
        except MapError:
            pass
        finally:
            profiler.disable()
    stats: dict[Any, Any] = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    rows = [
        {
            "function": f"{_module(file)}:{name}",
            "calls": calls,
            "cumulative_s": round(cumulative, 3),
            "own_s": round(own, 3),
        }
        for (file, _line, name), (_primitive, calls, own, cumulative, _callers) in stats.items()
    ]
    ours = [r for r in rows if r["function"].startswith("warehouse.")]
    return {
        "cumulative": sorted(ours, key=lambda r: -r["cumulative_s"])[1 : top + 1],
        "own": sorted(rows, key=lambda r: -r["own_s"])[:top],
    }


def _module(file: str) -> str:
    """`warehouse.access` for .../warehouse/access.py; built-ins keep their `~` name."""
    parts = Path(file).with_suffix("").parts
    for package in ("warehouse", "shapely", "networkx", "numpy"):
        if package in parts:
            return ".".join(parts[parts.index(package) :])
    return file


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--halls", type=int, default=6, help="generated 150 m halls")
    parser.add_argument("--hall-seed", type=int, default=0, help="first hall seed")
    parser.add_argument("--repeats", type=int, default=3, help="builds per map, best kept")
    parser.add_argument("--profile", type=int, default=0, help="top stages to list (0: none)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        files = {path.stem: path for path in sorted(MAPS.glob("*.mif"))}
        halls = hall_files(args.halls, args.hall_seed, Path(scratch))
        results = {name: time_map(path, args.repeats) for name, path in {**files, **halls}.items()}
        built = [results[name] for name in halls if "build_s" in results[name]]
        wall = [run["build_s"] for run in built]
        cpu = [run["cpu_s"] for run in built]
        report: dict[str, Any] = {
            "benchmark": "map_build",
            "repeats": args.repeats,
            "maps": results,
            "halls": {
                "options": {"length_m": HALL_OPTIONS.length_m, "width_m": HALL_OPTIONS.width_m},
                "built": len(built),
                "of": len(halls),
                "median_build_s": round(statistics.median(wall), 4) if built else None,
                "max_build_s": round(max(wall), 4) if built else None,
                "median_cpu_s": round(statistics.median(cpu), 4) if built else None,
                "max_cpu_s": round(max(cpu), 4) if built else None,
            },
        }
        if args.profile:
            report["profile"] = profile([*files.values(), *halls.values()], args.profile)
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
