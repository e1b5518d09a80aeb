"""Specification of the supervisor's end: handshake, seq numbering, ACKs, resends, silence."""

from __future__ import annotations

from collections.abc import Sequence

import pytest

from protocol import (
    Ack,
    Bye,
    Dock,
    Done,
    GoTo,
    Hello,
    Lift,
    Ping,
    Pong,
    Pose,
    ProtocolError,
    ProtocolViolation,
    Stop,
    SupervisorSide,
    Welcome,
    decode,
)


def _lines(data: bytes) -> list[str]:
    return data.decode().splitlines()


def _ready(**kwargs: object) -> SupervisorSide:
    side = SupervisorSide(**kwargs)  # type: ignore[arg-type]
    side.receive(b"HELLO agv1 1 dock=Dock-1\n", now=0.0)
    side.data_to_send()
    return side


def _violation_codes(events: Sequence[object]) -> list[str]:
    return [e.error.code for e in events if isinstance(e, ProtocolViolation)]


def test_good_hello_is_answered_with_welcome_carrying_the_time_scale() -> None:
    side = SupervisorSide(time_scale=10.0)
    events = side.receive(b"HELLO agv1 1 dock=Dock-1\n", now=0.0)
    assert events == [Hello("agv1", 1, None, "Dock-1")]
    assert side.data_to_send() == b"WELCOME agv1 1 scale=10 dock=Dock-1\n"
    assert side.welcome == Welcome("agv1", 1, 10.0, "Dock-1")
    assert not side.should_close


def test_admit_chooses_the_dock_and_its_pose() -> None:
    side = SupervisorSide(admit=lambda hello: Dock("Dock-3", (1.0, 2.0, 0.5)))
    side.receive(b"HELLO agv7 1\n", now=0.0)
    assert side.data_to_send() == b"WELCOME agv7 1 scale=1 dock=Dock-3 x=1 y=2 theta=0.5\n"


def test_admit_may_refuse_a_vehicle_and_the_connection_closes() -> None:
    def admit(hello: Hello) -> Dock:
        raise ProtocolError("refused", f"HELLO: dock {hello.dock} is taken")

    side = SupervisorSide(admit=admit)
    events = side.receive(b"HELLO agv1 1 dock=Dock-1\n", now=0.0)
    assert _violation_codes(events) == ["refused"]
    assert side.data_to_send() == b"ERROR refused line 1: HELLO: dock Dock-1 is taken\n"
    assert side.should_close


def test_hello_without_dock_is_refused_when_nobody_assigns_docks() -> None:
    side = SupervisorSide()
    side.receive(b"HELLO agv1 1\n", now=0.0)
    assert _lines(side.data_to_send()) == [
        "ERROR refused line 1: HELLO: dock=<station> is required"
    ]
    assert side.should_close


@pytest.mark.parametrize(
    ("first_line", "reply"),
    [
        (b"POSE 0 1 2 3\n", "ERROR unexpected line 1: POSE: the first line must be HELLO"),
        (b"HELO agv1 1\n", "ERROR unknown-verb line 1: unknown verb 'HELO'"),
        (b"HELLO agv1 2 dock=D\n", "ERROR bad-version line 1: HELLO: version 2 not supported"),
        (b"HELLO agv1 1 dock=D\n", "ERROR bad-token line 1: HELLO: wrong or missing token"),
        (b"HELLO agv1 1 token=nope dock=D\n", "ERROR bad-token line 1: HELLO: wrong or missing"),
        (b"X" * 2000 + b"\n", "ERROR line-too-long line 1: line longer than 1024 bytes"),
    ],
)
def test_failed_handshake_gets_one_error_and_closes(first_line: bytes, reply: str) -> None:
    side = SupervisorSide(vehicle_token="s3cret")
    events = side.receive(first_line + b"HELLO agv1 1 token=s3cret dock=D\n", now=0.0)
    assert len(events) == 1 and isinstance(events[0], ProtocolViolation)
    lines = _lines(side.data_to_send())
    assert len(lines) == 1 and lines[0].startswith(reply)
    assert side.should_close
    assert side.receive(b"ACK 1\n", now=1.0) == []


def test_right_token_passes_and_per_vehicle_tokens_are_checked_by_id() -> None:
    shared = SupervisorSide(vehicle_token="s3cret")
    shared.receive(b"HELLO agv1 1 token=s3cret dock=D\n", now=0.0)
    per_vehicle = SupervisorSide(vehicle_token={"agv1": "a", "agv2": "b"})
    per_vehicle.receive(b"HELLO agv2 1 token=a dock=D\n", now=0.0)
    assert shared.welcome is not None
    assert per_vehicle.should_close and per_vehicle.welcome is None


def test_commands_get_increasing_seq_ids_from_one() -> None:
    side = _ready()
    assert side.send(GoTo(waypoints=((1, 2), (3, 4)))) == 1
    assert side.send(Lift()) == 2
    assert side.send(Stop()) == 3
    assert side.send(Ping(1)) is None
    assert _lines(side.data_to_send()) == ["GOTO 1 1,2 3,4", "LIFT 2", "STOP 3", "PING 1"]
    assert side.unacknowledged == (1, 2, 3)


def test_send_refuses_a_command_with_its_own_seq_and_sending_before_the_handshake() -> None:
    with pytest.raises(ValueError, match="seq is assigned by the session"):
        _ready().send(Lift(5))
    with pytest.raises(ValueError, match="connection is handshake"):
        SupervisorSide().send(Lift())


def test_ack_is_cumulative_and_a_repeated_ack_is_not_reported_again() -> None:
    side = _ready()
    for _ in range(3):
        side.send(Lift())
    assert side.receive(b"ACK 2\n", now=1.0) == [Ack(2)]
    assert side.unacknowledged == (3,)
    assert side.receive(b"ACK 2\n", now=1.1) == []
    assert side.receive(b"DONE 3\n", now=1.2) == [Done(3)]
    assert not side.unacknowledged


def test_ack_for_a_seq_never_sent_is_an_error_and_the_connection_goes_on() -> None:
    side = _ready()
    events = side.receive(b"ACK 9\n", now=1.0)
    assert _violation_codes(events) == ["unexpected"]
    assert side.data_to_send() == b"ERROR unexpected line 2: ACK: no command with seq 9 was sent\n"
    assert not side.should_close


def test_bad_line_after_the_handshake_gets_an_error_and_the_next_line_still_counts() -> None:
    side = _ready()
    events = side.receive(b"POSE 1 1,0 2 3\r\nPOSE 1 2 3 4\r\n", now=1.0)
    assert _violation_codes(events) == ["bad-arg"]
    assert events[1] == Pose(1, 2, 3, 4)
    assert side.data_to_send() == b"ERROR bad-arg line 2: POSE: x='1,0' is not a number\n"


def test_oversize_line_then_a_good_line() -> None:
    side = _ready()
    events = side.receive(b"POSE " + b"1" * 1100 + b"\nPOSE 1 2 3 4\n", now=1.0)
    assert _violation_codes(events) == ["line-too-long"]
    assert events[1] == Pose(1, 2, 3, 4)
    assert _lines(side.data_to_send()) == [
        "ERROR line-too-long line 2: line longer than 1024 bytes, discarded up to the next LF"
    ]


def test_supervisor_verbs_and_a_second_hello_from_the_vehicle_are_unexpected() -> None:
    side = _ready()
    events = side.receive(b"GOTO 1 1,2\nHELLO agv1 1 dock=D\nPING 3\n", now=1.0)
    assert _violation_codes(events) == ["unexpected"] * 3
    assert _lines(side.data_to_send()) == [
        "ERROR unexpected line 2: GOTO: is sent by the supervisor, not by a vehicle",
        "ERROR unexpected line 3: HELLO: the handshake is already done",
        "ERROR unexpected line 4: PING: is sent by the supervisor, not by a vehicle",
    ]


def test_pose_going_back_in_time_is_out_of_order() -> None:
    side = _ready()
    events = side.receive(b"POSE 5 0 0 0\nPOSE 4 0 0 0\nPOSE 5 1 0 0\n", now=1.0)
    assert _violation_codes(events) == ["out-of-order"]
    assert [e for e in events if isinstance(e, Pose)] == [Pose(5, 0, 0, 0), Pose(5, 1, 0, 0)]


def test_command_not_acked_is_resent_after_silence_then_reported_as_timeout() -> None:
    side = _ready(resend_after=2.0, max_attempts=3, ping_after=100.0, lost_after=100.0)
    side.send(GoTo(waypoints=((1, 2),)), now=10.0)
    side.data_to_send()
    assert side.poll(11.9) == [] and side.data_to_send() == b""
    assert side.poll(12.0) == [] and side.data_to_send() == b"GOTO 1 1,2\n"
    assert side.poll(14.0) == [] and side.data_to_send() == b"GOTO 1 1,2\n"
    events = side.poll(16.0)
    assert _violation_codes(events) == ["timeout"]
    assert "GOTO 1 not acknowledged after 3 sends" in str(events[0])
    assert side.unacknowledged == ()
    assert side.data_to_send() == b""


def test_acked_command_is_not_resent() -> None:
    side = _ready(resend_after=2.0)
    side.send(Lift(), now=0.0)
    side.receive(b"ACK 1\n", now=0.5)
    side.data_to_send()
    side.poll(3.0)
    assert b"LIFT" not in side.data_to_send()


def test_silent_vehicle_is_pinged_then_lost() -> None:
    side = _ready(ping_after=2.0, lost_after=5.0)
    side.poll(1.9)
    assert side.data_to_send() == b""
    side.poll(2.0)
    assert side.data_to_send() == b"PING 1\n"
    side.poll(3.0)
    assert side.data_to_send() == b""
    side.poll(4.0)
    assert side.data_to_send() == b"PING 2\n"
    assert not side.is_lost(4.9)
    assert side.is_lost(5.0)


def test_any_line_from_the_vehicle_resets_the_silence() -> None:
    side = _ready(lost_after=5.0)
    assert side.receive(b"PONG 1\n", now=4.0) == [Pong(1)]
    assert not side.is_lost(8.9)
    assert side.is_lost(9.0)


def test_bye_from_the_vehicle_closes_and_so_does_end_of_stream() -> None:
    side = _ready()
    assert side.receive(b"BYE battery low\n", now=1.0) == [Bye("battery low")]
    assert side.should_close
    other = _ready()
    assert other.receive(b"POSE 1 2 3 4", now=1.0) == []
    assert other.receive(b"", now=1.0) == [Pose(1, 2, 3, 4)]
    assert other.should_close


def test_every_error_reply_is_a_valid_line() -> None:
    side = _ready()
    side.receive(b"POSE " + "é".encode() * 500 + b"\nHELLO " + b"x" * 900 + b" 1\n", 1.0)
    for line in side.data_to_send().splitlines():
        assert decode(line).VERB == "ERROR"


def test_vehicle_missing_from_a_per_vehicle_token_table_is_refused() -> None:
    side = SupervisorSide(vehicle_token={"agv1": "a"})
    events = side.receive(b"HELLO stranger 1 dock=D\n", now=0.0)
    assert _violation_codes(events) == ["bad-token"]
    assert (
        side.data_to_send()
        == b"ERROR bad-token line 1: HELLO: no token is configured for stranger\n"
    )
    assert side.should_close


def test_dock_that_cannot_go_on_the_wire_refuses_the_vehicle_instead_of_crashing() -> None:
    side = SupervisorSide(admit=lambda hello: Dock("Dock 1"))
    events = side.receive(b"HELLO agv1 1\n", now=0.0)
    assert _violation_codes(events) == ["bad-arg"]
    assert b"WELCOME: dock='Dock 1' contains a space" in side.data_to_send()
    assert side.should_close


@pytest.mark.parametrize("scale", [0.0, -1.0, float("nan"), 1e12])
def test_time_scale_that_cannot_be_sent_is_refused_at_construction(scale: float) -> None:
    with pytest.raises(ValueError, match="time_scale"):
        SupervisorSide(time_scale=scale)


def test_a_chatty_vehicle_still_gets_pings_when_the_supervisor_has_been_quiet() -> None:
    side = _ready(ping_after=2.0, lost_after=5.0)
    for tenth in range(1, 25):  # POSE at 10 Hz, nothing sent back for 2.4 s
        now = tenth / 10
        side.receive(f"POSE {now} 0 0 0\n".encode(), now=now)
        deadline = side.next_deadline()
        assert deadline is not None
        if now >= deadline:
            side.poll(now)
    assert _lines(side.data_to_send()) == ["PING 1"]


def test_next_deadline_is_the_earliest_resend_or_ping() -> None:
    side = _ready(resend_after=1.0, ping_after=2.0)
    assert side.next_deadline() == 2.0
    side.send(Lift(), now=0.5)
    assert side.next_deadline() == 1.5
    side.receive(b"ACK 1\n", now=0.6)
    assert side.next_deadline() == 2.5  # the LIFT reset the quiet time; the ACK the silence


def test_bad_lines_get_rate_limited_replies_and_a_flood_closes_the_connection() -> None:
    side = _ready(max_bad_lines=50, error_replies_per_s=2.0)
    side.receive(b"POSE 1 2\n" * 30, now=1.0)
    replies = _lines(side.data_to_send())
    assert len(replies) == 10 and all(r.startswith("ERROR bad-syntax") for r in replies)
    assert not side.should_close
    side.receive(b"POSE 1 2\n", now=2.0)  # a second later: two more replies may go out
    assert len(_lines(side.data_to_send())) == 1
    side.receive(b"POSE 1 2\n" * 30, now=2.0)
    assert _lines(side.data_to_send())[-2:] == [
        "ERROR bad-syntax too many bad lines: closing",
        "BYE too many bad lines",
    ]
    assert side.should_close
