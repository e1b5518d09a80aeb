"""`loadmaster map`: figures printed, files written, bad input -> exit 2 and one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from loadmaster.cli import main
from warehouse.model import Warehouse

MAPS = Path(__file__).resolve().parents[2] / "maps"


def test_map_prints_a_readable_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["map", str(MAPS / "vmac2011.mif")]) == 0
    out = capsys.readouterr().out
    assert "all stations reachable from every dock  yes" in out
    assert "normalised mean shortest path" in out


def test_map_json_writes_png_and_geojson(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png, geojson = tmp_path / "m.png", tmp_path / "m.geojson"
    args = ["map", str(MAPS / "narrow.mif"), "--json", "--png", str(png), "--geojson", str(geojson)]
    assert main(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["all_stations_reachable_from_every_dock"] is True
    assert png.read_bytes().startswith(b"\x89PNG")
    warehouse = Warehouse.from_geojson(json.loads(geojson.read_text()))
    assert len(warehouse.lanes) == report["lanes"]


@pytest.mark.parametrize("content", ["not a map\n", ""])
def test_bad_map_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str
) -> None:
    path = tmp_path / "bad.mif"
    path.write_text(content)
    assert main(["map", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.mif" in err and "Traceback" not in err


def test_missing_map_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["map", str(tmp_path / "none.mif")]) == 2
    assert "none.mif: no such file" in capsys.readouterr().err


def test_unwritable_png_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "missing-dir" / "m.png"
    assert main(["map", str(MAPS / "vmac2011.mif"), "--png", str(out)]) == 2
    assert "cannot write" in capsys.readouterr().err
