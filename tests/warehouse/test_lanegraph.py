"""Floorplan -> lane graph: the geometry rules the supervisor's safety model depends on."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import networkx as nx
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, box

from warehouse.agv import AGV
from warehouse.clearance import (
    LaneShape,
    conflicts,
    corridor,
    minimum_radius,
    waiting_footprint,
    zone_radius,
)
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan, StationMark
from warehouse.lanegraph import build_warehouse
from warehouse.mapfile import load_map
from warehouse.model import NodeKind, Warehouse

MAPS = Path(__file__).resolve().parents[2] / "maps"
CORRIDOR_M = AGV.half_diagonal_m + 0.05
"""Half-width of a lane's swept corridor: any footprint of a vehicle on the lane, any heading."""
Problems = Callable[[Warehouse, Floorplan], list[str]]
Separation = Callable[[Warehouse], list[str]]


def hall(
    stations: list[tuple[str, NodeKind, float, float]],
    obstacles: list[tuple[float, float, float, float]] = (),  # type: ignore[assignment]
    size: tuple[float, float] = (20.0, 12.0),
) -> Floorplan:
    marks = tuple(
        StationMark(name, kind, x, y, name.split("-")[1] if kind == NodeKind.LOADING else None, i)
        for i, (name, kind, x, y) in enumerate(stations, start=1)
    )
    walls = shapely.union_all([box(*o) for o in obstacles]) if obstacles else shapely.Polygon()
    return Floorplan("hall.mif", box(0, 0, *size), walls, marks)


BASIC = [
    ("Dock-1", NodeKind.DOCK, 2.0, 1.0),
    ("Loading-A", NodeKind.LOADING, 2.0, 11.0),
    ("Truck-1", NodeKind.UNLOADING, 19.0, 6.0),
]


@pytest.mark.parametrize("name", ["vmac2011", "narrow", "large"])
def test_reference_map_builds_with_every_invariant(name: str, layout_problems: Problems) -> None:
    bundle = load_map(MAPS / f"{name}.mif")
    assert layout_problems(bundle.warehouse, bundle.floorplan) == []
    assert nx.is_connected(bundle.warehouse.graph)
    assert max(n.radius_m for n in bundle.warehouse.nodes.values()) <= 2.0


def test_vmac2011_has_the_papers_stations_and_trip_lengths() -> None:
    warehouse = load_map(MAPS / "vmac2011.mif").warehouse
    assert {n.id for n in warehouse.nodes.values() if n.is_station} == {
        "Loading-A", "Loading-B", "Loading-C", "Truck-1", "Truck-2",
        "Dock-1", "Dock-2", "Dock-3", "Dock-4",
    }  # fmt: skip
    distance = dict(nx.all_pairs_dijkstra_path_length(warehouse.graph))
    trips = [
        distance[d.id][s.id] + distance[s.id][t.id]
        for d in warehouse.docks
        for s in warehouse.loading_stations
        for t in warehouse.trucks
    ]
    assert min(trips) >= 55 and max(trips) <= 80


def test_large_map_has_the_required_size_and_stations() -> None:
    bundle = load_map(MAPS / "large.mif")
    minx, miny, maxx, maxy = bundle.floorplan.floor.bounds
    assert maxx - minx >= 60 and maxy - miny >= 40
    warehouse = bundle.warehouse
    assert len(warehouse.docks) >= 16
    assert {n.pallet for n in warehouse.loading_stations} == set("ABCDEF")
    assert len(warehouse.trucks) == 4


def test_narrow_map_has_single_slot_lanes() -> None:
    warehouse = load_map(MAPS / "narrow.mif").warehouse
    single = [lane for lane in warehouse.lanes.values() if lane.capacity == 1]
    assert len(single) >= len(warehouse.lanes) / 2


def test_build_is_deterministic() -> None:
    plan = hall(BASIC, [(8, 4, 12, 8)])
    first, second = build_warehouse(plan), build_warehouse(plan)
    assert first.to_geojson() == second.to_geojson()


def test_every_station_is_a_leaf_with_one_access_lane() -> None:
    warehouse = build_warehouse(hall(BASIC, [(8, 4, 12, 8)]))
    for node in warehouse.nodes.values():
        if node.is_station:
            assert warehouse.graph.degree(node.id) == 1
            assert warehouse.access_lane(node.id).length_m >= 2 * minimum_radius(AGV)


@pytest.mark.parametrize("kind", [NodeKind.LOADING, NodeKind.UNLOADING, NodeKind.DOCK])
def test_missing_station_kind_is_rejected(kind: NodeKind) -> None:
    stations = [s for s in BASIC if s[1] != kind]
    with pytest.raises(MapError, match="hall.mif: no "):
        build_warehouse(hall(stations))


def test_station_inside_wall_is_rejected_with_object_number() -> None:
    plan = hall([*BASIC, ("Dock-2", NodeKind.DOCK, 10.0, 6.0)], [(8, 4, 12, 8)])
    with pytest.raises(MapError, match=r"object 4: station Dock-2 .* inside a wall"):
        build_warehouse(plan)


def test_station_outside_floor_is_rejected() -> None:
    plan = hall([*BASIC, ("Dock-2", NodeKind.DOCK, 30.0, 6.0)])
    with pytest.raises(MapError, match=r"object 4: station Dock-2 .* outside the floor"):
        build_warehouse(plan)


def test_station_unreachable_from_a_dock_is_rejected() -> None:
    wall_across = [(9.0, 0.0, 11.0, 12.0)]
    with pytest.raises(MapError, match=r"object 3: station Truck-1 is not reachable from dock"):
        build_warehouse(hall(BASIC, wall_across))


def test_explicit_lanes_snap_ends_and_node_crossings(layout_problems: Problems) -> None:
    lanes = (
        LineString([(2, 6), (18, 6)]),
        LineString([(10, 1.5), (10, 10.5)]),
        LineString([(2.1, 6.2), (2, 11)]),  # starts within the snap distance of (2, 6)
        LineString([(18, 6), (19, 6)]),
    )
    plan = hall(
        [("Loading-A", NodeKind.LOADING, 2.0, 11.0), ("Truck-1", NodeKind.UNLOADING, 19.0, 6.0),
         ("Dock-1", NodeKind.DOCK, 10.0, 1.5)],
    )  # fmt: skip
    plan = Floorplan(plan.source, plan.floor, plan.obstacles, plan.stations, lanes)
    warehouse = build_warehouse(plan)
    crossing = [n for n in warehouse.nodes.values() if (n.x, n.y) == pytest.approx((10, 6))]
    assert len(crossing) == 1 and warehouse.graph.degree(crossing[0].id) == 4
    assert warehouse.route_length(nx.shortest_path(warehouse.graph, "Loading-A", "Truck-1"))
    assert layout_problems(warehouse, plan) == []


def _random_plan(data: st.DataObject) -> Floorplan:
    width = data.draw(st.floats(8, 30))
    height = data.draw(st.floats(6, 20))
    obstacles = []
    for _ in range(data.draw(st.integers(0, 3))):
        x = data.draw(st.floats(0, width - 1))
        y = data.draw(st.floats(0, height - 1))
        obstacles.append((x, y, x + data.draw(st.floats(0.5, 5)), y + data.draw(st.floats(0.5, 5))))
    names = [("Loading-A", NodeKind.LOADING), ("Truck-1", NodeKind.UNLOADING)]
    names += [(f"Dock-{i}", NodeKind.DOCK) for i in range(1, data.draw(st.integers(1, 3)) + 1)]
    stations = [
        (
            name,
            kind,
            data.draw(st.floats(0.6, width - 0.6)),
            data.draw(st.floats(0.6, height - 0.6)),
        )
        for name, kind in names
    ]
    return hall(stations, obstacles, (width, height))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_random_warehouses_build_a_valid_graph_or_raise_map_error(
    data: st.DataObject, layout_problems: Problems
) -> None:
    plan = _random_plan(data)
    try:
        warehouse = build_warehouse(plan)
    except MapError as error:
        assert str(error).startswith("hall.mif")
        return
    assert layout_problems(warehouse, plan) == []


def test_right_angle_node_zone_holds_the_corridor_overlap() -> None:
    radius = zone_radius((0.0, 0.0), [[(0.0, 0.0), (5.0, 0.0)], [(0.0, 0.0), (0.0, 5.0)]], AGV)
    assert radius == pytest.approx(CORRIDOR_M * math.sqrt(2), abs=1e-3)


def test_vehicle_waiting_on_a_kinked_lane_clears_the_other_lanes_corridors() -> None:
    kinked = [(0.0, 0.0), (-0.2, 1.2), (-0.2, 6.0)]
    paths = [kinked, [(0.0, 0.0), (5.0, 0.0)], [(0.0, 0.0), (0.0, -5.0)]]
    radius = zone_radius((0.0, 0.0), paths, AGV)
    waiting = waiting_footprint(kinked, radius, AGV)
    assert waiting is not None
    assert not waiting.buffer(-1e-3).intersects(corridor(paths[1], AGV))
    assert not waiting.buffer(-1e-3).intersects(corridor(paths[2], AGV))


def test_parallel_lanes_closer_than_two_corridors_are_a_conflict() -> None:
    positions = {"a": (0.0, 0.0), "b": (10.0, 0.0), "c": (0.0, 0.9), "d": (10.0, 0.9)}
    lanes = {
        "l1": LaneShape("a", "b", ((0.0, 0.0), (10.0, 0.0))),
        "l2": LaneShape("c", "d", ((0.0, 0.9), (10.0, 0.9))),
    }
    radii = dict.fromkeys(positions, minimum_radius(AGV))
    found = conflicts(positions, radii, lanes, set(), AGV)
    assert any(c.kind == "corridor" and {c.first, c.second} == {"l1", "l2"} for c in found)


def test_overlapping_clear_zones_are_a_conflict() -> None:
    positions = {"a": (0.0, 0.0), "b": (1.0, 0.0)}
    found = conflicts(positions, {"a": 0.6, "b": 0.6}, {}, set(), AGV)
    assert [(c.kind, c.first, c.second) for c in found] == [("zones", "a", "b")]


def test_station_closer_to_a_wall_than_a_turning_agv_needs_is_rejected() -> None:
    plan = hall([*BASIC[:2], ("Truck-1", NodeKind.UNLOADING, 19.5, 6.0)])
    with pytest.raises(MapError, match=r"object 3: station Truck-1 is 0.50 m from a wall"):
        build_warehouse(plan)


def test_stations_crowding_each_other_are_rejected_naming_a_station() -> None:
    plan = hall([*BASIC, ("Dock-2", NodeKind.DOCK, 2.7, 1.0)])
    with pytest.raises(MapError, match=r"hall.mif, object \d: station (Dock-1|Dock-2) "):
        build_warehouse(plan)


def test_two_vehicles_on_the_reference_maps_lanes_never_share_space(
    separation_problems_check: Separation,
) -> None:
    for name in ("vmac2011", "narrow", "large"):
        assert separation_problems_check(load_map(MAPS / f"{name}.mif").warehouse) == [], name
