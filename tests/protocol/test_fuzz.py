"""Fuzzed GoTo lines: decode raises only ProtocolError, and a session fed damaged bytes in any
chunks never raises, reports ProtocolViolation events and sends only lines that decode.

The mutations are bench.mutations', the ones `python -m bench.fuzz` runs by the 100,000."""

from __future__ import annotations

import contextlib
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from bench.mutations import chunks, protocol_line
from protocol import (
    Message,
    ProtocolError,
    ProtocolViolation,
    SupervisorSide,
    VehicleSide,
    decode,
    encode,
)

FEW = settings(max_examples=150, deadline=None)


def decodes_or_refuses(line: bytes | str) -> None:
    """The property: a message that re-encodes, or a ProtocolError; nothing else."""
    with contextlib.suppress(ProtocolError):
        encode(decode(line))


@FEW
@given(st.randoms(use_true_random=False))
def test_mutated_line_decodes_or_raises_protocol_error(rng: random.Random) -> None:
    decodes_or_refuses(protocol_line(rng).data)


@FEW
@given(st.binary(max_size=1100))
def test_arbitrary_bytes_decode_or_raise_protocol_error(line: bytes) -> None:
    decodes_or_refuses(line)


@FEW
@given(st.text(max_size=300))
def test_arbitrary_text_decodes_or_raises_protocol_error(line: str) -> None:
    decodes_or_refuses(line)


def stream(rng: random.Random, lines: int) -> list[bytes]:
    data = b"".join(protocol_line(rng).data + rng.choice((b"\n", b"\r\n")) for _ in range(lines))
    return chunks(rng, data)


def sent_lines_decode(side: SupervisorSide | VehicleSide) -> None:
    for line in side.data_to_send().splitlines():
        decode(line)


@FEW
@given(st.randoms(use_true_random=False), st.booleans())
def test_supervisor_side_turns_damaged_bytes_into_violation_events(
    rng: random.Random, welcomed: bool
) -> None:
    side = SupervisorSide()
    if welcomed:
        side.receive(b"HELLO agv1 1 dock=Dock-1\n", now=0.0)
    for now, chunk in enumerate(stream(rng, 20), start=1):
        for event in side.receive(chunk, now=float(now)) + side.poll(now * 2.5):
            assert isinstance(event, ProtocolViolation | Message)
    side.receive(b"", now=1e6)
    sent_lines_decode(side)


@FEW
@given(st.randoms(use_true_random=False), st.booleans())
def test_vehicle_side_turns_damaged_bytes_into_violation_events(
    rng: random.Random, welcomed: bool
) -> None:
    side = VehicleSide("agv1")
    side.hello()
    if welcomed:
        side.receive(b"WELCOME agv1 1 scale=1 dock=Dock-1\n", now=0.0)
    for now, chunk in enumerate(stream(rng, 20), start=1):
        for event in side.receive(chunk, now=float(now)):
            assert isinstance(event, ProtocolViolation | Message)
    side.receive(b"", now=1e6)
    sent_lines_decode(side)
