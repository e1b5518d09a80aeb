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
