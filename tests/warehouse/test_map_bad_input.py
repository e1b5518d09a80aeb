"""Bad map input never gives a traceback. Coordinates must be finite, within 1e6 m of the
origin, the drawing at most 2 km across (else a MapError naming the file and the object); a GEOS
failure while a map is read, built or measured is a MapError naming the file."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from shapely.errors import GEOSException

from loadmaster.cli import main
from warehouse.errors import MapError
from warehouse.geometry_errors import geometry_errors
from warehouse.mapfile import load_map
from warehouse.mif import MAX_COORDINATE_M, MAX_EXTENT_M, _unit_scale, read_floorplan

MAPS = Path(__file__).resolve().parents[2] / "maps"
FIRST_VERTEX = "\n22.5 0\n"  # object 1 of narrow.mif, the hall's floor


def narrow_with(tmp_path: Path, vertex: str) -> Path:
    """maps/narrow.mif with the second vertex of object 1 replaced by `vertex`."""
    text = (MAPS / "narrow.mif").read_text()
    assert FIRST_VERTEX in text
    mif = tmp_path / "narrow.mif"
    mif.write_text(text.replace(FIRST_VERTEX, f"\n{vertex}\n", 1))
    shutil.copy(MAPS / "narrow.mid", tmp_path / "narrow.mid")
    return mif


def hall_in(tmp_path: Path, units: str, x0: float, width: float) -> Path:
    """A floor of `width` x 10 file units starting at x0, with one dock, in `units`."""
    header = [
        "Version 300",
        'Delimiter ","',
        f'CoordSys NonEarth Units "{units}" Bounds (-1e10, -1e10) (1e10, 1e10)',
        "Columns 2",
        "  kind Char(16)",
        "  name Char(16)",
        "Data",
        "",
    ]
    x1 = x0 + width
    floor = f"Region 1\n  5\n{x0} 0\n{x1} 0\n{x1} 10\n{x0} 10\n{x0} 0"
    mif = tmp_path / "hall.mif"
    mif.write_text("\n".join([*header, floor, f"Point {x0 + 1} 1"]) + "\n")
    (tmp_path / "hall.mid").write_text('"floor","hall"\n"dock","Dock-1"\n')
    return mif


@pytest.mark.parametrize("x", ["inf", "-inf", "nan", "1" * 400])
def test_non_finite_coordinate_names_the_object(tmp_path: Path, x: str) -> None:
    with pytest.raises(MapError, match=r"narrow\.mif, object 1: vertex \(.*\) is not a finite"):
        load_map(narrow_with(tmp_path, f"{x} 0"))


@pytest.mark.parametrize("x", ["-1e308", "1e308", "1e7", "-1000001"])
def test_coordinate_beyond_a_million_metres_names_the_object(tmp_path: Path, x: str) -> None:
    with pytest.raises(MapError, match=r"narrow\.mif, object 1: vertex .* beyond the 1e\+06 m"):
        load_map(narrow_with(tmp_path, f"{x} 0"))


def test_coordinate_bound_applies_in_metres_after_unit_conversion(tmp_path: Path) -> None:
    offset_cm = 0.9 * MAX_COORDINATE_M * 100
    plan = read_floorplan(hall_in(tmp_path, "cm", offset_cm, 2000))
    assert plan.floor.bounds[0] == pytest.approx(0.9 * MAX_COORDINATE_M)
    with pytest.raises(MapError, match=r"object 1: vertex \(2e\+08, 0\) reaches 2e\+06 m"):
        read_floorplan(hall_in(tmp_path, "cm", 2 * MAX_COORDINATE_M * 100, 2000))


def test_drawing_wider_than_two_km_names_the_objects(tmp_path: Path) -> None:
    assert read_floorplan(hall_in(tmp_path, "m", 0, MAX_EXTENT_M - 2)).floor.area > 0
    with pytest.raises(MapError, match=r"hall\.mif: object 1 spans 2001 m in x; .* at most 2000"):
        read_floorplan(hall_in(tmp_path, "m", 0, MAX_EXTENT_M + 1))
    with pytest.raises(MapError, match=r"narrow\.mif: objects 1 and 2 span 2103\.5 m in x"):
        read_floorplan(narrow_with(tmp_path, "2100 0"))


def test_unit_without_a_usable_size_is_refused() -> None:
    crs = 'LOCAL_CS["plan",UNIT["furlong",1e999]]'
    with pytest.raises(MapError, match=r"plan\.mif: unit 'furlong' has no usable size"):
        _unit_scale(crs, "plan.mif")


def test_geos_failure_becomes_a_map_error_but_other_errors_pass() -> None:
    refused = r"^plan\.mif: geometry GEOS cannot process \(boom\)$"
    with pytest.raises(MapError, match=refused), geometry_errors("plan.mif"):
        raise GEOSException("boom")
    with pytest.raises(ZeroDivisionError), geometry_errors("plan.mif"):
        _ = 1 / 0


def test_loadmaster_map_exits_2_with_one_line_for_an_infinite_vertex(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map", str(narrow_with(tmp_path, "inf 0"))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "object 1: vertex (inf, 0) is not a finite number" in err


def test_coordinates_are_rounded_to_micrometres(tmp_path: Path) -> None:
    """A denormal offset such as 4.9e-324 made GEOS divide by zero; now it is 0."""
    plan = read_floorplan(hall_in(tmp_path, "m", 4.9e-324, 20.0000004))
    assert plan.floor.bounds == (0.0, 0.0, 20.0, 10.0)
    plan = read_floorplan(hall_in(tmp_path, "ft", 0, 20 / 0.3048))
    assert plan.floor.bounds == (0.0, 0.0, 20.0, 3.048)


def test_loadmaster_map_turns_a_geos_failure_in_the_figures_into_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def fails(bundle: object) -> None:
        raise GEOSException("TopologyException: side location conflict\n")

    monkeypatch.setattr("warehouse.map_command.quality_report", fails)
    assert main(["map", str(MAPS / "vmac2011.mif")]) == 2
    err = capsys.readouterr().err
    assert err.endswith(
        "vmac2011.mif: geometry GEOS cannot process (TopologyException: side location conflict)\n"
    )


def test_load_map_turns_a_geos_failure_in_the_builder_into_a_map_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def fails(floorplan: object) -> None:
        raise GEOSException("IllegalArgumentException: Invalid number of points")

    monkeypatch.setattr("warehouse.mapfile.build_warehouse", fails)
    path = narrow_with(tmp_path, "22.5 0")  # a copy: load_map caches by file
    with pytest.raises(MapError, match=r"narrow\.mif: geometry GEOS cannot process \(Illegal"):
        load_map(path)


def test_a_coordinate_that_overflows_once_scaled_to_metres_is_refused_not_warned(
    tmp_path: Path,
) -> None:
    with pytest.raises(MapError, match=r"object 1: vertex .* reaches inf m, beyond the 1e\+06 m"):
        read_floorplan(hall_in(tmp_path, "km", 1e306, 2000))
