"""The order stations are joined in (names compared with their numbers as numbers), and the
places a station's access lane may join the roadmap."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import LineString, Point

from warehouse.access import _attach_order, _candidates
from warehouse.draft import Draft
from warehouse.floorplan import StationMark
from warehouse.model import NodeKind


def _dock(name: str) -> StationMark:
    return StationMark(name, NodeKind.DOCK, 0.0, 0.0, None, 1)


def test_docks_are_joined_one_neighbour_after_the_other() -> None:
    names = ["Dock-10", "Dock-2", "Dock-1", "Dock-002x", "Dock-02"]
    ordered = sorted(names, key=lambda name: _attach_order(_dock(name)))
    assert ordered == ["Dock-1", "Dock-2", "Dock-02", "Dock-002x", "Dock-10"]


def test_a_name_with_thousands_of_digits_is_ordered_too() -> None:
    huge = "Dock-" + "9" * 5000  # int() refuses strings this long
    ordered = sorted(
        ["Dock-" + "1" + "0" * 4999, huge, "Dock-3"], key=lambda n: _attach_order(_dock(n))
    )
    assert ordered == ["Dock-3", "Dock-" + "1" + "0" * 4999, huge]


_grid_points = st.tuples(st.integers(0, 40), st.integers(0, 40))
_chains = st.lists(
    st.lists(_grid_points, min_size=2, max_size=4, unique=True),
    min_size=1,
    max_size=5,
)


@given(_chains, st.floats(0.0, 30.0), st.tuples(st.floats(0.0, 40.0), st.floats(0.0, 40.0)))
def test_the_near_candidates_come_in_the_order_all_lanes_give_them(
    chains: list[list[tuple[int, int]]], within: float, station: tuple[float, float]
) -> None:
    """Leaving far lanes out (`within`) keeps every candidate up to `within` from the station
    and their nearest-first order, so a bay is looked for near the station first."""
    draft = Draft.from_chains([LineString([(float(x), float(y)) for x, y in c]) for c in chains])
    origin = np.array(station)

    def near(within_lanes: float) -> list[tuple[str, object, float]]:
        points, targets = _candidates(draft, Point(station), within_lanes)
        distance = np.linalg.norm(points - origin, axis=1)
        order = np.argsort(distance, kind="stable")
        return [targets[i] for i in order if distance[i] <= within]

    assert near(within + 1.0) == near(math.inf)
