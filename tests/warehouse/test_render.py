"""The map picture: a PNG a person can open."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.text import Annotation
from shapely.geometry import LineString

from warehouse.mapfile import load_map
from warehouse.render import _draw_lanes, render_png

MAPS = Path(__file__).resolve().parents[2] / "maps"


def test_render_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "vmac.png"
    render_png(load_map(MAPS / "vmac2011.mif"), out)
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    assert len(data) > 20_000


def test_each_one_way_lane_has_an_arrow_the_way_it_is_driven() -> None:
    bundle = load_map(MAPS / "vmac2011.mif")
    one_way = [lane for lane in bundle.warehouse.lanes.values() if lane.oneway]
    assert one_way
    fig, ax = plt.subplots()
    try:
        _draw_lanes(ax, bundle)
        arrows = [text for text in ax.texts if isinstance(text, Annotation) and text.arrow_patch]
        assert len(arrows) == len(one_way)
        for lane in one_way:
            line = LineString(lane.geometry)
            middle = line.interpolate(line.length / 2)
            arrow = min(arrows, key=lambda a: math.dist(a.xy, (middle.x, middle.y)))
            (tail_x, tail_y), (head_x, head_y) = arrow.xyann, arrow.xy
            ahead = line.interpolate(line.length / 2 + 0.1)
            pointing = (head_x - tail_x) * (ahead.x - middle.x) + (head_y - tail_y) * (
                ahead.y - middle.y
            )
            assert pointing > 0, lane.id
    finally:
        plt.close(fig)
