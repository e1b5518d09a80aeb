"""Roadmap lanes pulled taut: shorter, same ends, still inside the free space and on the same
side of every obstacle."""

from __future__ import annotations

from pathlib import Path

from shapely.geometry import LineString, box

from warehouse.agv import AGV
from warehouse.lanegraph import MARGIN_M
from warehouse.mapfile import load_map
from warehouse.oneway import LaneLayout
from warehouse.quality import quality_report
from warehouse.roadmap import pull_taut

MAPS = Path(__file__).resolve().parents[2] / "maps"


def test_road_through_open_floor_becomes_straight() -> None:
    zigzag = LineString([(1, 1), (3, 4), (5, 1), (7, 4), (9, 1)])
    pulled = pull_taut(zigzag, box(0, 0, 10, 5))
    assert pulled.coords[0] == (1, 1) and pulled.coords[-1] == (9, 1)
    assert abs(pulled.length - 8.0) < 1e-9


def test_road_round_an_obstacle_keeps_its_side_and_hugs_the_corner() -> None:
    space = box(0, 0, 10, 10).difference(box(4, 0, 6, 6))
    detour = LineString([(1, 1), (1, 9), (9, 9), (9, 1)])
    pulled = pull_taut(detour, space)
    assert space.covers(pulled)
    assert pulled.coords[0] == (1, 1) and pulled.coords[-1] == (9, 1)
    taut = LineString([(1, 1), (4, 6), (6, 6), (9, 1)]).length
    assert taut - 1e-9 <= pulled.length < taut + 0.1


def test_vmac2011_far_trips_run_within_a_quarter_of_the_free_space_path() -> None:
    # the roads as pulled taut, every lane both ways (one-way lanes add detours on purpose)
    report = quality_report(load_map(MAPS / "vmac2011.mif", LaneLayout.TWO_WAY))
    assert report["normalised_mean_shortest_path_far"] < 1.25


def test_pulled_lanes_of_the_reference_maps_keep_the_wall_margin() -> None:
    for name in ("vmac2011", "narrow", "large"):
        report = quality_report(load_map(MAPS / f"{name}.mif"))
        assert report["min_wall_clearance_m"] >= AGV.width_m / 2 + MARGIN_M, name
