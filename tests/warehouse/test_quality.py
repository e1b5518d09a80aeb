"""Quality figures: counts, reachability, wall clearance and the path-length ratio."""

from __future__ import annotations

from pathlib import Path

import pytest
from shapely.geometry import LineString, box

from warehouse.agv import AGV
from warehouse.floorplan import Floorplan, StationMark
from warehouse.lanegraph import build_warehouse
from warehouse.mapfile import MapBundle, load_map
from warehouse.model import NodeKind
from warehouse.oneway import LaneLayout
from warehouse.quality import normalised_mean_shortest_path, quality_report

MAPS = Path(__file__).resolve().parents[2] / "maps"


def test_report_of_vmac2011_has_every_figure() -> None:
    report = quality_report(load_map(MAPS / "vmac2011.mif"))
    assert report["stations"] == {"loading": 3, "unloading": 2, "dock": 4}
    assert report["all_stations_reachable_from_every_dock"] is True
    assert report["nodes"] > 9 and report["lanes"] >= report["nodes"] - 1
    assert report["total_lane_length_m"] > 0
    assert report["min_wall_clearance_m"] >= AGV.width_m / 2
    assert 1.0 <= report["normalised_mean_shortest_path"] < 2.0
    assert report["build_s"] >= 0


def test_min_wall_clearance_matches_shapely_distance() -> None:
    bundle = load_map(MAPS / "narrow.mif")
    walls = bundle.floorplan.free_space.boundary
    lanes = bundle.warehouse.lanes.values()
    nearest = min(LineString(lane.geometry).distance(walls) for lane in lanes)
    assert quality_report(bundle)["min_wall_clearance_m"] == pytest.approx(nearest, abs=1e-3)


def test_straight_corridor_has_ratio_near_one_for_far_stations() -> None:
    marks = (
        StationMark("Dock-1", NodeKind.DOCK, 1.0, 2.5, None, 1),
        StationMark("Loading-A", NodeKind.LOADING, 39.0, 2.5, "A", 2),
        StationMark("Truck-1", NodeKind.UNLOADING, 20.0, 4.4, None, 3),
    )
    plan = Floorplan("corridor.mif", box(0, 0, 40, 5), box(0, 0, 0, 0), marks)
    warehouse = build_warehouse(plan)
    ratio = normalised_mean_shortest_path(warehouse, plan.free_space)
    assert 1.0 <= ratio < 1.3


def test_geodesic_goes_around_an_obstacle() -> None:
    marks = (
        StationMark("Dock-1", NodeKind.DOCK, 1.0, 5.0, None, 1),
        StationMark("Loading-A", NodeKind.LOADING, 19.0, 5.0, "A", 2),
        StationMark("Truck-1", NodeKind.UNLOADING, 10.0, 11.0, None, 3),
    )
    plan = Floorplan("pillar.mif", box(0, 0, 20, 12), box(8, 2, 12, 8), marks)
    bundle = MapBundle(plan, build_warehouse(plan), Path("pillar.mif"))
    assert quality_report(bundle)["normalised_mean_shortest_path"] >= 1.0


def test_far_pairs_figure_leaves_out_neighbouring_stations() -> None:
    report = quality_report(load_map(MAPS / "vmac2011.mif"))
    assert (
        1.0 <= report["normalised_mean_shortest_path_far"] < report["normalised_mean_shortest_path"]
    )


def test_report_measures_the_mission_legs_vehicles_drive() -> None:
    report = quality_report(load_map(MAPS / "vmac2011.mif", LaneLayout.TWO_WAY))
    legs = report["mission_leg_detour"]
    assert set(legs) == {"dock_to_loading", "loading_to_truck", "truck_to_loading", "truck_to_dock"}
    assert all(1.0 <= ratio < 2.0 for ratio in legs.values())
    assert legs["loading_to_truck"] == legs["truck_to_loading"]  # lanes are driven both ways
    assert 0.0 < report["sharp_turn_share"] < 1.0  # every bay is a right-angle turn
    assert report["one_way_share"] == 0.0


def test_one_way_lanes_make_the_two_directions_of_a_leg_differ() -> None:
    report = quality_report(load_map(MAPS / "vmac2011.mif"))
    legs = report["mission_leg_detour"]
    assert legs["loading_to_truck"] != legs["truck_to_loading"]
    assert report["one_way_share"] > 0.0 and report["all_stations_reachable_from_every_dock"]


@pytest.mark.parametrize("name", ["vmac2011", "narrow", "large"])
def test_lanes_that_share_no_node_keep_two_corridor_half_widths_apart(name: str) -> None:
    report = quality_report(load_map(MAPS / f"{name}.mif"))
    assert report["min_lane_separation_m"] >= 2 * (AGV.half_diagonal_m + 0.05) - 1e-3
