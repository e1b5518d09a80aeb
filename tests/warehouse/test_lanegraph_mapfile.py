"""`load_map`: one build per file version, shared by everyone who loads the map."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from loadmaster.cli import main
from warehouse.mapfile import load_map

MAPS = Path(__file__).resolve().parents[2] / "maps"


def test_same_file_is_built_once() -> None:
    assert load_map(MAPS / "vmac2011.mif") is load_map(MAPS / "vmac2011.mif")


def test_changed_file_is_read_again(tmp_path: Path) -> None:
    for suffix in (".mif", ".mid"):
        shutil.copy(MAPS / f"vmac2011{suffix}", tmp_path / f"plan{suffix}")
    first = load_map(tmp_path / "plan.mif")
    stat = (tmp_path / "plan.mif").stat()
    os.utime(tmp_path / "plan.mif", ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    assert load_map(tmp_path / "plan.mif") is not first


def test_station_inside_a_wall_in_a_file_exits_2_naming_the_object(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mif = (MAPS / "vmac2011.mif").read_text().replace("Point 4 0.6", "Point 18 5")
    (tmp_path / "walled.mif").write_text(mif)
    shutil.copy(MAPS / "vmac2011.mid", tmp_path / "walled.mid")
    assert main(["map", str(tmp_path / "walled.mif")]) == 2
    err = capsys.readouterr().err
    assert "walled.mif, object 9: station Dock-1 at (18, 5) is inside a wall" in err
