"""`loadmaster map`: build a floorplan's lane graph, print its quality figures, write pictures.

Bad input raises `MapError`, also when GEOS fails on the map's geometry while the figures are
measured; `loadmaster.cli` turns it into exit status 2 and one line.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from warehouse.errors import MapError
from warehouse.geometry_errors import geometry_errors
from warehouse.mapfile import load_map
from warehouse.quality import quality_report


def run(args: argparse.Namespace) -> int:
    bundle = load_map(args.map, args.lanes)
    with geometry_errors(str(args.map)):
        report = quality_report(bundle)
    if args.png is not None:
        from warehouse.render import render_png

        _write(args.png, lambda: render_png(bundle, args.png))
    if args.geojson is not None:
        text = json.dumps(bundle.warehouse.to_geojson(), indent=1)
        _write(args.geojson, lambda: Path(args.geojson).write_text(text, encoding="utf-8"))
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


def _write(path: Path, action: Any) -> None:
    try:
        action()
    except OSError as error:
        raise MapError(str(path), f"cannot write: {error.strerror or error}") from None


def format_report(report: dict[str, Any]) -> str:
    """The figures as an aligned two-column table."""
    stations = report["stations"]
    rows = [
        ("map", report["map"]),
        ("nodes", report["nodes"]),
        ("lanes", report["lanes"]),
        ("total lane length", f"{report['total_lane_length_m']:.1f} m"),
        (
            "stations",
            f"{stations['loading']} loading, {stations['unloading']} unloading, "
            f"{stations['dock']} docks",
        ),
        (
            "all stations reachable from every dock",
            "yes" if report["all_stations_reachable_from_every_dock"] else "NO",
        ),
        ("min wall clearance of lanes", f"{report['min_wall_clearance_m']:.3f} m"),
        (
            "normalised mean shortest path",
            f"{report['normalised_mean_shortest_path']:.3f} (lane graph / free-space geodesic)",
        ),
        (
            "  the same, stations >= 15 m apart",
            f"{report['normalised_mean_shortest_path_far']:.3f}",
        ),
        *(
            (f"  on {leg.replace('_', ' ')} legs", f"{ratio:.3f}")
            for leg, ratio in report["mission_leg_detour"].items()
        ),
        ("sharp turns (> 45 deg) on mission legs", f"{100 * report['sharp_turn_share']:.0f} %"),
        ("min distance between unrelated lanes", f"{report['min_lane_separation_m']:.2f} m"),
        ("build time", f"{report['build_s']:.3f} s"),
    ]
    width = max(len(label) for label, _ in rows)
    return "\n".join(f"{label:<{width}}  {value}" for label, value in rows)
