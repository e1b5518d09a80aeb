"""Whatever a peer sends, a session answers with valid lines and never raises."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from protocol import SupervisorSide, VehicleSide, decode

_LINES = st.sampled_from(
    [
        b"HELLO agv1 1 dock=D\n",
        b"WELCOME agv1 1 scale=1 dock=D\n",
        b"POSE 1 2 3 4\n",
        b"ACK 1\n",
        b"GOTO 1 1,2\n",
        b"LIFT 2\n",
        b"PING 1\n",
        b"BYE\n",
        b"\r\n",
    ]
)
_CHUNKS = st.lists(st.binary(max_size=80) | _LINES, max_size=20)


@given(_CHUNKS)
def test_supervisor_side_survives_any_bytes(chunks: list[bytes]) -> None:
    side = SupervisorSide()
    side.receive(b"HELLO agv1 1 dock=D\n", now=0.0)
    for now, chunk in enumerate(chunks, start=1):
        side.receive(chunk, now=float(now))
        side.poll(float(now))
    for line in side.data_to_send().splitlines():
        decode(line)


@given(_CHUNKS)
def test_vehicle_side_survives_any_bytes(chunks: list[bytes]) -> None:
    side = VehicleSide("agv1")
    side.hello()
    side.receive(b"WELCOME agv1 1 scale=1 dock=D\n", now=0.0)
    for now, chunk in enumerate(chunks, start=1):
        side.receive(chunk, now=float(now))
    for line in side.data_to_send().splitlines():
        decode(line)
