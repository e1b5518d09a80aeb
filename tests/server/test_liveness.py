"""A vehicle silent for `lost_after_s` wall seconds is lost, whatever it speaks."""

from __future__ import annotations

from server.liveness import Liveness


def test_a_vehicle_is_silent_once_not_heard_for_the_whole_period() -> None:
    liveness = Liveness(lost_after_s=5.0)
    liveness.heard("v1", 10.0)
    liveness.heard("v2", 12.0)
    assert liveness.silent(14.9) == []
    assert liveness.silent(15.0) == ["v1"]
    liveness.heard("v1", 15.0)  # heard again: the period starts anew
    assert liveness.silent(17.0) == ["v2"]
    liveness.forget("v2")
    assert liveness.silent(30.0) == ["v1"]
