"""Specification of a vehicle's end: HELLO, WELCOME, seq order, duplicates, automatic replies."""

from __future__ import annotations

import pytest

from protocol import (
    Done,
    Error,
    GoTo,
    Lift,
    Ping,
    Pose,
    ProtocolViolation,
    VehicleSide,
    Welcome,
)

WELCOME = b"WELCOME agv1 1 scale=10 dock=Dock-1 x=2 y=1.5 theta=0\n"


def _ready() -> VehicleSide:
    side = VehicleSide("agv1", dock="Dock-1")
    side.hello()
    side.receive(WELCOME, now=0.0)
    return side


def test_hello_carries_id_version_token_and_dock() -> None:
    side = VehicleSide("agv1", token="s3cret", dock="Dock-1")
    assert side.hello() == b"HELLO agv1 1 token=s3cret dock=Dock-1\n"
    with pytest.raises(ValueError, match="already sent"):
        side.hello()


def test_welcome_gives_time_scale_and_dock_pose() -> None:
    side = VehicleSide("agv1")
    side.hello()
    assert side.receive(WELCOME, now=0.0) == [Welcome("agv1", 1, 10.0, "Dock-1", 2, 1.5, 0)]
    assert side.welcome is not None and side.welcome.scale == 10.0


def test_error_instead_of_welcome_ends_the_connection() -> None:
    side = VehicleSide("agv1")
    side.hello()
    events = side.receive(b"ERROR bad-token line 1: HELLO: wrong or missing token\n", now=0.0)
    assert events == [Error("bad-token", "line 1: HELLO: wrong or missing token")]
    assert side.should_close
    assert side.data_to_send() == b""


def test_welcome_for_another_vehicle_is_refused_and_closes() -> None:
    side = VehicleSide("agv1")
    side.hello()
    events = side.receive(b"WELCOME agv2 1 scale=1 dock=D\n", now=0.0)
    assert isinstance(events[0], ProtocolViolation)
    assert side.should_close
    assert side.data_to_send().startswith(b"ERROR unexpected line 1: WELCOME: for agv2")


def test_commands_are_acked_at_once_and_reported() -> None:
    side = _ready()
    events = side.receive(b"GOTO 1 2,4 6,4 speed=1.5\nLIFT 2\n", now=1.0)
    assert events == [GoTo(1, ((2, 4), (6, 4)), 1.5), Lift(2)]
    assert side.data_to_send() == b"ACK 1\nACK 2\n"
    assert side.last_seq == 2


def test_duplicate_seq_is_acked_again_but_not_reported_twice() -> None:
    side = _ready()
    side.receive(b"LIFT 1\n", now=1.0)
    side.data_to_send()
    assert side.receive(b"LIFT 1\n", now=2.0) == []
    assert side.data_to_send() == b"ACK 1\n"


def test_seq_that_skips_one_is_out_of_order_and_not_acked() -> None:
    side = _ready()
    events = side.receive(b"LIFT 2\n", now=1.0)
    assert [e.error.code for e in events if isinstance(e, ProtocolViolation)] == ["out-of-order"]
    assert side.data_to_send() == b"ERROR out-of-order line 2: LIFT 2: expected seq 1\n"
    assert side.last_seq == 0
    assert side.receive(b"LIFT 1\nLIFT 2\n", now=2.0) == [Lift(1), Lift(2)]


def test_ping_is_answered_with_pong() -> None:
    side = _ready()
    assert side.receive(b"PING 4\n", now=1.0) == [Ping(4)]
    assert side.data_to_send() == b"PONG 4\n"


def test_bad_line_from_the_supervisor_gets_an_error_and_the_connection_goes_on() -> None:
    side = _ready()
    events = side.receive(b"GOTO 1 1;2\nPOSE 1 2 3 4\nLIFT 1\n", now=1.0)
    assert [type(e).__name__ for e in events] == ["ProtocolViolation", "ProtocolViolation", "Lift"]
    assert side.data_to_send().decode().splitlines() == [
        "ERROR bad-arg line 2: GOTO: waypoint 1 '1;2' is not <x>,<y>",
        "ERROR unexpected line 3: POSE: is not sent to a vehicle now",
        "ACK 1",
    ]
    assert not side.should_close


def test_send_queues_vehicle_messages_and_refuses_done_for_an_unknown_seq() -> None:
    side = _ready()
    side.send(Pose(0.5, 2, 1.5, 0, speed=0.0))
    assert side.data_to_send() == b"POSE 0.5 2 1.5 0 v=0\n"
    with pytest.raises(ValueError, match="DONE 1: no such command"):
        side.send(Done(1))


def test_send_before_welcome_is_refused() -> None:
    side = VehicleSide("agv1")
    with pytest.raises(ValueError, match="connection is start"):
        side.send(Pose(0, 0, 0, 0))


def test_supervisor_silent_for_lost_after_means_lost() -> None:
    side = VehicleSide("agv1", lost_after=5.0, now=10.0)
    side.hello()
    side.receive(WELCOME, now=11.0)
    assert not side.is_lost(15.9)
    assert side.is_lost(16.0)
