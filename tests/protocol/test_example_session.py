"""The example session in protocol/PROTOCOL.md, replayed through both session classes.

Each side either produces the documented line by itself (WELCOME, ACK, PONG, ERROR) or the
test makes it send that message; every line is then fed, as bytes, to the other side. So the
document and the implementation cannot drift apart.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from protocol import (
    Dock,
    Drop,
    GoTo,
    Hello,
    Lift,
    Message,
    ProtocolError,
    ProtocolViolation,
    Stop,
    SupervisorSide,
    VehicleSide,
    decode,
)

PROTOCOL_MD = Path(__file__).resolve().parents[2] / "protocol" / "PROTOCOL.md"


def _transcript() -> list[tuple[str, str]]:
    text = PROTOCOL_MD.read_text(encoding="utf-8").split("## Example session", 1)[1]
    block = text.split("```", 2)[1]
    return [(line[0], line[3:]) for line in block.splitlines() if line[:3] in ("V> ", "S> ")]


def _unassigned(msg: Message) -> Message:
    """A documented command with its seq cleared, for the supervisor to number it again."""
    if isinstance(msg, GoTo):
        return GoTo(waypoints=msg.waypoints, max_speed=msg.max_speed)
    if isinstance(msg, Lift | Drop | Stop):
        return type(msg)()
    return msg


def _produce(
    send: Callable[[Any], object], outgoing: Callable[[], bytes], queued: list[str], line: str
) -> None:
    """Check that a side writes `line`: it queued it by itself, or the test makes it send it.

    A line that does not decode is one a person typed by hand; it is written as it is.
    """
    if not queued:
        try:
            msg = decode(line)
        except ProtocolError:
            return
        send(_unassigned(msg))
        queued.extend(outgoing().decode().splitlines())
    assert queued.pop(0) == line


def test_documented_example_session_is_what_the_sessions_do() -> None:
    supervisor = SupervisorSide(
        time_scale=10.0, admit=lambda hello: Dock(hello.dock or "", (2.0, 1.5, 1.5708))
    )
    vehicle = VehicleSide("agv1", dock="Dock-1")
    from_vehicle = vehicle.hello().decode().splitlines()
    from_supervisor: list[str] = []
    events: list[object] = []
    for now, (who, line) in enumerate(_transcript()):
        if who == "V":
            _produce(vehicle.send, vehicle.data_to_send, from_vehicle, line)
            events += supervisor.receive(line.encode() + b"\n", float(now))
            from_supervisor += supervisor.data_to_send().decode().splitlines()
        else:
            _produce(supervisor.send, supervisor.data_to_send, from_supervisor, line)
            vehicle.receive(line.encode() + b"\n", float(now))
            from_vehicle += vehicle.data_to_send().decode().splitlines()
    assert from_vehicle == [] and from_supervisor == []
    assert events[0] == Hello("agv1", 1, None, "Dock-1")
    assert [e.error.code for e in events if isinstance(e, ProtocolViolation)] == ["bad-syntax"]
    assert supervisor.unacknowledged == ()
    assert supervisor.should_close and vehicle.should_close


def test_silent_vehicle_in_the_example_gets_pinged_by_poll() -> None:
    supervisor = SupervisorSide(ping_after=2.0)
    supervisor.receive(b"HELLO agv1 1 dock=Dock-1\n", now=0.0)
    supervisor.data_to_send()
    supervisor.poll(now=2.0)
    assert supervisor.data_to_send() == b"PING 1\n"
