"""The GoTo protocol's messages as frozen dataclasses, and the one error type of the protocol.

A message that exists is valid: every constructor checks its fields (ids, finite numbers in
range, positive seq ids, printable text), so the codec can never put a line on the wire that the
other side would reject. Units are SI: metres, seconds, radians (CCW from +x). See PROTOCOL.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

PROTOCOL_VERSION = 1
SUPPORTED_VERSIONS = frozenset({PROTOCOL_VERSION})
UNASSIGNED = 0
"""The seq of a command not yet given to a session; `SupervisorSide.send` assigns the real one."""

MAX_ABS_NUMBER = 1e9
"""Bound on every real number on the wire: keeps lines short and 4-decimal formatting exact."""
MAX_ID_LENGTH = 64
MAX_TOKEN_LENGTH = 128
MAX_SEQ = 2**63 - 1

BAD_SYNTAX = "bad-syntax"
UNKNOWN_VERB = "unknown-verb"
BAD_ARG = "bad-arg"
BAD_ENCODING = "bad-encoding"
LINE_TOO_LONG = "line-too-long"
BAD_VERSION = "bad-version"
BAD_TOKEN = "bad-token"
UNEXPECTED = "unexpected"
DUPLICATE_SEQ = "duplicate-seq"
OUT_OF_ORDER = "out-of-order"
TIMEOUT = "timeout"
REFUSED = "refused"
ERROR_CODES = frozenset(
    {
        BAD_SYNTAX,
        UNKNOWN_VERB,
        BAD_ARG,
        BAD_ENCODING,
        LINE_TOO_LONG,
        BAD_VERSION,
        BAD_TOKEN,
        UNEXPECTED,
        DUPLICATE_SEQ,
        OUT_OF_ORDER,
        TIMEOUT,
        REFUSED,
    }
)
"""The documented codes (PROTOCOL.md). A peer may send others; they decode all the same."""


class ProtocolError(ValueError):
    """A line or message that breaks the protocol; `code` is one of ERROR_CODES.

    `str()` is `"<code>: <detail>"`; `detail` alone is what goes into an ERROR reply.
    """

    def __init__(self, code: str, detail: str) -> None:
        super().__init__(f"{code}: {detail}")
        self.code = code
        self.detail = detail


def quote(value: str, limit: int = 40) -> str:
    """Show a peer's value in an error detail: escaped (no control chars), cut to `limit`."""
    return repr(value[:limit]) + ("..." if len(value) > limit else "")


def _is_word(value: str) -> bool:
    return all(ch.isprintable() and ch not in " =" for ch in value)


def _check_id(verb: str, name: str, value: str, limit: int = MAX_ID_LENGTH) -> None:
    if not isinstance(value, str) or not value:
        raise ProtocolError(BAD_ARG, f"{verb}: {name} must not be empty")
    if len(value) > limit:
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={quote(value)} is longer than {limit}")
    if not _is_word(value):
        raise ProtocolError(
            BAD_ARG, f"{verb}: {name}={quote(value)} contains a space, '=' or a control character"
        )


def _check_text(verb: str, name: str, value: str, required: bool) -> None:
    if required and not value:
        raise ProtocolError(BAD_SYNTAX, f"{verb}: {name} is missing")
    if value != value.strip(" "):
        raise ProtocolError(BAD_ARG, f"{verb}: {name} must not start or end with a space")
    if not all(ch.isprintable() for ch in value):
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={quote(value)} contains a control character")


def _real(verb: str, name: str, value: float) -> float:
    number = float(value)
    if not math.isfinite(number):
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={value!r} is not a finite number")
    if abs(number) >= MAX_ABS_NUMBER:
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={value!r} is out of range (|v| < 1e9)")
    return number


def _positive(verb: str, name: str, value: float) -> float:
    number = _real(verb, name, value)
    if number <= 0:
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={value!r} must be greater than 0")
    return number


def _count(verb: str, name: str, value: int, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={value!r} is not an integer")
    if not minimum <= value <= MAX_SEQ:
        raise ProtocolError(
            BAD_ARG, f"{verb}: {name}={value} must be between {minimum} and {MAX_SEQ}"
        )


def _seq(verb: str, value: int) -> None:
    """Commands may carry UNASSIGNED until a session numbers them; the codec refuses that."""
    _count(verb, "seq", value, UNASSIGNED)


def _set(obj: object, name: str, value: object) -> None:
    object.__setattr__(obj, name, value)


# Vehicle -> supervisor


@dataclass(frozen=True)
class Hello:
    """First line from a vehicle: who it is, which protocol version, its token and wished dock."""

    VERB: ClassVar[str] = "HELLO"
    vehicle_id: str
    version: int = PROTOCOL_VERSION
    token: str | None = None
    dock: str | None = None

    def __post_init__(self) -> None:
        _check_id(self.VERB, "vehicle_id", self.vehicle_id)
        _count(self.VERB, "version", self.version, 1)
        if self.token is not None:
            _check_id(self.VERB, "token", self.token, MAX_TOKEN_LENGTH)
        if self.dock is not None:
            _check_id(self.VERB, "dock", self.dock)


@dataclass(frozen=True)
class Pose:
    """Where the vehicle is: t on its own simulated clock (s), x/y (m), theta (rad CCW from +x).

    `speed` is the signed forward speed (m/s) if known; `load` the pallet on board, None if none.
    """

    VERB: ClassVar[str] = "POSE"
    t: float
    x: float
    y: float
    theta: float
    speed: float | None = None
    load: str | None = None

    def __post_init__(self) -> None:
        for name in ("t", "x", "y", "theta"):
            _set(self, name, _real(self.VERB, name, getattr(self, name)))
        if self.speed is not None:
            _set(self, "speed", _real(self.VERB, "v", self.speed))
        if self.load is not None:
            _check_id(self.VERB, "load", self.load)
            if self.load == "-":
                raise ProtocolError(BAD_ARG, f"{self.VERB}: load '-' means no pallet: use None")


@dataclass(frozen=True)
class Ack:
    """The command with this seq, and every one before it, was received (cumulative)."""

    VERB: ClassVar[str] = "ACK"
    seq: int

    def __post_init__(self) -> None:
        _count(self.VERB, "seq", self.seq, 1)


@dataclass(frozen=True)
class Done:
    """The command completed: a GOTO reached its last released waypoint, a LIFT/DROP finished."""

    VERB: ClassVar[str] = "DONE"
    seq: int

    def __post_init__(self) -> None:
        _count(self.VERB, "seq", self.seq, 1)


@dataclass(frozen=True)
class Fail:
    """The command cannot be done; `reason` is free text for a human."""

    VERB: ClassVar[str] = "FAIL"
    seq: int
    reason: str

    def __post_init__(self) -> None:
        _count(self.VERB, "seq", self.seq, 1)
        _check_text(self.VERB, "reason", self.reason, required=True)


@dataclass(frozen=True)
class Contact:
    """Total wall contacts since the vehicle started (never decreases)."""

    VERB: ClassVar[str] = "CONTACT"
    count: int

    def __post_init__(self) -> None:
        _count(self.VERB, "count", self.count, 0)


@dataclass(frozen=True)
class Pong:
    """Answer to PING n, echoing n."""

    VERB: ClassVar[str] = "PONG"
    n: int

    def __post_init__(self) -> None:
        _count(self.VERB, "n", self.n, 0)


# Supervisor -> vehicle


@dataclass(frozen=True)
class Welcome:
    """Handshake accepted: the agreed version, the time scale and the vehicle's dock.

    `scale` is simulated seconds per wall second. x/y/theta (all or none) is the dock pose, where
    a simulated vehicle starts.
    """

    VERB: ClassVar[str] = "WELCOME"
    vehicle_id: str
    version: int
    scale: float
    dock: str
    x: float | None = None
    y: float | None = None
    theta: float | None = None

    def __post_init__(self) -> None:
        _check_id(self.VERB, "vehicle_id", self.vehicle_id)
        _count(self.VERB, "version", self.version, 1)
        _set(self, "scale", _positive(self.VERB, "scale", self.scale))
        _check_id(self.VERB, "dock", self.dock)
        pose = (self.x, self.y, self.theta)
        if any(v is None for v in pose) and any(v is not None for v in pose):
            raise ProtocolError(BAD_ARG, f"{self.VERB}: give all of x, y, theta or none")
        for name, value in zip(("x", "y", "theta"), pose, strict=True):
            if value is not None:
                _set(self, name, _real(self.VERB, name, value))


WAYPOINTS_PER_GOTO = 30
"""Waypoints one GOTO may carry: 30 fit in a line whatever their values (PROTOCOL.md)."""


def gotos(waypoints: tuple[tuple[float, float], ...]) -> list[GoTo]:
    """A path as the GOTOs that release it, in order: one per WAYPOINTS_PER_GOTO waypoints
    (the vehicle drives through the joins without stopping; the last one's DONE is the path's)."""
    return [
        GoTo(UNASSIGNED, waypoints[i : i + WAYPOINTS_PER_GOTO])
        for i in range(0, len(waypoints), WAYPOINTS_PER_GOTO)
    ]


@dataclass(frozen=True)
class GoTo:
    """Release a path: drive through `waypoints` (x, y in m) in order, stop at the last one.

    A later GOTO extends the released path from its end; a vehicle that gets the extension
    before it arrives must not stop in between. `max_speed` (m/s) caps the speed if given.
    """

    VERB: ClassVar[str] = "GOTO"
    seq: int = UNASSIGNED
    waypoints: tuple[tuple[float, float], ...] = field(default=())
    max_speed: float | None = None

    def __post_init__(self) -> None:
        _seq(self.VERB, self.seq)
        points = tuple(
            (_real(self.VERB, f"waypoint {i} x", p[0]), _real(self.VERB, f"waypoint {i} y", p[1]))
            for i, p in enumerate(self.waypoints, start=1)
        )
        if not points:
            raise ProtocolError(BAD_SYNTAX, f"{self.VERB}: at least one waypoint <x>,<y> needed")
        _set(self, "waypoints", points)
        if self.max_speed is not None:
            _set(self, "max_speed", _positive(self.VERB, "speed", self.max_speed))


@dataclass(frozen=True)
class Lift:
    """Lift the pallet the vehicle is standing under."""

    VERB: ClassVar[str] = "LIFT"
    seq: int = UNASSIGNED

    def __post_init__(self) -> None:
        _seq(self.VERB, self.seq)


@dataclass(frozen=True)
class Drop:
    """Set the carried pallet down where the vehicle stands."""

    VERB: ClassVar[str] = "DROP"
    seq: int = UNASSIGNED

    def __post_init__(self) -> None:
        _seq(self.VERB, self.seq)


@dataclass(frozen=True)
class Stop:
    """Brake now and forget every released waypoint not yet reached (hold and cancel in one)."""

    VERB: ClassVar[str] = "STOP"
    seq: int = UNASSIGNED

    def __post_init__(self) -> None:
        _seq(self.VERB, self.seq)


@dataclass(frozen=True)
class Ping:
    """Are you there? The vehicle answers PONG n."""

    VERB: ClassVar[str] = "PING"
    n: int

    def __post_init__(self) -> None:
        _count(self.VERB, "n", self.n, 0)


# Both directions


@dataclass(frozen=True)
class Error:
    """The peer's last line (or its behaviour) broke the protocol; `code` says how."""

    VERB: ClassVar[str] = "ERROR"
    code: str
    text: str

    def __post_init__(self) -> None:
        _check_id(self.VERB, "code", self.code)
        _check_text(self.VERB, "text", self.text, required=True)


@dataclass(frozen=True)
class Bye:
    """The sender closes the connection; `reason` may be empty."""

    VERB: ClassVar[str] = "BYE"
    reason: str = ""

    def __post_init__(self) -> None:
        _check_text(self.VERB, "reason", self.reason, required=False)


Command = GoTo | Lift | Drop | Stop
"""Supervisor messages that carry a seq, are ACKed by the vehicle and resent until they are."""
VehicleMessage = Hello | Pose | Ack | Done | Fail | Contact | Pong | Error | Bye
SupervisorMessage = Welcome | GoTo | Lift | Drop | Stop | Ping | Error | Bye
Message = VehicleMessage | SupervisorMessage
