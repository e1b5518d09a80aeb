"""Regions whose rings touch themselves or collapse: what is area stays floor or obstacle, what
collapsed to a line blocks like a drawn wall, and a floor with no area at all is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from warehouse.errors import MapError
from warehouse.mif import WALL_LINE_HALF_THICKNESS_M, read_floorplan


def write_plan(tmp_path: Path, objects: list[tuple[str, str]]) -> Path:
    """Our convention: each object is (MIF geometry, kind)."""
    header = ["Version 300", 'Delimiter ","', 'CoordSys NonEarth Units "m"']
    header += ["Columns 2", "  kind Char(16)", "  name Char(16)", "Data", ""]
    mif = tmp_path / "plan.mif"
    mif.write_text("\n".join(header + [geometry for geometry, _ in objects]) + "\n")
    (tmp_path / "plan.mid").write_text("".join(f'"{kind}",""\n' for _, kind in objects))
    return mif


def region(*points: tuple[float, float]) -> str:
    return "\n".join([f"Region 1\n  {len(points)}", *(f"{x} {y}" for x, y in points)])


def test_floor_with_a_spike_keeps_its_area_and_drops_the_spike(tmp_path: Path) -> None:
    spiked = region((0, 0), (10, 0), (10, 10), (20, 10), (10, 10), (0, 10), (0, 0))
    plan = read_floorplan(write_plan(tmp_path, [(spiked, "floor")]))
    assert plan.floor.geom_type == "Polygon"
    assert plan.floor.area == pytest.approx(100)
    assert plan.free_space.boundary is not None


def test_obstacle_region_collapsed_to_a_line_blocks_like_a_wall(tmp_path: Path) -> None:
    floor = region((0, 0), (10, 0), (10, 10), (0, 10), (0, 0))
    flat = region((2, 5), (8, 5), (2, 5))
    plan = read_floorplan(write_plan(tmp_path, [(floor, "floor"), (flat, "wall")]))
    assert plan.obstacles.area == pytest.approx(6.1 * 2 * WALL_LINE_HALF_THICKNESS_M)


def test_floor_region_without_area_names_the_object(tmp_path: Path) -> None:
    floor = region((0, 0), (10, 0), (10, 10), (0, 10), (0, 0))
    flat = region((0, 0), (10, 0), (0, 0))
    with pytest.raises(MapError, match=r"plan\.mif, object 2: the floor Region has no area"):
        read_floorplan(write_plan(tmp_path, [(floor, "floor"), (flat, "floor")]))
