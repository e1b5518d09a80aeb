"""One-way lanes: chosen where two-way lanes are driven both ways, never at the price of a
station that cannot be reached or a detour beyond the budget."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import networkx as nx
import pytest

from server.core.routing import Router
from warehouse.mapfile import load_map
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehouse.oneway import (
    LaneLayout,
    mission_legs,
    one_way_layout,
    one_way_share,
    total_length,
)

MAPS = Path(__file__).resolve().parents[2] / "maps"


@pytest.fixture
def two_corridors() -> Warehouse:
    """Docks on the west, a loading station and a truck on the east, joined by a north and a
    south corridor (a ring), each driven both ways by the missions."""
    xy = {"w": (0.0, 0.0), "nw": (0.0, 5.0), "ne": (20.0, 5.0), "e": (20.0, 0.0)}
    xy |= {"sw": (0.0, -5.0), "se": (20.0, -5.0)}
    nodes = {n: Node(n, NodeKind.INTERSECTION, *p, radius_m=0.8) for n, p in xy.items()}
    stations = {
        "Dock-1": (NodeKind.DOCK, None, (-4.0, 0.0), "w"),
        "Loading-A": (NodeKind.LOADING, "A", (24.0, 0.0), "e"),
        "Truck-1": (NodeKind.UNLOADING, None, (20.0, 9.0), "ne"),
    }
    lanes: dict[str, Lane] = {}

    def join(a: str, b: str) -> None:
        lanes[f"{a}-{b}"] = Lane(f"{a}-{b}", a, b, (nodes[a].position, nodes[b].position), 2)

    for name, (kind, pallet, p, anchor) in stations.items():
        nodes[name] = Node(name, kind, *p, name=name, pallet=pallet)
        join(name, anchor)
    for a, b in (("w", "nw"), ("nw", "ne"), ("ne", "e"), ("w", "sw"), ("sw", "se"), ("se", "e")):
        join(a, b)
    return Warehouse(nodes=nodes, lanes=lanes, name="two-corridors")


def test_contested_lanes_become_one_way_and_every_station_still_reaches_every_other(
    two_corridors: Warehouse,
) -> None:
    laid_out = one_way_layout(two_corridors, max_detour=0.5)
    assert any(lane.oneway for lane in laid_out.lanes.values())
    router = Router(laid_out)
    stations = [n.id for n in laid_out.nodes.values() if n.is_station]
    for source in stations:
        for target in stations:
            assert router.distance(source, target) < float("inf"), (source, target)


def test_bays_stay_two_way(two_corridors: Warehouse) -> None:
    laid_out = one_way_layout(two_corridors, max_detour=1.0)
    for lane in laid_out.lanes.values():
        if any(laid_out.nodes[end].is_station for end in (lane.a, lane.b)):
            assert not lane.oneway, lane.id


def test_the_detour_stays_within_the_budget(two_corridors: Warehouse) -> None:
    legs = mission_legs(two_corridors)
    for budget in (0.0, 0.05, 0.3):
        laid_out = one_way_layout(two_corridors, max_detour=budget)
        assert total_length(laid_out, legs) <= total_length(two_corridors, legs) * (1 + budget)


def test_routes_never_drive_a_one_way_lane_backwards(two_corridors: Warehouse) -> None:
    laid_out = one_way_layout(two_corridors, max_detour=0.5)
    router = Router(laid_out)
    stations = [n.id for n in laid_out.nodes.values() if n.is_station]
    for source in stations:
        for target in stations:
            if source == target:
                continue
            for route in router.candidates(source, target, target):
                for u, v in zip(route, route[1:], strict=False):
                    lane = laid_out.lane_between(u, v)
                    assert lane.drivable_from(u), (lane.id, u, v)


def test_the_reference_map_gets_one_way_lanes_by_default_and_keeps_them_in_geojson() -> None:
    one_way = load_map(MAPS / "vmac2011.mif").warehouse
    two_way = load_map(MAPS / "vmac2011.mif", LaneLayout.TWO_WAY).warehouse
    assert one_way_share(two_way) == 0.0
    assert 0.0 < one_way_share(one_way) < 0.5
    again = Warehouse.from_geojson(one_way.to_geojson())
    assert {k: v.oneway for k, v in again.lanes.items()} == {
        k: v.oneway for k, v in one_way.lanes.items()
    }


def test_total_length_is_the_sum_networkx_finds_and_inf_when_a_leg_cannot_be_driven() -> None:
    warehouse = load_map(MAPS / "narrow.mif", LaneLayout.TWO_WAY).warehouse
    legs = mission_legs(warehouse)
    expected = 0.0
    for source, target in legs:
        expected += nx.shortest_path_length(warehouse.drive_graph, source, target, "weight")
    assert total_length(warehouse, legs) == expected
    dock = warehouse.docks[0].id
    access = warehouse.access_lane(dock)
    if access.a == dock:  # turn it round so that it leads into the dock
        access = replace(access, a=access.b, b=access.a, geometry=access.geometry[::-1])
    lanes = {**warehouse.lanes, access.id: replace(access, oneway=True)}
    cut = Warehouse(nodes=warehouse.nodes, lanes=lanes, name=warehouse.name)
    assert total_length(cut, [(dock, legs[0][1])]) == float("inf")
