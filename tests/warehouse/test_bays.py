"""Bays shaped to fit: stations where warehouses put them each get a short access lane of
their own, and a station that cannot is refused saying where and what to change."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest
import shapely
from shapely.geometry import LineString, box

from warehouse.errors import MapError
from warehouse.floorplan import Floorplan, StationMark
from warehouse.lanegraph import build_warehouse
from warehouse.model import NodeKind, Warehouse

Problems = Callable[[Warehouse, Floorplan], list[str]]


def plan(
    stations: list[tuple[str, float, float]],
    obstacles: list[tuple[float, float, float, float]],
    size: tuple[float, float] = (30.0, 16.0),
    lanes: tuple[LineString, ...] = (),
) -> Floorplan:
    kinds = {"Dock": NodeKind.DOCK, "Loading": NodeKind.LOADING, "Truck": NodeKind.UNLOADING}
    marks = tuple(
        StationMark(name, kinds[name.split("-")[0]], x, y, name.split("-")[1], number)
        for number, (name, x, y) in enumerate(stations, start=1)
    )
    walls = shapely.union_all([box(*o) for o in obstacles]) if obstacles else shapely.Polygon()
    return Floorplan("bays.mif", box(0, 0, *size), walls, marks, lanes)


def docks(first: float, spacing: float, count: int) -> list[tuple[str, float, float]]:
    return [(f"Dock-{i + 1}", first + i * spacing, 0.7) for i in range(count)]


ENDS = [("Loading-A", 0.7, 11.0), ("Truck-1", 29.3, 11.0)]
RACKS = [(5.0, 5.0, 14.0, 7.0), (17.0, 5.0, 25.0, 7.0), (5.0, 10.0, 25.0, 11.2)]
"""Two rack rows above a 5 m staging band; a cross aisle at x 14-17 meets the dock corridor."""


def lean(warehouse: Warehouse, station: str) -> float:
    (x0, y0), (x1, y1) = warehouse.access_lane(station).geometry[:2]
    return abs(math.atan2(x1 - x0, y1 - y0))


def test_a_row_of_docks_gets_one_square_bay_each_even_where_a_cross_aisle_meets_it(
    layout_problems: Problems,
) -> None:
    floorplan = plan(docks(6.0, 2.5, 8) + ENDS, RACKS)
    warehouse = build_warehouse(floorplan)
    assert layout_problems(warehouse, floorplan) == []
    junctions = {warehouse.access_lane(d.id).other_end(d.id) for d in warehouse.docks}
    assert len(junctions) == 8
    assert max(lean(warehouse, d.id) for d in warehouse.docks) < math.radians(12)
    assert max(warehouse.access_lane(d.id).length_m for d in warehouse.docks) < 3.5


def test_the_corridor_lane_is_set_back_from_docks_by_an_access_lane() -> None:
    warehouse = build_warehouse(plan(docks(6.0, 2.5, 4) + ENDS, RACKS))
    for dock in warehouse.docks:
        assert warehouse.access_lane(dock.id).length_m >= 2.12


@pytest.mark.parametrize("spacing", [1.2, 1.6, 2.0])
def test_docks_closer_than_a_junction_each_get_a_fanned_bay(
    spacing: float, layout_problems: Problems
) -> None:
    floorplan = plan(docks(12.0, spacing, 5) + ENDS, [(5.0, 10.0, 25.0, 11.2)])
    warehouse = build_warehouse(floorplan)
    assert layout_problems(warehouse, floorplan) == []
    junctions = [
        warehouse.nodes[warehouse.access_lane(d.id).other_end(d.id)] for d in warehouse.docks
    ]
    assert len({j.id for j in junctions}) == 5
    xs = sorted(j.x for j in junctions)
    assert min(b - a for a, b in zip(xs, xs[1:], strict=False)) >= 2.3
    assert max(lean(warehouse, d.id) for d in warehouse.docks) <= math.radians(41)


def test_docks_closer_than_a_bay_each_are_refused_naming_the_row() -> None:
    with pytest.raises(MapError, match=r"object \d: station Dock-\d at \(.*\) .* Dock-1, "
                       r"Dock-2, Dock-3, Dock-4 stand 1\.00 m apart; bays side by side need "
                       r"1\.12 m"):  # fmt: skip
        build_warehouse(plan(docks(6.0, 1.0, 4) + ENDS, RACKS))


def test_a_tight_row_without_room_for_its_fan_says_how_deep_the_floor_must_be() -> None:
    with pytest.raises(MapError, match=r"stand 1\.20 m apart, so their bays fan out and the "
                       r"corridor must run 5\.98 m from the row"):  # fmt: skip
        build_warehouse(plan(docks(8.0, 1.2, 5) + ENDS, RACKS))


def test_a_station_in_a_corridor_too_narrow_for_a_bay_says_how_far_to_set_it_back() -> None:
    stations = [("Dock-1", 15.0, 0.7), ("Loading-A", 3.0, 11.0), ("Truck-1", 27.0, 11.0)]
    rooms = shapely.union_all([box(0, 0, 30, 2.6), box(0, 2.6, 6, 12), box(24, 2.6, 30, 12)])
    floorplan = plan(stations, [])
    floorplan = Floorplan(floorplan.source, rooms, shapely.Polygon(), floorplan.stations)
    with pytest.raises(MapError, match=r"object 1: station Dock-1 at \(15, 0.7\) .* set the"):
        build_warehouse(floorplan)


def test_a_station_drawn_on_a_lane_splits_it_and_stays_a_leaf(layout_problems: Problems) -> None:
    lanes = (
        LineString([(2, 3), (28, 3)]),
        LineString([(2, 13), (28, 13)]),
        LineString([(2, 3), (2, 13)]),
        LineString([(28, 3), (28, 13)]),
        LineString([(20, 8), (28, 8)]),
    )
    stations = [("Dock-1", 8.0, 3.0), ("Loading-A", 12.0, 13.0), ("Truck-1", 24.0, 8.0)]
    floorplan = plan(stations, [], lanes=lanes)
    warehouse = build_warehouse(floorplan)
    assert layout_problems(warehouse, floorplan) == []
    for name, x, y in stations:
        assert warehouse.nodes[name].position == (x, y)
        assert warehouse.graph.degree(name) == 1
