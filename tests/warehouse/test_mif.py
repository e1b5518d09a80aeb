"""Reading MIF/MID floorplans: both conventions, units, and every kind of bad file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from warehouse.errors import MapError
from warehouse.mif import normalise, read_floorplan
from warehouse.model import NodeKind

GDAL_SAMPLES = Path(__file__).resolve().parents[3] / "shared" / "data" / "gdal-mitab"


def write_mif(
    tmp_path: Path,
    columns: list[str],
    objects: list[tuple[str, str]],
    units: str | None = "m",
    name: str = "plan",
    mid_rows: list[str] | None = None,
) -> Path:
    """A MIF/MID pair; each object is (MIF geometry text, MID row text)."""
    header = ["Version 300", 'Charset "Neutral"', 'Delimiter ","']
    if units is not None:
        header.append(f'CoordSys NonEarth Units "{units}" Bounds (-1000, -1000) (100000, 100000)')
    header += [f"Columns {len(columns)}", *(f"  {c} Char(32)" for c in columns), "Data", ""]
    mif = tmp_path / f"{name}.mif"
    mif.write_text("\n".join(header + [geom for geom, _ in objects]) + "\n")
    rows = mid_rows if mid_rows is not None else [row for _, row in objects]
    (tmp_path / f"{name}.mid").write_text("\n".join(rows) + "\n")
    return mif


def rect(x0: float, y0: float, x1: float, y1: float) -> str:
    return f"Region 1\n  5\n{x0} {y0}\n{x1} {y0}\n{x1} {y1}\n{x0} {y1}\n{x0} {y0}"


def nist_hall(scale: float = 1.0) -> list[tuple[str, str]]:
    s = scale
    return [
        (rect(0, 0, 20 * s, 12 * s), '"Room",""'),
        (rect(8 * s, 4 * s, 12 * s, 8 * s), ' "Wall", "Pillar"'),
        (f"Point {2 * s} {2 * s}", '"CSG"," Dock-1 "'),
        (f"Point {2 * s} {10 * s}", '"CSG","loading-a"'),
        (f"Point {18 * s} {6 * s}", '" CSG ","TRUCK-1"'),
        (f"Point {15 * s} {6 * s}", '"CSG","Lamp"'),
    ]


def test_nist_convention_reads_room_walls_and_stations(tmp_path: Path) -> None:
    plan = read_floorplan(write_mif(tmp_path, ["Description", "Name"], nist_hall()))
    assert plan.floor.area == pytest.approx(240)
    assert plan.obstacles.area == pytest.approx(16)
    by_name = {m.name: m for m in plan.stations}
    assert set(by_name) == {"Dock-1", "Loading-a", "Truck-1"}
    assert by_name["Loading-a"].kind == NodeKind.LOADING
    assert by_name["Loading-a"].pallet == "a"
    assert by_name["Truck-1"].kind == NodeKind.UNLOADING
    assert by_name["Dock-1"].object_no == 3


def test_values_lose_stray_spaces_and_quotes() -> None:
    assert normalise(' "CSG"') == "CSG"
    assert normalise(None) == ""


@pytest.mark.parametrize(("units", "scale"), [("cm", 100.0), ("mm", 1000.0), ("ft", 1 / 0.3048)])
def test_coordsys_units_are_converted_to_metres(tmp_path: Path, units: str, scale: float) -> None:
    path = write_mif(tmp_path, ["Description", "Name"], nist_hall(scale), units=units)
    plan = read_floorplan(path)
    assert plan.floor.bounds == pytest.approx((0, 0, 20, 12))
    dock = next(m for m in plan.stations if m.name == "Dock-1")
    assert (dock.x, dock.y) == pytest.approx((2, 2))


def test_our_convention_reads_kinds_pallets_and_lanes(tmp_path: Path) -> None:
    objects = [
        (rect(0, 0, 10, 10), '"floor","",""'),
        ("Line 4 4 6 6", '"wall","",""'),
        (rect(1, 1, 2, 2), '"obstacle","box",""'),
        ("Point 1 9", '"loading","Loading-East","X"'),
        ("Point 9 9", '"loading","Loading-B",""'),
        ("Point 9 1", '"unloading","Truck-7",""'),
        ("Point 5 1", '"dock","Dock-1",""'),
        ("Pline MULTIPLE 2\n  2\n0.5 5\n9.5 5\n  2\n5 0.5\n5 3", '"lane","",""'),
    ]
    plan = read_floorplan(write_mif(tmp_path, ["kind", "name", "pallet"], objects))
    pallets = {m.name: m.pallet for m in plan.stations if m.kind == NodeKind.LOADING}
    assert pallets == {"Loading-East": "X", "Loading-B": "B"}
    assert len(plan.lanes) == 2
    assert plan.obstacles.area == pytest.approx(1 + 0.1 * (2**0.5 * 2 + 0.1), rel=0.05)


def test_unreadable_mif_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "junk.mif"
    path.write_text("this is not MapInfo\n")
    with pytest.raises(MapError, match="junk.mif"):
        read_floorplan(path)


def test_missing_file_is_a_map_error(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="no such file"):
        read_floorplan(tmp_path / "absent.mif")


def test_mid_with_too_few_rows_says_which_object_has_none(tmp_path: Path) -> None:
    objects = nist_hall()
    rows = [row for _, row in objects][:-2]
    path = write_mif(tmp_path, ["Description", "Name"], objects, mid_rows=rows)
    with pytest.raises(MapError, match=r"plan.mif.*4 rows.*object 5"):
        read_floorplan(path)


def test_mid_with_too_many_rows_is_rejected(tmp_path: Path) -> None:
    objects = nist_hall()
    rows = [row for _, row in objects] + ['"Extra","x"']
    path = write_mif(tmp_path, ["Description", "Name"], objects, mid_rows=rows)
    with pytest.raises(MapError, match="7 rows but the MIF has 6 objects"):
        read_floorplan(path)


def test_unknown_kind_names_the_object(tmp_path: Path) -> None:
    objects = [(rect(0, 0, 10, 10), '"floor",""'), ("Point 1 1", '"robot","R2"')]
    with pytest.raises(MapError, match=r"object 2: unknown kind 'robot'"):
        read_floorplan(write_mif(tmp_path, ["kind", "name"], objects))


def test_station_that_is_not_a_point_names_the_object(tmp_path: Path) -> None:
    objects = [(rect(0, 0, 10, 10), '"floor",""'), (rect(1, 1, 2, 2), '"dock","Dock-1"')]
    with pytest.raises(MapError, match=r"object 2: station Dock-1 must be a Point"):
        read_floorplan(write_mif(tmp_path, ["kind", "name"], objects))


def test_duplicate_station_names_are_rejected(tmp_path: Path) -> None:
    objects = [
        (rect(0, 0, 10, 10), '"floor",""'),
        ("Point 1 1", '"dock","Dock-1"'),
        ("Point 2 2", '"dock","dock-1"'),
    ]
    with pytest.raises(MapError, match=r"object 3: station dock-1 already defined by object 2"):
        read_floorplan(write_mif(tmp_path, ["kind", "name"], objects))


def test_file_without_floor_is_rejected(tmp_path: Path) -> None:
    objects = [("Point 1 1", '"dock","Dock-1"')]
    with pytest.raises(MapError, match="no floor"):
        read_floorplan(write_mif(tmp_path, ["kind", "name"], objects))


def _gdal_samples() -> list[Path]:
    if not GDAL_SAMPLES.is_dir():
        return []
    return sorted(p for p in GDAL_SAMPLES.iterdir() if p.suffix.lower() in (".mif", ".mid"))


@pytest.mark.skipif(not GDAL_SAMPLES.is_dir(), reason="../shared/data/gdal-mitab is absent")
@pytest.mark.parametrize("path", _gdal_samples(), ids=lambda p: p.name)
def test_gdal_sample_reads_or_fails_with_a_map_error_naming_it(
    path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    try:
        plan = read_floorplan(path)
    except MapError as error:
        assert path.name in str(error)
    else:
        assert plan.source == str(path)
    captured = capfd.readouterr()
    assert captured.err == ""


@pytest.mark.skipif(not GDAL_SAMPLES.is_dir(), reason="../shared/data/gdal-mitab is absent")
def test_gdal_samples_are_not_floorplans_because_they_lack_our_columns() -> None:
    expected = json.loads((GDAL_SAMPLES / "expected_by_gdal.json").read_text())
    for name in expected["files"]:
        with pytest.raises(MapError, match="not a floorplan"):
            read_floorplan(GDAL_SAMPLES / name)
