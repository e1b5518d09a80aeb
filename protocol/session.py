"""The two ends of one GoTo connection as sans-I/O state machines (in the style of h11).

Feed received bytes to `receive(data, now)`, act on the events it returns, and write whatever
`data_to_send()` gives back. No sockets, no clock: `now` is any monotonic time in seconds,
the same clock for every call on one session (the live shell passes wall time; a simulator
may pass its own). `receive(b"", now)` means the peer closed the stream.
"""

from __future__ import annotations

import hmac
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, replace
from enum import Enum

from protocol.codec import LineBuffer, decode, encode
from protocol.messages import (
    BAD_TOKEN,
    BAD_VERSION,
    OUT_OF_ORDER,
    PROTOCOL_VERSION,
    REFUSED,
    SUPPORTED_VERSIONS,
    TIMEOUT,
    UNASSIGNED,
    UNEXPECTED,
    Ack,
    Bye,
    Command,
    Contact,
    Done,
    Drop,
    Error,
    Fail,
    GoTo,
    Hello,
    Lift,
    Message,
    Ping,
    Pong,
    Pose,
    ProtocolError,
    Stop,
    SupervisorMessage,
    VehicleMessage,
    Welcome,
)

_MAX_ERROR_TEXT = 900


@dataclass(frozen=True)
class ProtocolViolation:
    """The peer broke the protocol; `line` is the 1-based line number on this connection."""

    error: ProtocolError
    line: int | None = None


@dataclass(frozen=True)
class Dock:
    """Where an admitted vehicle parks: its station and, if known, the pose (x, y, theta)."""

    station: str
    pose: tuple[float, float, float] | None = None


SupervisorEvent = VehicleMessage | ProtocolViolation
VehicleEvent = SupervisorMessage | ProtocolViolation


class _Phase(Enum):
    START = "start"
    HANDSHAKE = "handshake"
    READY = "ready"
    CLOSED = "closed"


class _Connection:
    """What both ends share: framing, the outgoing buffer, line numbers, silence, closing."""

    def __init__(self, now: float) -> None:
        self._buffer = LineBuffer()
        self._outgoing = bytearray()
        self._line = 0
        self._phase = _Phase.START
        self._last_received = now
        self._last_sent = now
        self._clock = now

    @property
    def should_close(self) -> bool:
        """True once the connection is finished: write data_to_send() one last time, close."""
        return self._phase is _Phase.CLOSED

    def data_to_send(self) -> bytes:
        """Everything queued since the last call, in order."""
        data = bytes(self._outgoing)
        self._outgoing.clear()
        return data

    def _tick(self, now: float) -> None:
        self._clock = max(self._clock, now)

    def _queue(self, msg: Message) -> None:
        self._outgoing += encode(msg)
        self._last_sent = self._clock
        if isinstance(msg, Bye):
            self._close()

    def _close(self) -> None:
        self._phase = _Phase.CLOSED

    def _messages(self, data: bytes, now: float) -> Iterator[Message | ProtocolViolation]:
        """Decode complete lines lazily, so `_line` is the current line while it is handled.

        An empty `data` is end of stream: a last line without LF counts, then the side closes.
        """
        self._tick(now)
        if data:
            self._last_received = now
            items = self._buffer.feed(data)
        else:
            items = self._buffer.close()
        for item in items:
            self._line += 1
            if isinstance(item, ProtocolError):
                yield ProtocolViolation(item, self._line)
            elif item.strip(" \t"):
                try:
                    yield decode(item)
                except ProtocolError as error:
                    yield ProtocolViolation(error, self._line)
        if not data:
            self._close()

    def _reply_error(self, violation: ProtocolViolation) -> None:
        """Tell the peer what was wrong with its line; the connection goes on."""
        where = f"line {violation.line}: " if violation.line is not None else ""
        text = (where + violation.error.detail)[:_MAX_ERROR_TEXT].strip(" ")
        self._queue(Error(violation.error.code, text))

    def _unexpected(self, msg: Message, why: str) -> ProtocolViolation:
        return ProtocolViolation(ProtocolError(UNEXPECTED, f"{msg.VERB}: {why}"), self._line)


@dataclass
class _Pending:
    command: Command
    sent_at: float
    attempts: int = 1


class SupervisorSide(_Connection):
    """The supervisor's end of one vehicle connection.

    Checks the handshake (first line HELLO, a supported version, the token when one is
    configured: one for all vehicles or a mapping vehicle id -> token), answers WELCOME, numbers
    commands, resends those not ACKed within `resend_after` seconds (`max_attempts` sends in all,
    then a `timeout` violation), PINGs a vehicle silent for `ping_after` seconds.

    `admit(hello)` decides the dock of an accepted vehicle; it may raise ProtocolError to refuse
    it (say, `refused`: dock taken). Without it, the vehicle must name its dock in HELLO.
    """

    def __init__(
        self,
        vehicle_token: str | Mapping[str, str] | None = None,
        time_scale: float = 1.0,
        *,
        admit: Callable[[Hello], Dock] | None = None,
        resend_after: float = 2.0,
        max_attempts: int = 3,
        ping_after: float = 2.0,
        lost_after: float = 5.0,
        max_bad_lines: int = 100,
        error_replies_per_s: float = 2.0,
        now: float = 0.0,
    ) -> None:
        if not 0.0001 <= time_scale < 1e9:
            raise ValueError(f"time_scale={time_scale!r} must be in [0.0001, 1e9)")
        super().__init__(now)
        self._phase = _Phase.HANDSHAKE
        self._token = vehicle_token
        self._scale = time_scale
        self._admit = admit or _dock_from_hello
        self._resend_after = resend_after
        self._max_attempts = max_attempts
        self._ping_after = ping_after
        self._lost_after = lost_after
        self._seq = UNASSIGNED
        self._pending: dict[int, _Pending] = {}
        self._ping = 0
        self._ping_sent_at: float | None = None
        self._last_pose_t: float | None = None
        self._budget = _BadLineBudget(max_bad_lines, error_replies_per_s, now)
        self.welcome: Welcome | None = None
        """The WELCOME sent, once the handshake succeeded (vehicle id, dock, scale)."""

    @property
    def unacknowledged(self) -> tuple[int, ...]:
        """Seq ids sent and not yet ACKed, oldest first."""
        return tuple(self._pending)

    def receive(self, data: bytes, now: float) -> list[SupervisorEvent]:
        events: list[SupervisorEvent] = []
        for item in self._messages(data, now):
            if self._phase is _Phase.HANDSHAKE:
                events.append(self._handshake(item))
            elif self._phase is _Phase.READY:
                event = self._ready(item)
                if event is not None:
                    events.append(event)
        return events

    def send(self, msg: SupervisorMessage, now: float | None = None) -> int | None:
        """Queue a message; for a command, assign and return its seq (its own seq must be 0).

        `now` starts the resend timer; by default the latest time given to receive or poll.
        """
        if self._phase is not _Phase.READY:
            raise ValueError(f"cannot send {msg.VERB}: the connection is {self._phase.value}")
        if isinstance(msg, Welcome):
            raise ValueError("WELCOME is sent by the handshake")
        if now is not None:
            self._tick(now)
        if isinstance(msg, Ping):
            self._ping, self._ping_sent_at = msg.n, self._clock
        if not isinstance(msg, Command):
            self._queue(msg)
            return None
        if msg.seq != UNASSIGNED:
            raise ValueError(f"{msg.VERB}: seq is assigned by the session, pass 0")
        self._seq += 1
        command: Command = replace(msg, seq=self._seq)
        self._pending[self._seq] = _Pending(command, self._clock)
        self._queue(command)
        return self._seq

    def poll(self, now: float) -> list[SupervisorEvent]:
        """Resend overdue commands and PING a silent vehicle; returns `timeout` violations."""
        self._tick(now)
        if self._phase is not _Phase.READY:
            return []
        events: list[SupervisorEvent] = []
        for seq, pending in list(self._pending.items()):
            if now - pending.sent_at < self._resend_after:
                continue
            if pending.attempts >= self._max_attempts:
                del self._pending[seq]
                detail = (
                    f"{pending.command.VERB} {seq} not acknowledged after {pending.attempts} sends"
                )
                events.append(ProtocolViolation(ProtocolError(TIMEOUT, detail)))
            else:
                pending.attempts += 1
                pending.sent_at = now
                self._queue(pending.command)
        self._maybe_ping(now)
        return events

    def is_lost(self, now: float) -> bool:
        """Nothing received for `lost_after` seconds: treat the vehicle as gone."""
        return now - self._last_received >= self._lost_after

    def next_deadline(self) -> float | None:
        """When `poll` next has work (a resend, a PING): the shell must call it by then, however
        chatty the vehicle is, since reads alone never run the timers."""
        if self._phase is not _Phase.READY:
            return None
        ping = min(self._last_received, self._last_sent) + self._ping_after
        if self._ping_sent_at is not None:
            ping = max(ping, self._ping_sent_at + self._ping_after)
        resends = (p.sent_at + self._resend_after for p in self._pending.values())
        return min(ping, *resends) if self._pending else ping

    def _maybe_ping(self, now: float) -> None:
        """PING a vehicle that is silent, and also one the supervisor has been silent to, so a
        vehicle that watches for silence (and brakes) always hears the supervisor."""
        silent = now - self._last_received >= self._ping_after
        quiet = now - self._last_sent >= self._ping_after
        if not (silent or quiet):
            return
        if self._ping_sent_at is None or now - self._ping_sent_at >= self._ping_after:
            self.send(Ping(self._ping + 1))

    def _handshake(self, item: Message | ProtocolViolation) -> SupervisorEvent:
        try:
            if isinstance(item, ProtocolViolation):
                raise item.error
            if not isinstance(item, Hello):
                raise ProtocolError(UNEXPECTED, f"{item.VERB}: the first line must be HELLO")
            self._check_hello(item)
            dock = self._admit(item)
            x, y, theta = dock.pose if dock.pose is not None else (None, None, None)
            welcome = Welcome(
                item.vehicle_id, PROTOCOL_VERSION, self._scale, dock.station, x, y, theta
            )
            line = encode(welcome)
        except ProtocolError as error:
            violation = ProtocolViolation(error, self._line)
            self._reply_error(violation)
            self._close()
            return violation
        self.welcome = welcome
        self._phase = _Phase.READY
        self._outgoing += line
        return item

    def _check_hello(self, hello: Hello) -> None:
        if hello.version not in SUPPORTED_VERSIONS:
            supported = ", ".join(map(str, sorted(SUPPORTED_VERSIONS)))
            raise ProtocolError(
                BAD_VERSION,
                f"HELLO: version {hello.version} not supported (supported: {supported})",
            )
        if self._token is None:
            return
        expected = self._token
        if isinstance(expected, Mapping):
            if hello.vehicle_id not in expected:
                raise ProtocolError(
                    BAD_TOKEN, f"HELLO: no token is configured for {hello.vehicle_id}"
                )
            expected = expected[hello.vehicle_id]
        if not hmac.compare_digest((hello.token or "").encode(), expected.encode()):
            raise ProtocolError(BAD_TOKEN, f"HELLO: wrong or missing token for {hello.vehicle_id}")

    def _ready(self, item: Message | ProtocolViolation) -> SupervisorEvent | None:
        event = item if isinstance(item, ProtocolViolation) else self._check(item)
        if isinstance(event, ProtocolViolation):
            self._bad_line(event)
        return event

    def _bad_line(self, violation: ProtocolViolation) -> None:
        """Answer a bad line within the budget: replies are rate-limited, and a peer that keeps
        sending bad lines is cut off, so a flood costs the supervisor little."""
        verdict = self._budget.spend(self._clock)
        if verdict is _Spend.REPLY:
            self._reply_error(violation)
        elif verdict is _Spend.CUT_OFF:
            self._queue(Error(violation.error.code, "too many bad lines: closing"))
            self._queue(Bye("too many bad lines"))

    def _check(self, msg: Message) -> SupervisorEvent | None:
        """Validate a vehicle message against the connection state; None drops it silently."""
        match msg:
            case Hello():
                return self._unexpected(msg, "the handshake is already done")
            case Welcome() | GoTo() | Lift() | Drop() | Stop() | Ping():
                return self._unexpected(msg, "is sent by the supervisor, not by a vehicle")
            case Ack() | Done() | Fail():
                if msg.seq > self._seq:
                    return self._unexpected(msg, f"no command with seq {msg.seq} was sent")
                acked = self._acknowledge(msg.seq)
                return msg if acked or not isinstance(msg, Ack) else None
            case Pose():
                return self._pose(msg)
            case Pong():
                if msg.n == self._ping:
                    self._ping_sent_at = None
                return msg
            case Bye():
                self._close()
                return msg
            case Contact() | Error():
                return msg

    def _acknowledge(self, seq: int) -> bool:
        """ACK is cumulative: it covers every command up to seq. False if nothing was pending."""
        covered = [s for s in self._pending if s <= seq]
        for s in covered:
            del self._pending[s]
        return bool(covered)

    def _pose(self, pose: Pose) -> SupervisorEvent:
        if self._last_pose_t is not None and pose.t < self._last_pose_t:
            return ProtocolViolation(
                ProtocolError(
                    OUT_OF_ORDER, f"POSE: t={pose.t} is earlier than the last t={self._last_pose_t}"
                ),
                self._line,
            )
        self._last_pose_t = pose.t
        return pose


class _Spend(Enum):
    REPLY = "reply"
    QUIET = "quiet"
    CUT_OFF = "cut_off"


class _BadLineBudget:
    """How a supervisor answers bad lines: the first few all get an ERROR, then at most
    `replies_per_s` a second (a token bucket); the `max_lines`-th closes the connection."""

    _BURST = 10.0

    def __init__(self, max_lines: int, replies_per_s: float, now: float) -> None:
        self._max_lines = max_lines
        self._rate = replies_per_s
        self._tokens = self._BURST
        self._refilled_at = now
        self.bad_lines = 0

    def spend(self, now: float) -> _Spend:
        self.bad_lines += 1
        if self.bad_lines >= self._max_lines:
            return _Spend.CUT_OFF
        elapsed = max(0.0, now - self._refilled_at)
        self._tokens = min(self._BURST, self._tokens + elapsed * self._rate)
        self._refilled_at = now
        if self._tokens >= 1.0:
            self._tokens -= 1.0
            return _Spend.REPLY
        return _Spend.QUIET


def _dock_from_hello(hello: Hello) -> Dock:
    if hello.dock is None:
        raise ProtocolError(REFUSED, "HELLO: dock=<station> is required")
    return Dock(hello.dock)


class VehicleSide(_Connection):
    """A vehicle's end: says HELLO, accepts commands strictly in seq order and ACKs them.

    A command whose seq was already accepted (a resend) is ACKed again and not reported twice;
    a seq that skips one is refused with `out-of-order` and not ACKed, so the supervisor resends
    from the gap. PING is answered with PONG automatically. A vehicle that `is_lost` from its
    supervisor should brake: nothing it has not been granted may be driven.
    """

    def __init__(
        self,
        vehicle_id: str,
        token: str | None = None,
        dock: str | None = None,
        *,
        version: int = PROTOCOL_VERSION,
        lost_after: float = 5.0,
        now: float = 0.0,
    ) -> None:
        super().__init__(now)
        self._hello = Hello(vehicle_id, version, token, dock)
        self._lost_after = lost_after
        self._seq = UNASSIGNED
        self.welcome: Welcome | None = None
        """The supervisor's WELCOME (time scale, dock, dock pose), once received."""

    @property
    def last_seq(self) -> int:
        """The highest seq accepted; every command up to it has been received."""
        return self._seq

    def hello(self) -> bytes:
        """The HELLO line to write first (returned directly, not queued)."""
        if self._phase is not _Phase.START:
            raise ValueError("HELLO was already sent")
        self._phase = _Phase.HANDSHAKE
        return encode(self._hello)

    def receive(self, data: bytes, now: float) -> list[VehicleEvent]:
        events: list[VehicleEvent] = []
        for item in self._messages(data, now):
            if self._phase is _Phase.CLOSED:
                break
            event = self._handle(item)
            if isinstance(event, ProtocolViolation):
                self._reply_error(event)
            if event is not None:
                events.append(event)
        return events

    def send(self, msg: VehicleMessage) -> None:
        """Queue POSE, DONE, FAIL, CONTACT, ERROR or BYE (ACK and PONG are automatic)."""
        if self._phase is not _Phase.READY:
            raise ValueError(f"cannot send {msg.VERB}: the connection is {self._phase.value}")
        if isinstance(msg, Hello):
            raise ValueError("HELLO is sent by hello()")
        if isinstance(msg, Done | Fail | Ack) and msg.seq > self._seq:
            raise ValueError(f"{msg.VERB} {msg.seq}: no such command was received")
        self._queue(msg)

    def is_lost(self, now: float) -> bool:
        """Nothing heard from the supervisor for `lost_after` seconds (it PINGs when idle)."""
        return now - self._last_received >= self._lost_after

    def _handle(self, item: Message | ProtocolViolation) -> VehicleEvent | None:
        if isinstance(item, ProtocolViolation):
            return item
        if self._phase is _Phase.START:
            return self._unexpected(item, "nothing may come before HELLO")
        if self._phase is _Phase.HANDSHAKE:
            return self._handshake(item)
        return self._ready(item)

    def _handshake(self, msg: Message) -> VehicleEvent | None:
        match msg:
            case Welcome():
                if (
                    msg.vehicle_id != self._hello.vehicle_id
                    or msg.version not in SUPPORTED_VERSIONS
                ):
                    self._close()
                    wanted = f"expected {self._hello.vehicle_id}, version {self._hello.version}"
                    got = f"for {msg.vehicle_id}, version {msg.version}"
                    return self._unexpected(msg, f"{got}; {wanted}")
                self.welcome = msg
                self._phase = _Phase.READY
                return msg
            case Error() | Bye():
                self._close()
                return msg
            case _:
                return self._unexpected(msg, "expected WELCOME")

    def _ready(self, msg: Message) -> VehicleEvent | None:
        match msg:
            case GoTo() | Lift() | Drop() | Stop():
                return self._command(msg)
            case Ping():
                self._queue(Pong(msg.n))
                return msg
            case Bye():
                self._close()
                return msg
            case Error():
                return msg
            case _:
                return self._unexpected(msg, "is not sent to a vehicle now")

    def _command(self, command: Command) -> VehicleEvent | None:
        if command.seq <= self._seq:
            self._queue(Ack(command.seq))
            return None
        if command.seq != self._seq + 1:
            return ProtocolViolation(
                ProtocolError(
                    OUT_OF_ORDER, f"{command.VERB} {command.seq}: expected seq {self._seq + 1}"
                ),
                self._line,
            )
        self._seq = command.seq
        self._queue(Ack(command.seq))
        return command
