"""Rows of stations closer than their junctions can be: found, joined from the middle out, and
the corridor depth their fanned bays need."""

from __future__ import annotations

import math

import pytest

from warehouse.floorplan import StationMark
from warehouse.model import NodeKind
from warehouse.rows import BAY_GAP_M, JUNCTION_GAP_M, MAX_LEAN, Row, tight_rows


def marks(*points: tuple[float, float]) -> tuple[StationMark, ...]:
    return tuple(
        StationMark(f"Dock-{i}", NodeKind.DOCK, x, y, None, i)
        for i, (x, y) in enumerate(points, start=1)
    )


def test_a_straight_row_closer_than_a_junction_gap_is_found_in_order() -> None:
    stations = marks((4.8, 0.7), (2.4, 0.7), (3.6, 0.7), (1.2, 0.7), (20, 0.7))
    (row,) = tight_rows(stations)
    along = ("Dock-4", "Dock-2", "Dock-3", "Dock-1")
    assert row.names in (along, along[::-1])
    assert row.spacing_m == pytest.approx(1.2)


def test_stations_a_junction_gap_apart_or_out_of_line_are_no_row() -> None:
    assert tight_rows(marks((0, 0.7), (JUNCTION_GAP_M, 0.7), (2 * JUNCTION_GAP_M, 0.7))) == []
    assert tight_rows(marks((0, 0.7), (1.5, 0.7), (1.5, 2.2))) == []  # a corner, not a row


def test_a_row_is_joined_from_its_middle_outward() -> None:
    assert Row(("a", "b", "c", "d", "e"), 1.5).middle_out() == ["c", "d", "b", "e", "a"]
    assert Row(("a", "b", "c", "d"), 1.5).middle_out() == ["b", "c", "a", "d"]


def test_the_fan_depth_follows_from_the_lean_two_bays_side_by_side_allow() -> None:
    row = Row(tuple("abcde"), 1.2)
    assert row.lean == pytest.approx(math.acos(BAY_GAP_M / 1.2))
    assert row.depth_m == pytest.approx(2 * (JUNCTION_GAP_M - 1.2) / math.tan(row.lean))
    assert Row(tuple("abcde"), 2.0).lean == MAX_LEAN
    assert Row(tuple("ab"), BAY_GAP_M - 0.01).depth_m == math.inf
