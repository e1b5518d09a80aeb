"""Specification of the line codec: canonical encoding, strict decoding, round trips."""

from __future__ import annotations

import contextlib
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st

from protocol import (
    MAX_LINE,
    Ack,
    Bye,
    Contact,
    Done,
    Drop,
    Error,
    Fail,
    GoTo,
    Hello,
    Lift,
    LineBuffer,
    Message,
    Ping,
    Pong,
    Pose,
    ProtocolError,
    Stop,
    Welcome,
    decode,
    encode,
)
from protocol.messages import gotos

_ID_CHARS = st.characters(
    blacklist_categories=("Cc", "Cf", "Cs", "Co", "Cn", "Zs", "Zl", "Zp"), blacklist_characters="="
)
ids = st.text(_ID_CHARS, min_size=1, max_size=20).filter(lambda s: s != "-")
texts = (
    st.text(st.characters(blacklist_categories=("Cc", "Cs", "Co", "Cn")), max_size=60)
    .map(lambda s: s.strip(" "))
    .filter(str.isprintable)
)
required_texts = texts.filter(bool)
reals = st.integers(-(10**12), 10**12).map(lambda k: k / 10_000)
positive_reals = st.integers(1, 10**12).map(lambda k: k / 10_000)
seqs = st.integers(1, 2**63 - 1)
counts = st.integers(0, 2**63 - 1)
versions = st.integers(1, 1000)
no_pose = (st.none(), st.none(), st.none())

messages: st.SearchStrategy[Message] = st.one_of(
    st.builds(Hello, ids, versions, st.none() | ids, st.none() | ids),
    st.builds(Pose, reals, reals, reals, reals, st.none() | reals, st.none() | ids),
    st.builds(Ack, seqs),
    st.builds(Done, seqs),
    st.builds(Fail, seqs, required_texts),
    st.builds(Contact, counts),
    st.builds(Pong, counts),
    st.builds(Ping, counts),
    st.builds(Welcome, ids, versions, positive_reals, ids, *no_pose),
    st.builds(Welcome, ids, versions, positive_reals, ids, reals, reals, reals),
    st.builds(
        GoTo,
        seqs,
        st.lists(st.tuples(reals, reals), min_size=1, max_size=20).map(tuple),
        st.none() | positive_reals,
    ),
    st.builds(Lift, seqs),
    st.builds(Drop, seqs),
    st.builds(Stop, seqs),
    st.builds(Error, ids, required_texts),
    st.builds(Bye, texts),
)


@given(messages)
def test_every_valid_message_survives_a_round_trip(msg: Message) -> None:
    line = encode(msg)
    assert line.endswith(b"\n") and line.count(b"\n") == 1
    assert decode(line) == msg


@given(st.binary(max_size=3000))
def test_random_bytes_through_line_buffer_and_decode_only_raise_protocol_error(data: bytes) -> None:
    buffer = LineBuffer()
    for item in buffer.feed(data) + buffer.close():
        if isinstance(item, str):
            with contextlib.suppress(ProtocolError):
                decode(item)


@given(st.text(max_size=200))
def test_random_text_decodes_or_raises_protocol_error(text: str) -> None:
    with contextlib.suppress(ProtocolError):
        decode(text)


@pytest.mark.parametrize(
    ("msg", "line"),
    [
        (Pose(1.23456, -0.00001, 10, 3.14159265), b"POSE 1.2346 0 10 3.1416\n"),
        (Pose(2, 1, 1, 0, speed=0.5, load="P7"), b"POSE 2 1 1 0 v=0.5 load=P7\n"),
        (GoTo(3, ((1, 2), (3.5, -4))), b"GOTO 3 1,2 3.5,-4\n"),
        (GoTo(4, ((0, 0),), max_speed=1.5), b"GOTO 4 0,0 speed=1.5\n"),
        (Welcome("agv1", 1, 10, "Dock-1"), b"WELCOME agv1 1 scale=10 dock=Dock-1\n"),
        (Hello("agv1", 1, token="s3cret"), b"HELLO agv1 1 token=s3cret\n"),
        (Fail(2, "pallet  missing"), b"FAIL 2 pallet  missing\n"),
        (Bye(), b"BYE\n"),
    ],
)
def test_encode_writes_compact_canonical_lines(msg: Message, line: bytes) -> None:
    assert encode(msg) == line


@pytest.mark.parametrize(
    ("line", "msg"),
    [
        ("pose 1 2 3 4", Pose(1, 2, 3, 4)),
        ("  Pose\t1  2 3 4  ", Pose(1, 2, 3, 4)),
        ("POSE 1 2 3 4 LOAD=- V=+1.5e0", Pose(1, 2, 3, 4, speed=1.5)),
        (b"ACK 7\r\n", Ack(7)),
        (b"DONE 7\n", Done(7)),
        ("hello agv1 1 dock=D token=t", Hello("agv1", 1, "t", "D")),
        ("GOTO 1 .5,-2.", GoTo(1, ((0.5, -2.0),))),
        ("ERROR bad-arg line 3: x is wrong", Error("bad-arg", "line 3: x is wrong")),
        ("BYE  going home ", Bye("going home")),
    ],
)
def test_decode_is_lenient_about_case_and_spacing(line: str | bytes, msg: Message) -> None:
    assert decode(line) == msg


@pytest.mark.parametrize(
    ("line", "code", "detail"),
    [
        ("", "bad-syntax", "empty line"),
        ("TELEPORT 1 2", "unknown-verb", "unknown verb 'TELEPORT'"),
        ("POSE 1 1,0 2 3", "bad-arg", "POSE: x='1,0' is not a number"),
        ("POSE nan 1 2 3", "bad-arg", "POSE: t='nan' is not a number"),
        ("POSE 1e999 1 2 3", "bad-arg", "POSE: t=inf is not a finite number"),
        ("POSE 1 2 3 1e9", "bad-arg", "POSE: theta=1000000000.0 is out of range"),
        ("POSE 1 2 3", "bad-syntax", "POSE: expected 4 fields, got 3 (usage: POSE <t>"),
        ("POSE 1 2 3 4 5", "bad-syntax", "POSE: expected 4 fields, got 5"),
        ("POSE 1 2 3 4 q=1", "bad-arg", "POSE: unknown option 'q' (known: load, v)"),
        ("POSE 1 2 3 4 v=1 v=2", "bad-arg", "POSE: option 'v' given twice"),
        ("POSE 1 2 3 4 v=", "bad-arg", "POSE: option 'v' has no value"),
        ("POSE 1 2 v=1 3 4", "bad-syntax", "POSE: field '3' after the options"),
        ("ACK 0", "bad-arg", "ACK: seq='0' must be 1 or more"),
        ("ACK -3", "bad-arg", "ACK: seq='-3' is not a whole number"),
        ("ACK 1.0", "bad-arg", "ACK: seq='1.0' is not a whole number"),
        ("ACK 123456789012345678901", "bad-arg", "is too large"),
        ("ACK 99999999999999999999", "bad-arg", "ACK: seq=99999999999999999999 must be between"),
        ("ACK", "bad-syntax", "ACK: expected 1 fields, got 0"),
        ("GOTO 1", "bad-syntax", "GOTO: expected at least 2 fields, got 1"),
        ("GOTO 1 1,2,3", "bad-arg", "GOTO: waypoint 1 '1,2,3' is not <x>,<y>"),
        ("GOTO 1 1,2 3;4", "bad-arg", "GOTO: waypoint 2 '3;4' is not <x>,<y>"),
        ("GOTO 1 1,2 x,4", "bad-arg", "GOTO: waypoint 2 x='x' is not a number"),
        ("GOTO 1 1,2 speed=0", "bad-arg", "GOTO: speed=0.0 must be greater than 0"),
        ("GOTO 1 1,2 speed=-1", "bad-arg", "GOTO: speed=-1.0 must be greater than 0"),
        ("HELLO", "bad-syntax", "HELLO: expected 2 fields, got 0"),
        ("HELLO agv1", "bad-syntax", "HELLO: expected 2 fields, got 1"),
        ("HELLO agv1 one", "bad-arg", "HELLO: version='one' is not a whole number"),
        ("HELLO agv\x011 1", "bad-arg", "HELLO: vehicle_id='agv\\x011' contains a space"),
        ("HELLO agv\u00a01 1", "bad-arg", "HELLO: vehicle_id='agv\\xa01' contains a space"),
        ("HELLO " + "a" * 65 + " 1", "bad-arg", "HELLO: vehicle_id='aaaa"),
        ("HELLO agv1 1 dock=", "bad-arg", "HELLO: option 'dock' has no value"),
        ("WELCOME agv1 1 dock=D", "bad-syntax", "WELCOME: option scale= is missing"),
        ("WELCOME agv1 1 scale=0 dock=D", "bad-arg", "WELCOME: scale=0.0 must be greater than 0"),
        (
            "WELCOME agv1 1 scale=1 dock=D x=1",
            "bad-arg",
            "WELCOME: give all of x, y, theta or none",
        ),
        ("FAIL 3", "bad-syntax", "FAIL: reason is missing"),
        ("FAIL", "bad-syntax", "FAIL: too few fields"),
        ("FAIL 3 bad\x07bell", "bad-arg", "FAIL: reason='bad\\x07bell' contains a control"),
        ("ERROR", "bad-syntax", "ERROR: too few fields"),
        ("CONTACT -1", "bad-arg", "CONTACT: count='-1' is not a whole number"),
        ("ACK 1\nACK 2", "bad-syntax", "more than one line"),
        (b"ACK \xff", "bad-encoding", "line is not UTF-8 (byte 4)"),
        (b"ACK " + b"1" * MAX_LINE, "line-too-long", "line longer than 1024 bytes"),
    ],
)
def test_bad_line_is_rejected_naming_field_and_reason(
    line: str | bytes, code: str, detail: str
) -> None:
    with pytest.raises(ProtocolError) as caught:
        decode(line)
    assert caught.value.code == code
    assert detail in caught.value.detail


def test_encode_refuses_a_line_longer_than_the_limit() -> None:
    path = tuple((123456.1234 + i, -654321.4321) for i in range(60))
    with pytest.raises(ProtocolError, match="line-too-long: GOTO: line of"):
        encode(GoTo(1, path))


def test_encode_refuses_a_command_without_seq() -> None:
    with pytest.raises(ProtocolError, match="seq is unassigned"):
        encode(Lift())


def test_encode_refuses_a_positive_value_that_rounds_to_zero() -> None:
    with pytest.raises(ProtocolError, match="rounds to 0"):
        encode(Welcome("agv1", 1, 0.00001, "D"))


def test_a_path_of_any_length_goes_out_as_gotos_that_each_fit_a_line() -> None:
    widest = tuple((-999999999.9999, -999999999.9999) for _ in range(95))
    commands = gotos(widest)
    assert [len(c.waypoints) for c in commands] == [30, 30, 30, 5]
    for seq, command in enumerate(commands, start=1):
        assert len(encode(replace(command, seq=seq))) <= MAX_LINE + 1  # and the LF
    assert sum((c.waypoints for c in commands), ()) == widest
