"""The report's PNG plots: vehicle-state Gantt chart, distance per vehicle, held-time heat map
on the floorplan, and the comparison of several runs. Matplotlib's Agg backend: no display.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import shapely  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from shapely.geometry.base import BaseGeometry  # noqa: E402

from runrecord.fold import Timeline  # noqa: E402
from server.core.supervisor import Phase  # noqa: E402
from warehouse.floorplan import Floorplan  # noqa: E402
from warehouse.model import Warehouse  # noqa: E402

HELD = "held"
"""The Gantt chart's bar for time held by the scheduler, whatever the phase."""
COLOURS = {
    Phase.PARKED: "#bdbdbd",
    Phase.TO_PICKUP: "#6baed6",
    Phase.LOADING: "#74c476",
    Phase.TO_DROP: "#08519c",
    Phase.WAITING_TO_DROP: "#fdae6b",
    Phase.UNLOADING: "#9e9ac8",
    Phase.HOMING: "#c6dbef",
    HELD: "#e6550d",
}
_LABELS = {
    Phase.PARKED: "parked (idle)",
    Phase.TO_PICKUP: "to pickup (empty)",
    Phase.LOADING: "loading (waiting/lifting)",
    Phase.TO_DROP: "to drop (carrying a pallet)",
    Phase.WAITING_TO_DROP: "waiting with a pallet for an earlier stop",
    Phase.UNLOADING: "unloading at truck",
    Phase.HOMING: "homing (empty, no mission)",
    HELD: "held by scheduler",
}
_DPI = 100


def _save(fig: Figure, out: Path) -> None:
    try:
        fig.tight_layout()
        fig.savefig(out, format="png", dpi=_DPI)
    finally:
        plt.close(fig)


def gantt(timeline: Timeline, makespan_s: float, title: str, out: Path) -> None:
    """One row per vehicle, coloured by phase (held time on top); a dashed line at the last
    delivery."""
    rows = list(timeline.vehicles)
    fig, ax = plt.subplots(figsize=(12, min(20.0, 1.6 + 0.45 * len(rows))))
    bars: dict[tuple[str, str], list[tuple[float, float]]] = defaultdict(list)
    for span in timeline.spans:
        shown = HELD if span.held else span.phase
        bars[(span.vehicle, shown)].append((span.start, span.end - span.start))
    for index, vehicle in enumerate(rows):
        for shown in COLOURS:
            if bars.get((vehicle, shown)):
                ax.broken_barh(
                    bars[(vehicle, shown)], (index - 0.4, 0.8), facecolors=COLOURS[shown]
                )
    ax.axvline(makespan_s, color="black", linestyle="--", linewidth=1)
    ax.set_yticks(range(len(rows)), rows)
    ax.set_ylim(max(len(rows), 1) - 0.5, -0.5)
    ax.set_xlim(left=0)
    ax.set_xlabel("simulation time (s)")
    ax.set_ylabel("vehicle")
    ax.set_title(f"{title}: vehicle phases over time (dashed: last delivery)")
    handles = [Patch(color=colour, label=_LABELS[shown]) for shown, colour in COLOURS.items()]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    _save(fig, out)


def throughput(deliveries: Sequence[float], end_s: float, title: str, out: Path) -> None:
    """Pallets delivered so far, and the rate over the trailing window: a lifelong run's
    steady state (or its drift) is seen at a glance."""
    times = sorted(deliveries)
    window = max(60.0, min(3600.0, end_s / 10))
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.step([0.0, *times, end_s], [0, *range(1, len(times) + 1), len(times)], where="post")
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("pallets delivered")
    rate = ax.twinx()
    grid = [end_s * k / 200 for k in range(201)]
    per_hour = [
        3600.0 * sum(1 for d in times if t - window < d <= t) / window if t >= window else None
        for t in grid
    ]
    rate.plot(grid, [math.nan if r is None else r for r in per_hour], color="#e6550d")
    rate.set_ylabel(f"pallets/h (last {window:.0f} s)", color="#e6550d")
    ax.set_title(f"{title}: throughput")
    _save(fig, out)


def distance_bars(distance: Mapping[str, float], source: str, title: str, out: Path) -> None:
    """Metres per vehicle; `source` says how they were measured (lanes or poses)."""
    vehicles = list(distance)
    fig, ax = plt.subplots(figsize=(max(5.0, 0.7 * len(vehicles) + 2), 4))
    bars = ax.bar(vehicles, [distance[v] for v in vehicles], color="#3182bd")
    ax.bar_label(bars, fmt="%.0f", fontsize=8)
    ax.set_xlabel("vehicle")
    ax.set_ylabel("distance (m)")
    ax.set_title(f"{title}: distance per vehicle (from {source})")
    if len(vehicles) > 8:
        ax.tick_params(axis="x", labelrotation=90)
    _save(fig, out)


def held_heat_map(
    floorplan: Floorplan, warehouse: Warehouse, timeline: Timeline, title: str, out: Path
) -> None:
    """Walls grey; lanes and nodes coloured by seconds vehicles were held on/in front of them."""
    minx, miny, maxx, maxy = floorplan.floor.bounds
    width = 12.0
    height = min(12.0, max(4.0, width * (maxy - miny) / max(maxx - minx, 1e-9)))
    fig, ax = plt.subplots(figsize=(width, height))
    _fill(ax, floorplan.floor, "#fafafa")
    _fill(ax, floorplan.obstacles, "#9e9e9e")
    peak = max([*timeline.held_at_node.values(), *timeline.held_on_lane.values(), 1.0])
    norm = Normalize(0.0, peak)
    cmap = plt.get_cmap("YlOrRd")
    for lane in warehouse.lanes.values():
        held = timeline.held_on_lane.get(lane.id, 0.0)
        xs, ys = zip(*lane.geometry, strict=True)
        colour = cmap(norm(held)) if held > 0 else "#d0d0d0"
        ax.plot(xs, ys, color=colour, linewidth=4 if held > 0 else 1.5, zorder=2)
    for node in warehouse.nodes.values():
        held = timeline.held_at_node.get(node.id, 0.0)
        if held > 0:
            size = 40 + 260 * held / peak
            ax.scatter(
                [node.x],
                [node.y],
                s=size,
                color=cmap(norm(held)),
                edgecolors="black",
                linewidths=0.6,
                zorder=4,
            )
        else:
            ax.plot(node.x, node.y, "o", color="#808080", markersize=2.5, zorder=3)
        if node.is_station:
            ax.annotate(
                node.id,
                (node.x, node.y),
                xytext=(3, -9),
                textcoords="offset points",
                fontsize=7,
                color="#555555",
                zorder=5,
            )
    _label_worst(ax, warehouse, timeline.held_at_node)
    fig.colorbar(ScalarMappable(norm, cmap), ax=ax, label="held time (s)", shrink=0.8)
    ax.set_aspect("equal")
    ax.set_xlim(minx - 1, maxx + 1)
    ax.set_ylim(miny - 1, maxy + 1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{title}: where vehicles were held (node discs, lane colour)")
    _save(fig, out)


def _label_worst(ax: Axes, warehouse: Warehouse, held: Mapping[str, float]) -> None:
    for node_id, seconds in sorted(held.items(), key=lambda kv: -kv[1])[:5]:
        node = warehouse.nodes.get(node_id)
        if node is None or seconds <= 0:
            continue
        ax.annotate(
            f"{node_id}: {seconds:.0f} s",
            (node.x, node.y),
            xytext=(6, 6),
            textcoords="offset points",
            fontsize=8,
            zorder=5,
            bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "alpha": 0.85, "lw": 0},
        )


def _fill(ax: Axes, geom: BaseGeometry, face: str) -> None:
    for polygon in shapely.get_parts(geom):
        if polygon.geom_type != "Polygon" or polygon.is_empty:
            continue
        ax.fill(*polygon.exterior.xy, facecolor=face, edgecolor="#555555", linewidth=0.8, zorder=1)
        for ring in polygon.interiors:
            ax.fill(*ring.xy, facecolor="white", edgecolor="#555555", linewidth=0.8, zorder=1)


def comparison_bars(labels: Sequence[str], rows: Sequence[Mapping[str, float]], out: Path) -> None:
    """Makespan, idle % and waiting % side by side, one bar per run in each group."""
    metrics = (
        ("makespan_s", "makespan (s)"),
        ("idle_pct", "idle (%)"),
        ("waiting_pct", "waiting (%)"),
    )
    fig, axes = plt.subplots(1, 3, figsize=(max(10.0, 1.2 * len(labels) * 3), 4.2))
    colours = plt.get_cmap("tab10")
    for ax, (key, name) in zip(axes, metrics, strict=True):
        bars = ax.bar(
            range(len(labels)),
            [row[key] for row in rows],
            color=[colours(i % 10) for i in range(len(labels))],
        )
        ax.bar_label(bars, fmt="%.1f", fontsize=8)
        ax.set_title(name)
        ax.set_ylabel(name)
        ax.set_xticks(range(len(labels)), [str(i + 1) for i in range(len(labels))])
        ax.set_xlabel("run")
    handles = [
        Patch(color=colours(i % 10), label=f"{i + 1}: {label}") for i, label in enumerate(labels)
    ]
    fig.legend(
        handles=handles,
        loc="lower center",
        ncol=min(4, len(labels)),
        fontsize=9,
        bbox_to_anchor=(0.5, 0.0),
    )
    fig.suptitle("Runs compared: makespan, idle and waiting")
    fig.tight_layout(rect=(0, 0.08 + 0.05 * ((len(labels) - 1) // 4), 1, 1))
    try:
        fig.savefig(out, format="png", dpi=_DPI)
    finally:
        plt.close(fig)
