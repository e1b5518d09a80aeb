"""A picture of a floorplan and its lane graph, for people checking a map.

Walls and obstacles are filled grey, lanes coloured by capacity (legend), junctions as small
dots, stations as labelled markers coloured by kind. Uses matplotlib's Agg backend, so it
works without a display.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import shapely  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from shapely.geometry import LineString  # noqa: E402
from shapely.geometry.base import BaseGeometry  # noqa: E402

from warehouse.mapfile import MapBundle  # noqa: E402
from warehouse.model import NodeKind, Point  # noqa: E402

_STATION_STYLE = {
    NodeKind.LOADING: ("s", "tab:green", "loading"),
    NodeKind.UNLOADING: ("D", "tab:red", "truck"),
    NodeKind.DOCK: ("^", "tab:blue", "dock"),
}
_CAPACITY_COLOURS = ["#e6550d", "#fdae6b", "#74c476", "#31a354", "#006d2c"]


def render_png(bundle: MapBundle, out: Path) -> None:
    """Write `out` (PNG) showing `bundle`'s floorplan and lane graph."""
    plan, warehouse = bundle.floorplan, bundle.warehouse
    minx, miny, maxx, maxy = plan.floor.bounds
    width = 14.0
    height = max(4.0, width * (maxy - miny) / max(maxx - minx, 1e-9))
    fig, ax = plt.subplots(figsize=(width, min(height, 14.0)), dpi=110)
    try:
        _fill(ax, plan.floor, "#f7f7f7", "#444444")
        _fill(ax, plan.obstacles.intersection(plan.floor.envelope), "#9e9e9e", "#555555")
        handles = _draw_lanes(ax, bundle)
        _draw_nodes(ax, bundle)
        ax.set_aspect("equal")
        pad = 1.0
        ax.set_xlim(minx - pad, maxx + pad)
        ax.set_ylim(miny - pad, maxy + pad)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(
            f"{warehouse.name}: {len(warehouse.nodes)} nodes, {len(warehouse.lanes)} lanes"
        )
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
        fig.tight_layout()
        fig.savefig(out, format="png")
    finally:
        plt.close(fig)


def _fill(ax: Axes, geom: BaseGeometry, face: str, edge: str) -> None:
    for polygon in shapely.get_parts(geom):
        if polygon.geom_type != "Polygon" or polygon.is_empty:
            continue
        x, y = polygon.exterior.xy
        ax.fill(x, y, facecolor=face, edgecolor=edge, linewidth=0.8, zorder=1)
        for ring in polygon.interiors:
            hx, hy = ring.xy
            ax.fill(hx, hy, facecolor="white", edgecolor=edge, linewidth=0.8, zorder=1)


def _capacity_colour(capacity: int) -> str:
    return _CAPACITY_COLOURS[min(capacity, len(_CAPACITY_COLOURS)) - 1]


def _draw_lanes(ax: Axes, bundle: MapBundle) -> list[Line2D]:
    capacities = sorted({lane.capacity for lane in bundle.warehouse.lanes.values()})
    for lane in bundle.warehouse.lanes.values():
        xs, ys = zip(*lane.geometry, strict=True)
        ax.plot(xs, ys, color=_capacity_colour(lane.capacity), linewidth=2.2, zorder=2)
        if lane.oneway:
            _draw_direction(ax, lane.geometry)
    labels: dict[str, str] = {}
    for capacity in capacities:
        labels.setdefault(_capacity_label(capacity), _capacity_colour(capacity))
    handles = [
        Line2D([], [], color=colour, linewidth=2.5, label=label) for label, colour in labels.items()
    ]
    for marker, colour, label in _STATION_STYLE.values():
        handles.append(Line2D([], [], marker=marker, color=colour, linestyle="", label=label))
    handles.append(
        Line2D([], [], marker="o", color="black", linestyle="", markersize=3, label="junction")
    )
    if any(lane.oneway for lane in bundle.warehouse.lanes.values()):
        handles.append(
            Line2D([], [], marker=">", color="black", linestyle="", label="one-way, this way")
        )
    return handles


def _draw_direction(ax: Axes, geometry: tuple[Point, ...]) -> None:
    """An arrowhead halfway along a one-way lane, pointing the way it is driven (a to b)."""
    line = LineString(geometry)
    middle = line.length / 2
    step = min(0.3, middle)
    tail, head = line.interpolate(middle - step), line.interpolate(middle + step)
    ax.annotate(
        "",
        xy=(head.x, head.y),
        xytext=(tail.x, tail.y),
        arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 1.0, "mutation_scale": 14},
        zorder=3,
    )


def _capacity_label(capacity: int) -> str:
    if capacity >= len(_CAPACITY_COLOURS):
        return f"capacity >= {len(_CAPACITY_COLOURS)}"
    return f"capacity {capacity}"


def _draw_nodes(ax: Axes, bundle: MapBundle) -> None:
    for node in bundle.warehouse.nodes.values():
        if node.kind == NodeKind.INTERSECTION:
            ax.plot(node.x, node.y, "o", color="black", markersize=3, zorder=3)
            continue
        marker, colour, _ = _STATION_STYLE[node.kind]
        ax.plot(node.x, node.y, marker, color=colour, markersize=8, zorder=4)
        ax.annotate(
            node.id,
            (node.x, node.y),
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=8,
            zorder=5,
            bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "alpha": 0.8, "lw": 0},
        )
