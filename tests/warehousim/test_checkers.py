"""The footprint checker looks only at nearby pairs; these check it misses none."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from warehouse.agv import AgvSpec
from warehouse.footprint import footprints_overlap
from warehousim.checkers import NEAR_M, FootprintChecker, near_pairs

coordinate = st.floats(min_value=-60.0, max_value=60.0, allow_nan=False)
pose = st.tuples(coordinate, coordinate, st.floats(min_value=-math.pi, max_value=math.pi))
fleet = st.dictionaries(st.text("abcdefgh", min_size=1, max_size=3), pose, max_size=40)


@given(fleet)
def test_near_pairs_holds_every_pair_within_the_radius(poses):
    near = set(near_pairs(poses, NEAR_M))
    for a in poses:
        for b in poses:
            if a < b and math.dist(poses[a][:2], poses[b][:2]) < NEAR_M:
                assert (a, b) in near


@given(fleet)
def test_near_pairs_are_the_pairs_in_neighbouring_cells_once_each_in_order(poses):
    def cell(name):
        return (math.floor(poses[name][0] / NEAR_M), math.floor(poses[name][1] / NEAR_M))

    near = near_pairs(poses, NEAR_M)
    expected = [
        (a, b)
        for a in sorted(poses)
        for b in sorted(poses)
        if a < b and max(abs(p - q) for p, q in zip(cell(a), cell(b), strict=True)) <= 1
    ]
    assert near == expected


@given(fleet)
def test_checker_finds_the_overlaps_and_closest_approach_of_all_pairs(poses):
    agv = AgvSpec()
    checker = FootprintChecker(agv)
    checker.check(0.0, poses)
    names = sorted(poses)
    distances = [math.dist(poses[a][:2], poses[b][:2]) for a in names for b in names if a < b]
    if distances and min(distances) < NEAR_M:
        assert checker.min_gap_m == min(distances)
    else:
        assert checker.min_gap_m >= NEAR_M
    overlapping = sum(1 for v in checker.violations if v.kind == "collision")
    assert overlapping == sum(
        1
        for i, a in enumerate(names)
        for b in names[i + 1 :]
        if footprints_overlap(poses[a], poses[b], agv)
    )


def test_a_pair_that_parts_and_meets_again_is_reported_twice():
    checker = FootprintChecker(AgvSpec())
    together = {"a": (0.0, 0.0, 0.0), "b": (0.3, 0.0, 0.0)}
    apart = {"a": (0.0, 0.0, 0.0), "b": (30.0, 0.0, 0.0)}
    for poses in (together, together, apart, together):
        checker.check(0.0, poses)
    assert len(checker.violations) == 2
