"""The map picture: a PNG a person can open."""

from __future__ import annotations

from pathlib import Path

from warehouse.mapfile import load_map
from warehouse.render import render_png

MAPS = Path(__file__).resolve().parents[2] / "maps"


def test_render_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "vmac.png"
    render_png(load_map(MAPS / "vmac2011.mif"), out)
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    assert len(data) > 20_000
