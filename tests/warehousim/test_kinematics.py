"""The exact speed profiles WAREHOUSim's event times come from."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from warehousim.kinematics import Profile


def test_long_trip_accelerates_cruises_and_brakes_to_the_target():
    profile = Profile.stop_at(0.0, 0.0, 0.0, 20.0, vmax=2.0, accel=1.0)
    # 2 s up (2 m), 8 s cruise (16 m), 2 s down (2 m)
    assert profile.end_time == pytest.approx(12.0)
    assert profile.s(1.0) == pytest.approx(0.5)
    assert profile.v(5.0) == pytest.approx(2.0)
    assert profile.s(profile.end_time) == pytest.approx(20.0)
    assert profile.v(profile.end_time) == pytest.approx(0.0)


def test_short_trip_never_reaches_top_speed():
    profile = Profile.stop_at(0.0, 0.0, 0.0, 2.0, vmax=2.0, accel=1.0)
    assert profile.v(profile.end_time / 2) == pytest.approx(math.sqrt(2.0))
    assert profile.end_time == pytest.approx(2 * math.sqrt(2.0))


def test_extending_a_moving_target_keeps_the_speed():
    first = Profile.stop_at(0.0, 0.0, 0.0, 10.0, vmax=2.0, accel=1.0)
    second = Profile.stop_at(4.0, first.s(4.0), first.v(4.0), 30.0, vmax=2.0, accel=1.0)
    assert second.v(4.0) == pytest.approx(2.0)
    assert second.v(6.0) == pytest.approx(2.0)


def test_time_at_is_none_beyond_the_stop():
    profile = Profile.stop_at(0.0, 0.0, 0.0, 5.0, vmax=2.0, accel=1.0)
    assert profile.time_at(5.5) is None
    assert profile.time_at(0.0) == 0.0


@given(
    s0=st.floats(0, 100),
    v0=st.floats(0, 2),
    extra=st.floats(0, 60),
    probe=st.floats(0, 1),
)
def test_time_at_inverts_position(s0, v0, extra, probe):
    braking = v0 * v0 / 2
    target = s0 + braking + extra
    profile = Profile.stop_at(0.0, s0, v0, target, vmax=2.0, accel=1.0)
    s = s0 + probe * (target - s0)
    t = profile.time_at(s)
    assert t is not None
    assert profile.s(t) == pytest.approx(s, abs=1e-6)
    speeds = [profile.v(profile.end_time * k / 50) for k in range(51)]
    assert max(speeds) <= 2.0 + 1e-9


@given(
    v0=st.floats(0, 2),
    extra=st.floats(0.5, 40),
    cap_from=st.floats(0, 1),
    cap_len=st.floats(0.05, 5),
    cap=st.floats(0.2, 2.5),
)
def test_a_capped_stretch_is_driven_at_most_at_its_cap(v0, extra, cap_from, cap_len, cap):
    target = v0 * v0 / 2 + extra
    lo = v0 * v0 / 2 + cap_from * extra  # a cap the vehicle can still meet by braking
    hi = min(lo + cap_len, target)
    profile = Profile.stop_at(0.0, 0.0, v0, target, vmax=2.0, accel=1.0, caps=[(lo, hi, cap)])
    assert profile.target == pytest.approx(target)
    assert profile.s(profile.end_time + 1) == pytest.approx(target, abs=1e-6)
    steps = 400
    for k in range(steps + 1):
        t = profile.end_time * k / steps
        s, v = profile.s(t), profile.v(t)
        assert v <= 2.0 + 1e-9
        if lo + 1e-6 < s < hi - 1e-6:
            assert v <= cap + 1e-6
    # continuous in position and speed from phase to phase, each within the acceleration limit
    for a, b in zip(profile.phases, profile.phases[1:], strict=False):
        assert b.t0 == pytest.approx(a.t1) and b.s0 == pytest.approx(a.s1, abs=1e-6)
        assert b.v0 == pytest.approx(a.v(a.t1), abs=1e-6)
        assert abs(a.accel) <= 1.0 + 1e-9


def test_without_caps_in_reach_the_profile_is_the_plain_one():
    plain = Profile.stop_at(0.0, 0.0, 0.0, 10.0, vmax=2.0, accel=1.0)
    capped = Profile.stop_at(0.0, 0.0, 0.0, 10.0, vmax=2.0, accel=1.0, caps=[(12.0, 13.0, 0.5)])
    assert capped.end_time == pytest.approx(plain.end_time)
    slowed = Profile.stop_at(0.0, 0.0, 0.0, 10.0, vmax=2.0, accel=1.0, caps=[(4.0, 5.0, 0.5)])
    assert slowed.end_time > plain.end_time + 1.0
