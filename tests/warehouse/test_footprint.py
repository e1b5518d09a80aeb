"""The shared footprint test: two AGVs in a row, side by side, crossed, and overlapping."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from warehouse.agv import AGV
from warehouse.footprint import footprint_gap, footprints_overlap


def test_two_agvs_queued_a_slot_apart_are_0_3_m_apart() -> None:
    gap = footprint_gap((0.0, 0.0, 0.0), (AGV.length_m + 0.3, 0.0, 0.0), AGV)
    assert gap == pytest.approx(0.3)


def test_side_by_side_touching_is_no_overlap_and_closer_is() -> None:
    assert not footprints_overlap((0.0, 0.0, 0.0), (0.0, AGV.width_m, 0.0), AGV)
    assert footprints_overlap((0.0, 0.0, 0.0), (0.0, AGV.width_m - 0.05, 0.0), AGV)
    assert footprint_gap((0.0, 0.0, 0.0), (0.0, AGV.width_m - 0.05, 0.0), AGV) == pytest.approx(
        -0.05
    )


def test_crossed_at_right_angles_in_one_spot_overlap() -> None:
    assert footprints_overlap((1.0, 1.0, 0.0), (1.2, 1.1, math.pi / 2), AGV)


@given(
    st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi)
)
def test_the_gap_never_exceeds_the_centre_distance(
    x: float, y: float, ha: float, hb: float
) -> None:
    assert footprint_gap((0.0, 0.0, ha), (x, y, hb), AGV) <= math.hypot(x, y) + 1e-9
