"""Explicit lanes honoured as drawn: the `oneway` and `capacity` columns in both conventions,
carried onto the lane graph, kept by the one-way layout, and bad values refused in one line."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import networkx as nx
import pytest
from shapely.geometry import LineString

from loadmaster.cli import main
from tests.warehouse.fixtures.make_fixtures import on_lane
from tests.warehouse.test_mif import rect, write_mif
from warehouse.errors import MapError
from warehouse.mapfile import load_map
from warehouse.mif import read_floorplan
from warehouse.mif_writer import write_mif as write_drawing
from warehouse.model import Warehouse
from warehouse.oneway import LaneLayout

FIXTURES = Path(__file__).resolve().parent / "fixtures"
LOOP = ["one-way-ours-cm.mif", "one-way-nist-mm.mif"]


def _ours(tmp_path: Path, lanes: list[tuple[str, str, str]], name: str = "plan") -> Path:
    """A 20 x 12 hall round a pillar, a loop of four lanes (MIF text, oneway, capacity) and a
    dock, a loading station and a truck in bays off it."""
    objects = [
        (rect(0, 0, 20, 12), '"floor","","","",""'),
        (rect(6, 5, 14, 7), '"obstacle","pillar","","",""'),
        *((line, f'"lane","","","{oneway}","{capacity}"') for line, oneway, capacity in lanes),
        ("Point 10 0.7", '"dock","Dock-1","","",""'),
        ("Point 10 11.3", '"loading","Loading-A","","",""'),
        ("Point 19.3 6", '"unloading","Truck-1","","",""'),
    ]
    columns = ["kind", "name", "pallet", "oneway", "capacity"]
    return write_mif(tmp_path, columns, objects, name=name)


RING = ["Line 2 3 18 3", "Line 18 3 18 9", "Line 18 9 2 9", "Line 2 9 2 3"]
"""Counter-clockwise round the pillar, in vertex order."""


def _heading_ccw(warehouse: Warehouse, lane_id: str) -> bool:
    """Whether the one-way lane runs counter-clockwise round the hall's centre (10, 6)."""
    lane = warehouse.lanes[lane_id]
    (x0, y0), (x1, y1) = lane.geometry[0], lane.geometry[-1]
    return (x0 - 10) * (y1 - 6) - (y0 - 6) * (x1 - 10) > 0


def _loop_lanes(warehouse: Warehouse) -> list[str]:
    return [
        lane.id
        for lane in warehouse.lanes.values()
        if not any(warehouse.nodes[n].is_station for n in (lane.a, lane.b))
    ]


@pytest.mark.parametrize(
    ("oneway", "ccw"), [("yes", True), ("YES", True), ("1", True), ("-1", False)]
)
def test_a_drawn_one_way_loop_is_driven_in_the_drawn_direction(
    tmp_path: Path, oneway: str, ccw: bool
) -> None:
    plan = _ours(tmp_path, [(line, oneway, "") for line in RING])
    warehouse = load_map(plan, LaneLayout.TWO_WAY).warehouse
    loop = _loop_lanes(warehouse)
    assert loop and all(warehouse.lanes[lane].oneway for lane in loop)
    assert {_heading_ccw(warehouse, lane) for lane in loop} == {ccw}
    stations = [n.id for n in warehouse.nodes.values() if n.is_station]
    assert all(nx.has_path(warehouse.drive_graph, s, t) for s in stations for t in stations)
    for station in stations:  # a bay is driven in and out
        assert not warehouse.access_lane(station).oneway


def test_lanes_drawn_two_way_stay_two_way_in_the_one_way_layout(tmp_path: Path) -> None:
    free = load_map(FIXTURES / "on-lane-ours-cm.mif", LaneLayout.ONE_WAY).warehouse
    assert any(lane.oneway for lane in free.lanes.values())  # the layout chose some
    drawing = on_lane()
    shapes = tuple(
        replace(shape, oneway="no") if shape.kind == "lane" else shape for shape in drawing.shapes
    )
    plan = write_drawing(replace(drawing, shapes=shapes), tmp_path / "two-way", "cm", "nist")
    drawn = load_map(plan, LaneLayout.ONE_WAY).warehouse
    assert not any(lane.oneway for lane in drawn.lanes.values())
    assert sorted(drawn.nodes) == sorted(free.nodes)


def _bottom_capacities(warehouse: Warehouse) -> list[int]:
    """Capacities of the lanes built along the bottom lane of `RING` (y = 3)."""
    bottom = LineString([(2, 3), (18, 3)])
    return [
        lane.capacity
        for lane in warehouse.lanes.values()
        if bottom.buffer(0.01).covers(LineString(lane.geometry))
    ]


def test_a_drawn_capacity_caps_every_lane_the_polyline_becomes(tmp_path: Path) -> None:
    uncapped = load_map(_ours(tmp_path, [(line, "", "") for line in RING])).warehouse
    assert max(_bottom_capacities(uncapped)) >= 3
    lanes = [(RING[0], "", "2"), *((line, "", "") for line in RING[1:])]
    capped = _bottom_capacities(load_map(_ours(tmp_path, lanes, "capped")).warehouse)
    assert capped and max(capped) == 2


def test_one_way_lanes_that_strand_a_station_are_refused_naming_it(tmp_path: Path) -> None:
    lanes = [(RING[0], "yes", ""), (RING[1], "yes", ""), (RING[2], "-1", ""), (RING[3], "yes", "")]
    with pytest.raises(MapError, match=r"object \d+: station \S+ (cannot be reached from|has no "
                       r"way back to) dock Dock-1 along the lanes' drawn directions"):  # fmt: skip
        load_map(_ours(tmp_path, lanes))


@pytest.mark.parametrize("name", LOOP)
def test_the_fixture_loop_keeps_its_directions_in_both_conventions(name: str) -> None:
    warehouse = load_map(FIXTURES / name, LaneLayout.TWO_WAY).warehouse
    cross = [
        lane
        for lane in warehouse.lanes.values()
        if {lane.geometry[0][0], lane.geometry[-1][0]} == {16.0}
    ]
    assert cross and not any(lane.oneway for lane in cross)  # drawn `oneway` no
    for lane in warehouse.lanes.values():
        (x0, y0), (x1, y1) = lane.geometry[0], lane.geometry[-1]
        if lane.oneway and y0 == y1 == 3.0:
            assert x1 > x0 and lane.capacity <= 2  # drawn eastwards, capacity 2
        if lane.oneway and y0 == y1 == 13.0:
            assert x1 < x0  # drawn eastwards with `oneway` -1
    assert warehouse.graph.degree("Truck-2") == 1  # drawn on the left lane: bent off, not cut
    left = [lane for lane in warehouse.lanes.values() if lane.oneway and 3.5 in (x for x, _ in
            (lane.geometry[0], lane.geometry[-1]))]  # fmt: skip
    assert left


@pytest.mark.parametrize(
    ("column", "value", "message"),
    [
        ("oneway", "maybe", "lane oneway 'maybe' is not yes (vertex order), -1 (against it)"),
        ("oneway", "2", "lane oneway '2' is not yes"),
        ("capacity", "0", "lane capacity '0' is not a whole number of AGVs from 1 to 1000"),
        ("capacity", "1.5", "lane capacity '1.5' is not a whole number"),
        ("capacity", "many", "lane capacity 'many' is not a whole number"),
    ],
)
def test_bad_lane_values_exit_2_with_one_line_naming_file_and_object(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], column: str, value: str, message: str
) -> None:
    lanes = [(line, "", "") for line in RING]
    lanes[2] = (RING[2], value if column == "oneway" else "", value if column == "capacity" else "")
    plan = _ours(tmp_path, lanes)
    assert main(["map", str(plan)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"plan.mif, object 5: {message}" in err


def test_lane_values_on_other_objects_are_refused(tmp_path: Path) -> None:
    objects = [
        (rect(0, 0, 20, 12), '"Room","","",""'),
        ("Point 2 2", '"CSG","Dock-1","yes",""'),
    ]
    plan = write_mif(tmp_path, ["Description", "Name", "Oneway", "Capacity"], objects)
    with pytest.raises(MapError, match=r"object 2: CSG object has oneway 'yes'; only lanes"):
        read_floorplan(plan)


def test_nist_lanes_are_lines_described_lane(tmp_path: Path) -> None:
    objects = [
        (rect(0, 0, 20, 12), '"Room","","",""'),
        ("Line 2 3 18 3", '"Lane","","-1","3"'),
        ("Line 2 9 18 9", '" lane ","","",""'),
        ("Line 2 6 18 6", '"Wall","","",""'),
    ]
    plan = read_floorplan(
        write_mif(tmp_path, ["Description", "Name", "Oneway", "Capacity"], objects)
    )
    first, second = plan.lane_rules
    assert (first.oneway, first.capacity, first.object_no) == (True, 3, 2)
    assert list(first.line.coords) == [(18, 3), (2, 3)]  # -1: driven against the vertex order
    assert (second.oneway, second.capacity) == (None, None)
    assert plan.obstacles.area > 0 and len(plan.lanes) == 2


def test_a_closed_one_way_pline_is_driven_round_in_its_vertex_order(tmp_path: Path) -> None:
    ring = "Pline 5\n2 3\n18 3\n18 9\n2 9\n2 3"
    warehouse = load_map(_ours(tmp_path, [(ring, "yes", "")]), LaneLayout.TWO_WAY).warehouse
    loop = _loop_lanes(warehouse)
    assert len(loop) >= 3 and all(warehouse.lanes[lane].oneway for lane in loop)
    assert all(_heading_ccw(warehouse, lane) for lane in loop)
