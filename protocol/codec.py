"""Bytes <-> messages for the GoTo protocol: line framing, `encode` and a strict `decode`.

Lines are UTF-8, end with LF (a CR before it is dropped) and hold at most MAX_LINE bytes before
the line ending. Fields are separated by spaces or tabs; options are key=value after the
positional fields. Verbs and option keys are case-insensitive on input, upper/lower case on
output. Every rejection is a ProtocolError whose detail names the verb, the field and the reason.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from protocol.messages import (
    BAD_ARG,
    BAD_ENCODING,
    BAD_SYNTAX,
    LINE_TOO_LONG,
    UNASSIGNED,
    UNKNOWN_VERB,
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
    Message,
    Ping,
    Pong,
    Pose,
    ProtocolError,
    Stop,
    Welcome,
    quote,
)

MAX_LINE = 1024

USAGE = {
    "HELLO": "HELLO <vehicle_id> <version> [token=<t>] [dock=<station>]",
    "POSE": "POSE <t> <x> <y> <theta> [v=<m/s>] [load=<pallet|->]",
    "ACK": "ACK <seq>",
    "DONE": "DONE <seq>",
    "FAIL": "FAIL <seq> <reason...>",
    "CONTACT": "CONTACT <n>",
    "PONG": "PONG <n>",
    "WELCOME": "WELCOME <vehicle_id> <version> scale=<k> dock=<station> [x=<m> y=<m> theta=<rad>]",
    "GOTO": "GOTO <seq> <x>,<y> [<x>,<y> ...] [speed=<m/s>]",
    "LIFT": "LIFT <seq>",
    "DROP": "DROP <seq>",
    "STOP": "STOP <seq>",
    "PING": "PING <n>",
    "ERROR": "ERROR <code> <text...>",
    "BYE": "BYE [reason...]",
}
"""One usage line per verb; error details quote it so a person typing into `nc` can recover."""

_SEPARATOR = re.compile(r"[ \t]+")
_HEAD = re.compile(r"([^ \t]+)(?:[ \t]+(.*))?", re.DOTALL)
_INTEGER = re.compile(r"\+?[0-9]+")
_REAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


# Encoding


def _num(value: float) -> str:
    """At most 4 decimals, no trailing zeros, no '-0': POSE lines stay short and readable."""
    text = f"{value:.4f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _positive_num(verb: str, name: str, value: float) -> str:
    text = _num(value)
    if text == "0":
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={value!r} rounds to 0 at 4 decimals")
    return text


def _fields(msg: Message) -> list[str]:
    match msg:
        case Hello():
            return [
                msg.vehicle_id,
                str(msg.version),
                *([f"token={msg.token}"] if msg.token is not None else []),
                *([f"dock={msg.dock}"] if msg.dock is not None else []),
            ]
        case Pose():
            return [
                *(_num(v) for v in (msg.t, msg.x, msg.y, msg.theta)),
                *([f"v={_num(msg.speed)}"] if msg.speed is not None else []),
                *([f"load={msg.load}"] if msg.load is not None else []),
            ]
        case Ack() | Done() | Lift() | Drop() | Stop():
            return [_seq_text(msg.VERB, msg.seq)]
        case Fail():
            return [str(msg.seq), msg.reason]
        case Contact():
            return [str(msg.count)]
        case Ping() | Pong():
            return [str(msg.n)]
        case Welcome():
            pose = []
            if msg.x is not None and msg.y is not None and msg.theta is not None:
                pose = [f"x={_num(msg.x)}", f"y={_num(msg.y)}", f"theta={_num(msg.theta)}"]
            scale = _positive_num(msg.VERB, "scale", msg.scale)
            return [msg.vehicle_id, str(msg.version), f"scale={scale}", f"dock={msg.dock}", *pose]
        case GoTo():
            speed = []
            if msg.max_speed is not None:
                speed = [f"speed={_positive_num(msg.VERB, 'speed', msg.max_speed)}"]
            points = [f"{_num(x)},{_num(y)}" for x, y in msg.waypoints]
            return [_seq_text(msg.VERB, msg.seq), *points, *speed]
        case Error():
            return [msg.code, msg.text]
        case Bye():
            return [msg.reason] if msg.reason else []


def _seq_text(verb: str, seq: int) -> str:
    if seq == UNASSIGNED:
        raise ProtocolError(BAD_ARG, f"{verb}: seq is unassigned; send it through a session")
    return str(seq)


def encode(msg: Message) -> bytes:
    """One line with its LF. Raises ProtocolError if it would not fit MAX_LINE bytes."""
    data = " ".join([msg.VERB, *_fields(msg)]).encode()
    if len(data) > MAX_LINE:
        raise ProtocolError(
            LINE_TOO_LONG, f"{msg.VERB}: line of {len(data)} bytes (max {MAX_LINE}); split it"
        )
    return data + b"\n"


# Decoding


class _Args:
    """A line's fields after the verb: positionals first, then key=value options."""

    def __init__(self, verb: str, rest: str, options: frozenset[str]) -> None:
        self.verb = verb
        self.positional: list[str] = []
        self.options: dict[str, str] = {}
        for token in _SEPARATOR.split(rest) if rest else []:
            if "=" in token:
                self._option(token, options)
            elif self.options:
                raise self.error(BAD_SYNTAX, f"field {quote(token)} after the options")
            else:
                self.positional.append(token)

    def _option(self, token: str, known: frozenset[str]) -> None:
        key, _, value = token.partition("=")
        key = key.lower()
        if key not in known:
            names = ", ".join(sorted(known)) or "none"
            raise self.error(BAD_ARG, f"unknown option {quote(key)} (known: {names})")
        if key in self.options:
            raise self.error(BAD_ARG, f"option {key!r} given twice")
        if not value:
            raise self.error(BAD_ARG, f"option {key!r} has no value")
        self.options[key] = value

    def error(self, code: str, detail: str) -> ProtocolError:
        return ProtocolError(code, f"{self.verb}: {detail}")

    def expect(self, count: int, at_least: bool = False) -> list[str]:
        got = len(self.positional)
        if got < count or (got > count and not at_least):
            wanted = f"at least {count}" if at_least else str(count)
            raise self.error(
                BAD_SYNTAX, f"expected {wanted} fields, got {got} (usage: {USAGE[self.verb]})"
            )
        return self.positional

    def integer(self, name: str, text: str) -> int:
        return _integer(self.verb, name, text)

    def real(self, name: str, text: str) -> float:
        return _real(self.verb, name, text)

    def optional_real(self, key: str) -> float | None:
        text = self.options.get(key)
        return None if text is None else self.real(key, text)


def _split_text(verb: str, rest: str, fixed: int) -> tuple[list[str], str]:
    """`fixed` leading fields, then free text up to the end of the line (internal spaces kept)."""
    fields: list[str] = []
    for _ in range(fixed):
        match = _HEAD.fullmatch(rest)
        if match is None:
            raise ProtocolError(BAD_SYNTAX, f"{verb}: too few fields (usage: {USAGE[verb]})")
        fields.append(match.group(1))
        rest = match.group(2) or ""
    return fields, rest.strip(" \t")


def _hello(verb: str, rest: str) -> Message:
    args = _Args(verb, rest, frozenset({"token", "dock"}))
    vehicle_id, version = args.expect(2)
    return Hello(
        vehicle_id,
        args.integer("version", version),
        args.options.get("token"),
        args.options.get("dock"),
    )


def _pose(verb: str, rest: str) -> Message:
    args = _Args(verb, rest, frozenset({"v", "load"}))
    t, x, y, theta = (
        args.real(n, v) for n, v in zip(("t", "x", "y", "theta"), args.expect(4), strict=True)
    )
    load = args.options.get("load")
    return Pose(t, x, y, theta, args.optional_real("v"), None if load == "-" else load)


def _seq_only(cls: type[Ack | Done | Lift | Drop | Stop]) -> Callable[[str, str], Message]:
    def parse(verb: str, rest: str) -> Message:
        args = _Args(verb, rest, frozenset())
        (seq,) = args.expect(1)
        return cls(_positive_seq(verb, seq))

    return parse


def _integer(verb: str, name: str, text: str) -> int:
    if not _INTEGER.fullmatch(text):
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={quote(text)} is not a whole number")
    if len(text) > 20:
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={quote(text)} is too large")
    return int(text)


def _real(verb: str, name: str, text: str) -> float:
    if not _REAL.fullmatch(text):
        raise ProtocolError(BAD_ARG, f"{verb}: {name}={quote(text)} is not a number")
    return float(text)


def _positive_seq(verb: str, text: str) -> int:
    seq = _integer(verb, "seq", text)
    if seq <= 0:
        raise ProtocolError(BAD_ARG, f"{verb}: seq={quote(text)} must be 1 or more")
    return seq


def _counter(cls: type[Contact | Ping | Pong], name: str) -> Callable[[str, str], Message]:
    def parse(verb: str, rest: str) -> Message:
        args = _Args(verb, rest, frozenset())
        (value,) = args.expect(1)
        return cls(args.integer(name, value))

    return parse


def _fail(verb: str, rest: str) -> Message:
    (seq,), reason = _split_text(verb, rest, 1)
    return Fail(_positive_seq(verb, seq), reason)


def _error(verb: str, rest: str) -> Message:
    (code,), text = _split_text(verb, rest, 1)
    return Error(code, text)


def _bye(verb: str, rest: str) -> Message:
    return Bye(rest.strip(" \t"))


def _welcome(verb: str, rest: str) -> Message:
    args = _Args(verb, rest, frozenset({"scale", "dock", "x", "y", "theta"}))
    vehicle_id, version = args.expect(2)
    for key in ("scale", "dock"):
        if key not in args.options:
            raise args.error(BAD_SYNTAX, f"option {key}= is missing (usage: {USAGE[verb]})")
    return Welcome(
        vehicle_id,
        args.integer("version", version),
        args.real("scale", args.options["scale"]),
        args.options["dock"],
        args.optional_real("x"),
        args.optional_real("y"),
        args.optional_real("theta"),
    )


def _goto(verb: str, rest: str) -> Message:
    args = _Args(verb, rest, frozenset({"speed"}))
    seq, *points = args.expect(2, at_least=True)
    waypoints = []
    for i, point in enumerate(points, start=1):
        parts = point.split(",")
        if len(parts) != 2:
            raise args.error(BAD_ARG, f"waypoint {i} {quote(point)} is not <x>,<y>")
        x, y = parts
        waypoints.append((args.real(f"waypoint {i} x", x), args.real(f"waypoint {i} y", y)))
    return GoTo(_positive_seq(verb, seq), tuple(waypoints), args.optional_real("speed"))


_PARSERS: dict[str, Callable[[str, str], Message]] = {
    "HELLO": _hello,
    "POSE": _pose,
    "ACK": _seq_only(Ack),
    "DONE": _seq_only(Done),
    "FAIL": _fail,
    "CONTACT": _counter(Contact, "count"),
    "PONG": _counter(Pong, "n"),
    "WELCOME": _welcome,
    "GOTO": _goto,
    "LIFT": _seq_only(Lift),
    "DROP": _seq_only(Drop),
    "STOP": _seq_only(Stop),
    "PING": _counter(Ping, "n"),
    "ERROR": _error,
    "BYE": _bye,
}


def _text(line: bytes | str) -> str:
    if isinstance(line, bytes):
        if len(line.rstrip(b"\r\n")) > MAX_LINE:
            raise ProtocolError(LINE_TOO_LONG, f"line longer than {MAX_LINE} bytes")
        try:
            return line.decode("utf-8")
        except UnicodeDecodeError as error:
            raise ProtocolError(BAD_ENCODING, f"line is not UTF-8 (byte {error.start})") from None
    if len(line.rstrip("\r\n").encode("utf-8", "surrogatepass")) > MAX_LINE:
        raise ProtocolError(LINE_TOO_LONG, f"line longer than {MAX_LINE} bytes")
    return line


def decode(line: bytes | str) -> Message:
    """Parse one line (its LF or CRLF optional). Raises ProtocolError naming field and reason."""
    text = _text(line)
    if text.endswith("\n"):
        text = text[:-1].removesuffix("\r")
    if "\n" in text:
        raise ProtocolError(BAD_SYNTAX, "more than one line given")
    head = _HEAD.fullmatch(text.strip(" \t"))
    if head is None:
        raise ProtocolError(BAD_SYNTAX, "empty line")
    verb = head.group(1).upper()
    parser = _PARSERS.get(verb)
    if parser is None:
        known = " ".join(_PARSERS)
        raise ProtocolError(UNKNOWN_VERB, f"unknown verb {quote(head.group(1))} (known: {known})")
    return parser(verb, head.group(2) or "")


# Framing


class LineBuffer:
    """Cuts a byte stream into lines; keeps a partial line until its LF arrives.

    `feed` returns, in order, one item per line: its text (line ending removed, may be empty)
    or a ProtocolError (line-too-long, bad-encoding) standing for that line. A line over
    `max_len` is reported as soon as it is known and then discarded up to the next LF, so
    memory stays bounded whatever the peer sends.
    """

    def __init__(self, max_len: int = MAX_LINE) -> None:
        self.max_len = max_len
        self._partial = bytearray()
        self._discarding = False

    def feed(self, data: bytes) -> list[str | ProtocolError]:
        items: list[str | ProtocolError] = []
        *complete, tail = bytes(data).split(b"\n")
        for chunk in complete:
            items.extend(self._finish(chunk))
        if not self._discarding:
            self._partial += tail
            if len(self._partial) > self.max_len + 1:
                items.append(self._too_long())
        return items

    def close(self) -> list[str | ProtocolError]:
        """At end of stream: a partial line without its LF still counts as a line."""
        if self._discarding or not self._partial:
            self._partial.clear()
            return []
        return self._finish(b"")

    def _finish(self, chunk: bytes) -> list[str | ProtocolError]:
        if self._discarding:
            self._discarding = False
            return []
        line = bytes(self._partial + chunk).removesuffix(b"\r")
        self._partial.clear()
        if len(line) > self.max_len:
            return [self._too_long(discard=False)]
        try:
            return [line.decode("utf-8")]
        except UnicodeDecodeError as error:
            return [ProtocolError(BAD_ENCODING, f"line is not UTF-8 (byte {error.start})")]

    def _too_long(self, discard: bool = True) -> ProtocolError:
        self._partial.clear()
        self._discarding = discard
        return ProtocolError(
            LINE_TOO_LONG, f"line longer than {self.max_len} bytes, discarded up to the next LF"
        )
