"""Build generated warehouses and drive each through WAREHOUSim with a random fleet.

Run `python -m bench.generated --runs N` (`--small` for the property-test halls, `--seed S` for
another series, `--keep DIR` to keep the files). Each run draws a hall (`warehouse.generator`),
writes its MIF/MID and truck orders, builds the lane graph, and if that succeeds simulates the
orders with 2-24 vehicles (never more than the docks). Prints one JSON object: build rate,
refusal reasons, collisions, deadlocks and out-of-order deliveries (all should be 0), detour
factors (lane-graph distance / free-space geodesic between stations; all pairs and the median
over halls of each mission leg's mean), the makespan against the run's interference-free bound,
build times (all halls, and those at least `LARGE_M` long) and run times.
"""

from __future__ import annotations

import argparse
import json
import random
import re
import statistics
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any

from runrecord.result import is_clean
from warehouse.errors import InputError, MapError
from warehouse.generator import SMALL, HallOptions, generate_hall, write_hall
from warehouse.mapfile import load_map
from warehouse.quality import MISSION_LEGS, quality_report
from warehousim.runner import run_simulation

MAX_VEHICLES = 24
LARGE_M = 100.0
"""Halls at least this long (their longer side) are reported apart: the issue's 150 x 60 m hall
should build in under 2 s."""


def run_one(seed: int, options: HallOptions, directory: Path) -> dict[str, Any]:
    """One generated hall, built and simulated; the record bench and tests summarise."""
    hall = generate_hall(seed, options)
    mif, orders = write_hall(hall, directory / f"hall-{seed}")
    record: dict[str, Any] = {"seed": seed, "units": hall.units, "convention": hall.convention}
    try:
        bundle = load_map(mif)
    except MapError as error:
        return {**record, "built": False, "reason": error.what}
    quality = quality_report(bundle)
    minx, miny, maxx, maxy = bundle.floorplan.floor.bounds
    vehicles = random.Random(seed).randint(2, max(2, min(MAX_VEHICLES, hall.docks)))
    vehicles = min(vehicles, len(bundle.warehouse.docks))
    try:
        result = run_simulation(mif, orders, vehicles=vehicles, seed=seed)
    except InputError as error:
        return {**record, "built": True, "sim_error": str(error)}
    return {
        **record,
        "built": True,
        "build_s": round(bundle.build_s, 3),
        "length_m": round(max(maxx - minx, maxy - miny), 1),
        "nodes": quality["nodes"],
        "detour": quality["normalised_mean_shortest_path"],
        "detour_far": quality["normalised_mean_shortest_path_far"],
        "legs": quality["mission_leg_detour"],
        "vehicles": vehicles,
        "pallets": result["pallets_ordered"],
        "delivered": result["pallets_delivered"],
        "collisions": result["collisions"],
        "deadlock": result["deadlock"],
        "out_of_order": result["order_violations"],
        "clean": is_clean(result),
        "makespan_s": result["makespan_s"],
        "over_bound": _ratio(result["makespan_s"], result["lower_bound_s"]),
        "sim_wall_s": result["wall_s"],
    }


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    built = [r for r in records if r["built"]]
    ran = [r for r in built if "clean" in r]
    refused = [r for r in records if not r["built"]]
    return {
        "benchmark": "generated",
        "runs": len(records),
        "built": len(built),
        "build_rate": round(len(built) / len(records), 4) if records else None,
        "refusal_kinds": dict(Counter(_kind(r["reason"]) for r in refused).most_common()),
        "refusals": [{"seed": r["seed"], "reason": r["reason"]} for r in refused],
        "simulated": len(ran),
        "sim_errors": [
            {"seed": r["seed"], "error": r["sim_error"]} for r in built if "sim_error" in r
        ],
        "collisions": sum(r["collisions"] for r in ran),
        "deadlocks": sum(1 for r in ran if r["deadlock"]),
        "out_of_order": sum(r["out_of_order"] for r in ran),
        "unclean_seeds": [r["seed"] for r in ran if not r["clean"]],
        "vehicles": _spread([r["vehicles"] for r in ran]),
        "detour_factor": _spread([r["detour"] for r in ran]),
        "detour_factor_far": _spread(
            [r["detour_far"] for r in ran if r["detour_far"] == r["detour_far"]]
        ),
        "mission_leg_detour_median": {
            leg: round(statistics.median(values), 4)
            for leg in MISSION_LEGS
            if (values := [r["legs"][leg] for r in ran if r["legs"][leg] == r["legs"][leg]])
        },
        "makespan_over_bound": _spread(
            [r["over_bound"] for r in ran if r["over_bound"] is not None], median=True
        ),
        "build_s": _spread([r["build_s"] for r in ran], median=True),
        f"build_s_halls_from_{LARGE_M:.0f}_m": _spread(
            [r["build_s"] for r in ran if r["length_m"] >= LARGE_M], median=True
        ),
        "sim_wall_s": _spread([r["sim_wall_s"] for r in ran]),
    }


def _kind(reason: str) -> str:
    """A refusal without its names and numbers, so equal causes count together."""
    text = re.sub(r"\([^)]*\)", "(..)", reason)
    text = re.sub(r"\b(Dock|Loading|Truck)-\w+", r"\1-*", text)
    return re.sub(r"\d+(\.\d+)?", "#", text)


def _ratio(observed: float, bound: float | None) -> float | None:
    return round(observed / bound, 4) if bound else None


def _spread(values: list[float], median: bool = False) -> dict[str, float] | None:
    if not values:
        return None
    figures = {
        "mean": round(statistics.fmean(values), 4),
        "min": round(min(values), 4),
        "max": round(max(values), 4),
        "count": len(values),
    }
    if median:
        figures["median"] = round(statistics.median(values), 4)
    return figures


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0, help="first seed of the series")
    parser.add_argument("--small", action="store_true", help="small halls (property tests)")
    parser.add_argument("--keep", type=Path, help="write the halls here instead of a temp dir")
    args = parser.parse_args(argv)
    options = SMALL if args.small else HallOptions()
    with tempfile.TemporaryDirectory() as scratch:
        directory = args.keep or Path(scratch)
        records = [run_one(args.seed + i, options, directory) for i in range(args.runs)]
    print(json.dumps(summarise(records), indent=2))


if __name__ == "__main__":
    main()
