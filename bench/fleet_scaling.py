"""Makespan against fleet size, beside the interference-free bound, and where the time went.

`python -m bench.fleet_scaling [--sizes 4 8 16 32] [--order-seed 0] [--hall-seed 25]
[--stops 3] [--large-only] [--preset default]` prints JSON. Two maps: maps/large (16 docks,
loading stations A-F, four trucks) and one generated hall (`warehouse.generator`, seed
`--hall-seed` drawn with `HALL_OPTIONS`: 150 m long, 34 docks, four loading stations, four
trucks). On both, the same shape of orders: every truck gets twelve pallets (48 in all) in
`--stops` stops of equal size (three of four by default; one stop is the same work without a
loading order), the types drawn with `--order-seed` from the map's loading stations; a fleet
larger than the map's docks is skipped.

Each run gives makespan, waiting and idle (the paper's definitions), the interference-free
bound (`warehousim.bounds`: work, loading-order chain, longest mission) and the gap to it, and
from the run log: fleet seconds in each vehicle phase (not held) and held, up to the makespan
(`runrecord.fold`), held seconds by cause (the scheduler's Hold reasons with the
vehicle and lane names taken out), per truck the seconds between one stop group's last drop
and the next one's first, and the nodes and lanes where vehicles were held longest.
"""

from __future__ import annotations

import argparse
import json
import random
import re
import tempfile
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from runrecord.fold import fold
from runrecord.reader import RunLog, read_run_log
from server.core.settings import Settings, preset_settings
from server.core.supervisor import Phase
from warehouse.assets import maps_dir
from warehouse.generator import HallOptions, generate_hall
from warehouse.mapfile import load_map
from warehouse.mif_writer import write_mif
from warehouse.orders import Stop, TruckOrder, order_to_xml
from warehousim.runner import run_simulation

SIZES = (4, 8, 16, 32)
PALLETS_PER_TRUCK = 12
HALL_OPTIONS = HallOptions(
    length_m=(120.0, 150.0),
    width_m=(40.0, 60.0),
    max_docks=40,
    max_loading=4,
    max_trucks=4,
)
"""Halls long enough for a row of 32 docks or more (seed 25: 34 docks, 4 loading, 4 trucks)."""
_NAMES = re.compile(r"\b(agv-\d+|l\d+|n\d+|[A-Za-z]+-\d+)\b")
_LISTS = re.compile(r"\*(, \*)+")


def write_orders(map_path: Path, seed: int, directory: Path, stops: int = 3) -> list[Path]:
    """Twelve pallets in `stops` stops of equal size for every truck of the map, types drawn
    with `seed`."""
    warehouse = load_map(map_path).warehouse
    rng = random.Random(seed)
    kinds = sorted({n.pallet for n in warehouse.loading_stations if n.pallet})
    paths = []
    for truck in warehouse.trucks:
        drawn = []
        for _ in range(stops):
            counts: dict[str, int] = defaultdict(int)
            for _ in range(PALLETS_PER_TRUCK // stops):
                counts[rng.choice(kinds)] += 1
            drawn.append(Stop(pallets=dict(counts)))
        order = TruckOrder(id=f"{truck.id}-{seed}", truck=truck.id, stops=drawn)
        path = directory / f"{order.id}.xml"
        path.write_bytes(order_to_xml(order))
        paths.append(path)
    return paths


def write_hall(seed: int, directory: Path) -> Path:
    """The generated hall of `seed` as MIF/MID (its own random orders are not used)."""
    hall = generate_hall(seed, HALL_OPTIONS)
    return write_mif(hall.drawing, directory / hall.drawing.name, hall.units, hall.convention)


def held_by_cause(log: RunLog) -> dict[str, float]:
    """Fleet seconds held, by the reason of the Hold that started each stretch (names of
    vehicles, lanes and nodes replaced by `*`); a stretch ends at the vehicle's next Hold,
    Proceed or Parked."""
    since: dict[str, tuple[float, str]] = {}
    held: dict[str, float] = defaultdict(float)
    for record in log.records:
        vehicle = record.data.get("vehicle")
        if record.kind not in ("Hold", "Proceed", "Parked") or not isinstance(vehicle, str):
            continue
        if vehicle in since:
            start, cause = since.pop(vehicle)
            held[cause] += record.t - start
        if record.kind == "Hold":
            reason = _NAMES.sub("*", str(record.data.get("reason", "")))
            since[vehicle] = (record.t, _LISTS.sub("*", reason))
    for start, cause in since.values():
        held[cause] += log.end_s - start
    return {cause: round(s, 1) for cause, s in sorted(held.items(), key=lambda kv: -kv[1])}


def between_stops(log: RunLog) -> dict[str, list[float]]:
    """Per truck, seconds from the last drop of one stop group to the first drop of the next:
    the time the strict loading order leaves the truck without a pallet."""
    drops: dict[str, dict[int, list[float]]] = defaultdict(lambda: defaultdict(list))
    for record in log.records:
        if record.kind == "Delivered":
            drops[str(record.data["truck"])][int(record.data["stop"])].append(record.t)
    gaps = {}
    for truck, stops in sorted(drops.items()):
        order = sorted(stops, reverse=True)  # the last stop is loaded first
        gaps[truck] = [
            round(min(stops[later]) - max(stops[earlier]), 1)
            for earlier, later in zip(order, order[1:], strict=False)
        ]
    return gaps


def _top(seconds: dict[str, float], count: int = 5) -> dict[str, float]:
    ranked = sorted(seconds.items(), key=lambda kv: -kv[1])[:count]
    return {name: round(s, 1) for name, s in ranked}


def one_run(
    map_path: Path, orders: list[Path], vehicles: int, settings: Settings
) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        log_path = Path(tmp) / "run.jsonl"
        with open(log_path, "w", encoding="utf-8") as log:
            result = run_simulation(map_path, orders, vehicles=vehicles, log=log, settings=settings)
        log_data = read_run_log(log_path)
    timeline = fold(log_data.records, log_data.end_s, str(log_path))
    makespan = result["makespan_s"]
    by_phase = {str(p): timeline.time_in(p, makespan) for p in Phase}
    return {
        "vehicles": vehicles,
        "makespan_s": makespan,
        "waiting_pct": result["waiting_pct"],
        "idle_pct": result["idle_pct"],
        "bound_s": result["lower_bound_s"],
        "gap_to_bound_pct": result["gap_to_lower_bound_pct"],
        "bounds": result["bounds"],
        "clean": result["pallets_delivered"] == result["pallets_ordered"]
        and not result["deadlock"]
        and not result["safety_violations"],
        "fleet_s_by_phase": {
            **{phase: round(seconds, 1) for phase, seconds in by_phase.items()},
            "held": round(timeline.time_in(None, makespan, held=True), 1),
        },
        "held_s_by_cause": held_by_cause(log_data),
        "between_stops_s": between_stops(log_data),
        "held_s_at_node": _top(timeline.held_at_node),
        "held_s_on_lane": _top(timeline.held_on_lane),
        "moves_held": result["moves_held"],
        "wall_s": result["wall_s"],
    }


def scaling(
    label: str,
    map_path: Path,
    sizes: Sequence[int],
    order_seed: int,
    stops: int,
    settings: Settings,
) -> dict[str, Any]:
    docks = len(load_map(map_path).warehouse.docks)
    with tempfile.TemporaryDirectory() as tmp:
        orders = write_orders(map_path, order_seed, Path(tmp), stops)
        rows = [one_run(map_path, orders, n, settings) for n in sizes if n <= docks]
    return {
        "map": label,
        "docks": docks,
        "pallets": len(orders) * (PALLETS_PER_TRUCK // stops) * stops,
        "stops_per_truck": stops,
        "skipped_sizes": [n for n in sizes if n > docks],
        "runs": rows,
    }


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--order-seed", type=int, default=0)
    parser.add_argument("--hall-seed", type=int, default=25)
    parser.add_argument(
        "--stops", type=int, default=3, choices=(1, 2, 3, 4, 6), help="stops per truck (12 pallets)"
    )
    parser.add_argument("--large-only", action="store_true", help="skip the generated hall")
    parser.add_argument("--preset", default="default")
    args = parser.parse_args(argv)
    settings = preset_settings(args.preset)
    runs = (args.sizes, args.order_seed, args.stops, settings)
    maps = [scaling("maps/large", maps_dir() / "large.mif", *runs)]
    if not args.large_only:
        with tempfile.TemporaryDirectory() as tmp:
            hall = write_hall(args.hall_seed, Path(tmp))
            maps.append(scaling(f"hall-{args.hall_seed}", hall, *runs))
    report = {
        "benchmark": "fleet_scaling",
        "order_seed": args.order_seed,
        "settings": settings.recorded(),
        "maps": maps,
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
