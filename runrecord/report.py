"""`loadmaster report`: an HTML report with plots for one or more run logs.

For each log: a Gantt chart of vehicle states, distance per vehicle, a heat map of where the
scheduler held vehicles, the Table III row and what is needed to reproduce the run. Two or more
logs also get a comparison table and chart. The Table III figures are the run's own metrics
(its `result` line); a log without one (a live run) gets figures computed from its records,
with the supervisor's definitions, and the report says so.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

from runrecord import plots
from runrecord.fold import fold
from runrecord.measures import computed_metrics, distance_from_lanes, distance_from_poses
from runrecord.page import RunPage, render_page
from runrecord.reader import RunLog, read_run_log
from runrecord.result import RunResult, status_of
from warehouse.errors import InputError
from warehouse.floorplan import Floorplan
from warehouse.model import Warehouse


class MapLike(Protocol):
    """The part of `warehouse.mapfile.MapBundle` the report draws on."""

    @property
    def floorplan(self) -> Floorplan: ...

    @property
    def warehouse(self) -> Warehouse: ...


MapLoader = Callable[[Path], MapLike]


def load_map_file(path: Path) -> MapLike:
    """The project's map reader, imported on use: only reports that find their map pay for it."""
    from warehouse.mapfile import load_map

    return load_map(path)


def run(args: argparse.Namespace) -> int:
    page = write_report(args.logs, args.out)
    print(f"wrote {page}")
    return 0


def write_report(logs: Sequence[Path], out: Path, load_map: MapLoader = load_map_file) -> Path:
    """Write `out`/report.html and its PNGs; return the HTML path. Bad logs raise InputError."""
    runs = [read_run_log(path) for path in logs]
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(str(out), f"cannot create the report folder: {error}") from None
    labels = _labels(runs)
    pages = [_run_page(i, labels[i], log, out, load_map) for i, log in enumerate(runs)]
    comparison = None
    if len(pages) > 1:
        comparison = "comparison.png"
        plots.comparison_bars(labels, [p.figures for p in pages], out / comparison)
    html = out / "report.html"
    html.write_text(render_page(pages, comparison), encoding="utf-8")
    return html


def _labels(runs: Sequence[RunLog]) -> list[str]:
    stems = [log.path.stem for log in runs]
    return [
        stem if stems.count(stem) == 1 else str(log.path)
        for stem, log in zip(stems, runs, strict=True)
    ]


def _run_page(index: int, label: str, log: RunLog, out: Path, load_map: MapLoader) -> RunPage:
    timeline = fold(log.records, log.end_s, str(log.path))
    bundle, map_note = _find_map(log, load_map)
    notes = [map_note] if map_note else []
    if bundle is not None:
        distance, distance_source = distance_from_lanes(log, timeline, bundle.warehouse), "lanes"
    else:
        distance, distance_source = distance_from_poses(log, timeline), "poses"
    computed = computed_metrics(timeline, distance, log.end_s)
    if log.result is not None and "throughput_pallets_per_hour" in log.result:
        figures = {key: float(value) for key, value in computed.items()}
        source = "were computed from the records (a lifelong run's result has no makespan)"
        notes.append(_lifelong_note(log.result))
    elif log.result is not None:
        written: Mapping[str, Any] = log.result
        # a log written before a figure existed has the records' value for it
        figures = {key: float(written.get(key, computed[key])) for key in computed}
        source = "are the run's own metrics (its result line)"
        notes += _disagreements(figures, computed, distance_source)
        notes += _status(log.result)
    else:
        figures = {key: float(value) for key, value in computed.items()}
        source = f"were computed from the records (no result line; distance from {distance_source})"
        notes.append("The log has no result line (a live or unfinished run).")
    prefix = f"run{index}"
    plot_files = [
        ("Vehicle states over time", f"{prefix}-gantt.png"),
        ("Distance per vehicle", f"{prefix}-distance.png"),
        ("Throughput over time", f"{prefix}-throughput.png"),
    ]
    plots.gantt(timeline, figures["makespan_s"], label, out / plot_files[0][1])
    plots.distance_bars(distance, distance_source, label, out / plot_files[1][1])
    plots.throughput(timeline.deliveries, log.end_s, label, out / plot_files[2][1])
    if bundle is not None:
        plot_files.append(("Where vehicles were held", f"{prefix}-held.png"))
        plots.held_heat_map(
            bundle.floorplan, bundle.warehouse, timeline, label, out / plot_files[3][1]
        )
    held_top = sorted(timeline.held_at_node.items(), key=lambda kv: -kv[1])[:10]
    return RunPage(
        index=index,
        label=label,
        log_path=str(log.path),
        figures=figures,
        figures_source=source,
        pallets_ordered=_pallets_ordered(log),
        reproduce=_reproduce(log),
        held_top=[(node, seconds) for node, seconds in held_top if seconds > 0],
        plots=plot_files,
        notes=notes,
    )


def _lifelong_note(result: Mapping[str, Any]) -> str:
    return (
        f"Lifelong run to {result.get('horizon_s')} s (warm-up {result.get('warmup_s')} s): "
        f"{result['throughput_pallets_per_hour']} pallets/h, order lead time p50 "
        f"{result.get('lead_time_p50_s')} s, p95 {result.get('lead_time_p95_s')} s, "
        f"utilisation {result.get('utilisation_pct')} %."
    )


def _disagreements(
    figures: dict[str, float], computed: dict[str, float], distance_source: str
) -> list[str]:
    """A check on the log: its records should reproduce its result line to the rounding."""
    keys = [key for key in computed if key != "distance_m" or distance_source == "lanes"]
    return [
        f"The records give {key} = {computed[key]}, the result line {figures[key]}."
        for key in keys
        if abs(computed[key] - figures[key]) > 0.011
    ]


def _status(result: RunResult) -> list[str]:
    needed = ("deadlock", "collisions", "safety_violations", "order_violations", "pallets_ordered")
    if not all(key in result for key in needed):
        return []
    detail = f" ({result['deadlock_detail']})" if result.get("deadlock_detail") else ""
    return [f"Run status: {status_of(result)}{detail}."]


def _find_map(log: RunLog, load_map: MapLoader) -> tuple[MapLike | None, str]:
    """The run's map, looked up as written in the header, then next to the log."""
    named = log.header.get("map")
    if not isinstance(named, str) or not named:
        return None, "The header names no map: distance from poses, no heat map."
    path = Path(named)
    if not path.is_absolute() and not path.exists():
        path = log.path.parent / path
    try:
        return load_map(path), ""
    except (InputError, OSError) as error:
        return None, f"Map unavailable ({error}): distance from poses, no heat map."


def _pallets_ordered(log: RunLog) -> int | None:
    if log.result is not None and isinstance(log.result.get("pallets_ordered"), int):
        return int(log.result["pallets_ordered"])
    added = [r.data.get("groups") for r in log.records if r.kind == "OrderAdded"]
    if not added:
        return None
    return sum(len(group) for groups in added if isinstance(groups, list) for group in groups)


def _reproduce(log: RunLog) -> dict[str, Any]:
    """Strategy, policy, seed, map, orders: from the result line, else from the header."""
    source: Mapping[str, Any] = log.result or {}
    config = log.header.get("config")
    supervisor = config.get("supervisor", {}) if isinstance(config, dict) else {}
    keys = ("planner", "policy", "seed")
    values = {key: source.get(key, supervisor.get(key, "-")) for key in keys}
    for key in ("map", "orders", "vehicles"):
        values[key] = source.get(key, log.header.get(key, "-"))
    values["source"] = log.header.get("source", "-")
    return values
