"""Mutations of real input files and protocol lines, driven by one `random.Random`.

The fuzz benchmark (`bench.fuzz`) draws from a seeded generator; the hypothesis tests pass
`st.randoms()`, so both explore the same mutations and a failing case can be replayed from its
seed. Each mutation returns the new bytes and a short description of what was changed.
"""

from __future__ import annotations

import json
import random
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

NUMBERS = (
    "inf",
    "-inf",
    "nan",
    "NaN",
    "Infinity",
    "1e308",
    "-1e308",
    "1e999",
    "9" * 400,
    "-" + "9" * 400,
    "1" * 5000,
    "0" * 5000 + "1",
    "0",
    "-0",
    "-1",
    "1e6",
    "-1e6",
    "1000001",
    "2001",
    "1e-300",
    "4.9e-324",
    "99999999999999999999",
    "9223372036854775807",
    "9223372036854775808",
    "1e9",
    "999999999.99999",
    "0.00001",
    "",
    "x",
    "1e",
    "0x10",
    "1,5",
    "1_000",
    "+1",
    "--1",
    "١٢",
)
"""Replacements for a number: non-finite, huge, tiny, negative, empty and malformed."""

WORDS = (
    "",
    " ",
    "floor",
    "wall",
    "lane",
    "dock",
    "loading",
    "unloading",
    "Room",
    "Dock-1",
    "Loading-A",
    "Truck-1",
    "A",
    "a/b",
    "\x00",
    "\t",
    "\r\n",
    "\u2028",
    "\ufffe",
    "é",
    "\U0001f69a",
    "=",
    "k=v",
    "dock=",
    "=x",
    '"',
    "<",
    "&amp;",
    "]]>",
    "x" * 300,
)
"""Replacements for a word or string: kinds and names that exist, control and odd characters."""

BYTES = (b"\x00", b"\xff", b"\xc3", b"\xed\xa0\x80", b"\r", b"\n", b"\t", b" ", b'"', b",", b"=")
"""Single insertions that break encodings, framing or quoting."""

_NUMBER = re.compile(rb"[-+]?[0-9]+(?:\.[0-9]*)?(?:[eE][-+]?[0-9]+)?")
_QUOTED = re.compile(rb'"[^"\n]*"')
_FIELD = re.compile(rb"[^ \t\r\n,]+")


@dataclass(frozen=True)
class Mutant:
    data: bytes
    how: str


def _shown(data: bytes, limit: int = 24) -> str:
    text = repr(data[:limit])
    return text + ("..." if len(data) > limit else "")


def _replace_match(
    rng: random.Random, data: bytes, pattern: re.Pattern[bytes], new: bytes
) -> Mutant:
    matches = list(pattern.finditer(data))
    if not matches:
        return flip_byte(rng, data)
    found = rng.choice(matches)
    result = data[: found.start()] + new + data[found.end() :]
    return Mutant(result, f"{_shown(found.group())} at {found.start()} -> {_shown(new)}")


def number_token(rng: random.Random, data: bytes) -> Mutant:
    """One number replaced by a special one (inf, 400 digits, -1, empty, ...)."""
    return _replace_match(rng, data, _NUMBER, rng.choice(NUMBERS).encode())


def quoted_token(rng: random.Random, data: bytes) -> Mutant:
    """One double-quoted string replaced by another quoted word or number."""
    new = rng.choice(WORDS + NUMBERS).replace('"', '""')
    return _replace_match(rng, data, _QUOTED, f'"{new}"'.encode())


def field_token(rng: random.Random, data: bytes) -> Mutant:
    """One unquoted field (between spaces, tabs, commas) replaced by a word or number."""
    return _replace_match(rng, data, _FIELD, rng.choice(WORDS + NUMBERS).encode())


def flip_byte(rng: random.Random, data: bytes) -> Mutant:
    if not data:
        return Mutant(rng.choice(BYTES), "empty -> one byte")
    at = rng.randrange(len(data))
    new = bytes([rng.randrange(256)])
    return Mutant(data[:at] + new + data[at + 1 :], f"byte {at} {data[at]:#04x} -> {new[0]:#04x}")


def insert_bytes(rng: random.Random, data: bytes) -> Mutant:
    at = rng.randrange(len(data) + 1)
    new = rng.choice(BYTES)
    return Mutant(data[:at] + new + data[at:], f"insert {new!r} at {at}")


def truncate(rng: random.Random, data: bytes) -> Mutant:
    at = rng.randrange(len(data) + 1)
    return Mutant(data[:at], f"truncated to {at} of {len(data)} bytes")


def delete_line(rng: random.Random, data: bytes) -> Mutant:
    lines = data.split(b"\n")
    at = rng.randrange(len(lines))
    return Mutant(b"\n".join(lines[:at] + lines[at + 1 :]), f"line {at + 1} deleted")


def repeat_line(rng: random.Random, data: bytes) -> Mutant:
    lines = data.split(b"\n")
    at = rng.randrange(len(lines))
    times = rng.choice((2, 3, 50))
    result = b"\n".join(lines[:at] + [lines[at]] * times + lines[at + 1 :])
    return Mutant(result, f"line {at + 1} repeated {times} times")


Mutation = Callable[[random.Random, bytes], Mutant]

TEXT_MUTATIONS: tuple[Mutation, ...] = (
    number_token,
    number_token,
    quoted_token,
    field_token,
    flip_byte,
    insert_bytes,
    truncate,
    delete_line,
    repeat_line,
)
"""For line-oriented text files (MIF, MID, XML, JSON); number substitution weighs double."""


def mutate(
    rng: random.Random, data: bytes, mutations: Sequence[Mutation] = TEXT_MUTATIONS
) -> Mutant:
    """One to three mutations stacked, so a damaged file can also be damaged again."""
    hows = []
    for _ in range(rng.choice((1, 1, 2, 3))):
        mutant = rng.choice(mutations)(rng, data)
        data = mutant.data
        hows.append(mutant.how)
    return Mutant(data, "; ".join(hows))


# --- MIF/MID pairs -----------------------------------------------------------------------
@dataclass(frozen=True)
class MapMutant:
    mif: bytes
    mid: bytes | None
    how: str


def mutate_map(rng: random.Random, mif: bytes, mid: bytes | None) -> MapMutant:
    """Damage the MIF, the MID (rows removed or repeated: row-count mismatches) or both; now
    and then drop the MID altogether."""
    target = rng.choice(("mif", "mif", "mid", "both")) if mid is not None else "mif"
    hows = []
    if target in ("mif", "both"):
        mutant = mutate(rng, mif)
        mif = mutant.data
        hows.append(f"MIF {mutant.how}")
    if mid is not None and target in ("mid", "both"):
        if rng.random() < 0.1:
            return MapMutant(mif, None, "; ".join([*hows, "MID removed"]))
        mutant = mutate(rng, mid)
        mid = mutant.data
        hows.append(f"MID {mutant.how}")
    return MapMutant(mif, mid, "; ".join(hows))


# --- JSON documents ----------------------------------------------------------------------
JSON_TEXTS = (
    "null",
    "true",
    "0",
    "-1",
    "1" * 5000,
    "-" + "1" * 5000,
    "10000000000000000000",
    "1.5",
    "1e308",
    "1e999",
    "NaN",
    "Infinity",
    "-Infinity",
    '""',
    '"1"',
    '"\\u0000"',
    '"\\ud800"',
    '"' + "x" * 200 + '"',
    "[]",
    "{}",
    "[" * 100_000 + "]" * 100_000,
    '{"pallets": {}}',
    '{"pallets": {"A": 1}}',
)
"""Replacements for one value of a JSON document, as text: json.dumps could not write a
5000-digit integer (int -> str is limited to 4300 digits) or nesting this deep."""

_PLACEHOLDER = "\x00fuzz\x00"


def _paths(value: object, path: tuple[object, ...] = ()) -> list[tuple[object, ...]]:
    found = [path]
    if isinstance(value, dict):
        for key, child in value.items():
            found += _paths(child, (*path, key))
    elif isinstance(value, list):
        for index, child in enumerate(value):
            found += _paths(child, (*path, index))
    return found


def mutate_json_tree(rng: random.Random, data: bytes) -> Mutant:
    """Decode, replace one value (or rename one key), encode: damage a text mutation rarely
    reaches, such as a huge integer or a list where an object belongs."""
    try:
        document: Any = json.loads(data)
    except (ValueError, RecursionError):
        return mutate(rng, data)
    path = rng.choice(_paths(document))
    new = rng.choice(JSON_TEXTS)
    if not path:
        return Mutant(new.encode(), f"document -> {new[:24]!r}")
    parent = document
    for part in path[:-1]:
        parent = parent[part]
    if isinstance(path[-1], str) and rng.random() < 0.3:
        key = rng.choice(WORDS)
        parent[key] = parent.pop(path[-1])
        return Mutant(json.dumps(document).encode(), f"key {path!r} renamed {key!r}")
    parent[path[-1]] = _PLACEHOLDER
    text = json.dumps(document).replace(json.dumps(_PLACEHOLDER), new, 1)
    return Mutant(text.encode(), f"{path!r} -> {new[:24]!r}")


# --- protocol lines ----------------------------------------------------------------------
LINES = (
    b"HELLO agv1 1 token=secret dock=Dock-1",
    b"WELCOME agv1 1 scale=10 dock=Dock-1 x=1.5 y=-2 theta=3.1416",
    b"POSE 12.5 3.25 -4 1.5708 v=0.8 load=A",
    b"POSE 13 3.3 -4 1.5708 v=0 load=-",
    b"GOTO 3 1,2 3.5,4 -1e2,5 speed=1.2",
    b"ACK 3",
    b"DONE 3",
    b"FAIL 3 blocked by a pallet",
    b"LIFT 4",
    b"DROP 5",
    b"STOP 6",
    b"CONTACT 2",
    b"PING 7",
    b"PONG 7",
    b"ERROR bad-arg line 3: POSE: x='a' is not a number",
    b"BYE shutting down",
    b"BYE",
)
"""One valid line of every verb, with every option."""


def long_line(rng: random.Random, data: bytes) -> Mutant:
    """A field repeated until the line passes (or nearly reaches) MAX_LINE."""
    fields = data.split(b" ")
    at = rng.randrange(len(fields))
    times = rng.choice((100, 300, 1000))
    result = b" ".join(fields[:at] + [fields[at]] * times + fields[at + 1 :])
    return Mutant(result, f"field {at + 1} repeated {times} times")


def random_bytes(rng: random.Random, data: bytes) -> Mutant:
    del data
    size = rng.choice((1, 8, 64, 1500))
    return Mutant(rng.randbytes(size), f"{size} random bytes")


def swap_case(rng: random.Random, data: bytes) -> Mutant:
    del rng
    return Mutant(data.swapcase(), "case swapped")


LINE_MUTATIONS: tuple[Mutation, ...] = (
    number_token,
    number_token,
    field_token,
    field_token,
    flip_byte,
    insert_bytes,
    truncate,
    long_line,
    random_bytes,
    swap_case,
)


def protocol_line(rng: random.Random) -> Mutant:
    """A valid line of a random verb, mutated; one in ten is left valid."""
    line = rng.choice(LINES)
    if rng.random() < 0.1:
        return Mutant(line, "valid")
    return mutate(rng, line, LINE_MUTATIONS)


def chunks(rng: random.Random, data: bytes) -> list[bytes]:
    """`data` cut at random places, as TCP may deliver it."""
    cuts = sorted(rng.sample(range(1, len(data)), min(len(data) - 1, rng.randrange(8))))
    return [data[a:b] for a, b in zip([0, *cuts], [*cuts, len(data)], strict=True)]
