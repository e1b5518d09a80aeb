"""Feed mutated input to every reader and count tracebacks: any exception but the documented one.

Run `python -m bench.fuzz [--lines 100000] [--files 10000] [--seed 0]`; prints one JSON object
with, per kind of input, how many were accepted, refused with the documented error, and gave
anything else (a traceback, counted also for a warning), a few failing inputs, refusals whose
message is not one printable line, the slowest case and the wall time. Target: 0 tracebacks.
The documented errors:

- protocol lines: `ProtocolError` from `protocol.decode`, and from `encode` of what it decoded;
- protocol sessions (the lines in groups of 20, cut into random chunks, into a SupervisorSide or
  VehicleSide): nothing, a bad line is a `ProtocolViolation` event; what they send must decode;
- map files (maps/*.mif and the GDAL samples in ../shared/data/gdal-mitab, MIF and MID damaged,
  half the files): `MapError` from what `loadmaster map` does, `load_map` and `quality_report`;
- order files (orders/s1..s3 as XML and as JSON, and orders/examples): `OrderError` from what
  `loadmaster orders` does, `plan_file` against the vmac2011 map.

Case i of a kind draws from `random.Random(f"{seed}:{kind}:{i}")`, so a failing case replays
alone: `python -m bench.fuzz --seed 0 --replay "map 2880"` runs it and shows any traceback in
full (session n takes lines 20n to 20n + 19). Memory is capped (--memory-gb) so a runaway
input fails as MemoryError, not the machine.
"""

from __future__ import annotations

import argparse
import functools
import json
import random
import resource
import tempfile
import time
import traceback
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench import mutations
from protocol import ProtocolError, SupervisorSide, VehicleSide, decode, encode
from warehouse.errors import MapError, OrderError
from warehouse.geometry_errors import geometry_errors
from warehouse.mapfile import load_map
from warehouse.model import Warehouse
from warehouse.orders import parse_order_xml
from warehouse.orders.orders_command import plan_file
from warehouse.quality import quality_report

REPO = Path(__file__).resolve().parent.parent
MAPS = REPO / "maps"
ORDERS = REPO / "orders"
EXAMPLES_KEPT = 5
SESSION_LINES = 20


@dataclass
class Tally:
    """Outcomes of one kind of input; `examples` keeps the first few tracebacks. A refusal
    whose message holds a line break or another unprintable character is counted apart too:
    the CLI promises one readable line."""

    accepted: int = 0
    refused: int = 0
    tracebacks: int = 0
    unprintable: int = 0
    examples: list[dict[str, object]] = field(default_factory=list)
    unprintable_examples: list[dict[str, object]] = field(default_factory=list)
    slowest: tuple[float, str] = (0.0, "")

    def run(
        self,
        case: str,
        how: str,
        documented: type[Exception],
        action: Callable[..., object],
        *args: Any,
    ) -> None:
        """`action(*args)`, counted by outcome; a warning counts as a traceback, as in tests."""
        started = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                action(*args)
        except documented as error:
            self.refused += 1
            if not str(error).isprintable():
                self.unprintable += 1
                self._keep(self.unprintable_examples, case, how, error)
        except Exception as error:  # what this benchmark counts
            self.tracebacks += 1
            self._keep(self.examples, case, how, error)
        else:
            self.accepted += 1
        elapsed = time.perf_counter() - started
        if elapsed > self.slowest[0]:
            self.slowest = (elapsed, f"{case}: {how}"[:300])

    @staticmethod
    def _keep(examples: list[dict[str, object]], case: str, how: str, error: Exception) -> None:
        if len(examples) < EXAMPLES_KEPT:
            where = traceback.extract_tb(error.__traceback__)[-1]
            examples.append(
                {
                    "case": case,
                    "input": how,
                    "error": f"{type(error).__name__}: {str(error)[:300]!r}",
                    "at": f"{where.filename}:{where.lineno}",
                }
            )

    def report(self) -> dict[str, object]:
        return {
            "inputs": self.accepted + self.refused + self.tracebacks,
            "accepted": self.accepted,
            "refused": self.refused,
            "tracebacks": self.tracebacks,
            "examples": self.examples,
            "unprintable_refusals": self.unprintable,
            "unprintable_examples": self.unprintable_examples,
            "slowest_s": round(self.slowest[0], 3),
            "slowest_case": self.slowest[1],
        }


class _Never(Exception):
    """No exception is documented: every one is a traceback."""


# --- protocol ----------------------------------------------------------------------------
def _decode_and_encode(line: bytes) -> None:
    encode(decode(line))


def _session(rng: random.Random, lines: list[bytes]) -> None:
    """One connection fed the lines in random chunks; what it sends must decode."""
    side: SupervisorSide | VehicleSide
    if rng.random() < 0.5:
        side = SupervisorSide()
        if rng.random() < 0.7:
            side.receive(b"HELLO agv1 1 dock=Dock-1\n", now=0.0)
    else:
        side = VehicleSide("agv1")
        side.hello()
        if rng.random() < 0.7:
            side.receive(b"WELCOME agv1 1 scale=1 dock=Dock-1\n", now=0.0)
    stream = b"".join(line + rng.choice((b"\n", b"\r\n", b"\n\n")) for line in lines)
    for now, chunk in enumerate(mutations.chunks(rng, stream), start=1):
        side.receive(chunk, now=float(now))
        if isinstance(side, SupervisorSide):
            side.poll(float(now) * 2.5)
    if rng.random() < 0.5:
        side.receive(b"", now=1e6)
    for sent in side.data_to_send().splitlines():
        decode(sent)


def line_case(seed: int, index: int) -> bytes:
    return mutations.protocol_line(random.Random(f"{seed}:line:{index}")).data


def session_case(seed: int, index: int) -> tuple[random.Random, list[bytes]]:
    """Session `index` gets lines SESSION_LINES * index onwards."""
    first = SESSION_LINES * index
    lines = [line_case(seed, i) for i in range(first, first + SESSION_LINES)]
    return random.Random(f"{seed}:session:{index}"), lines


def fuzz_protocol(count: int, seed: int) -> dict[str, Tally]:
    lines, sessions = Tally(), Tally()
    for i in range(count):
        line = line_case(seed, i)
        lines.run(f"line {i}", repr(line[:200]), ProtocolError, _decode_and_encode, line)
    for number in range(count // SESSION_LINES):
        rng, batch = session_case(seed, number)
        shown = f"lines {SESSION_LINES * number} to {SESSION_LINES * (number + 1) - 1}"
        sessions.run(f"session {number}", shown, _Never, _session, rng, batch)
    return {"protocol_lines": lines, "protocol_sessions": sessions}


# --- map files ---------------------------------------------------------------------------
def _shared_samples() -> Path | None:
    for parent in REPO.parents:
        candidate = parent / "shared" / "data" / "gdal-mitab"
        if candidate.is_dir():
            return candidate
    return None


MapSource = tuple[str, bytes, bytes | None]


@functools.cache
def map_sources() -> tuple[list[MapSource], list[MapSource]]:
    """(name, MIF, MID or None) of maps/*.mif, and of the GDAL samples if they are found."""

    def read(folder: Path) -> list[MapSource]:
        pairs = [(mif, mif.with_suffix(".mid")) for mif in sorted(folder.glob("*.mif"))]
        return [
            (mif.name, mif.read_bytes(), mid.read_bytes() if mid.is_file() else None)
            for mif, mid in pairs
        ]

    samples = _shared_samples()
    return read(MAPS), read(samples) if samples else []


def map_case(seed: int, index: int, folder: Path) -> tuple[Path, str]:
    """Case `index` written to `folder`: half from our maps, half from all sources."""
    ours, samples = map_sources()
    rng = random.Random(f"{seed}:map:{index}")
    name, mif, mid = rng.choice(ours if rng.random() < 0.5 else ours + samples)
    mutant = mutations.mutate_map(rng, mif, mid)
    path = folder / f"map{index}.mif"
    path.write_bytes(mutant.mif)
    path.with_suffix(".mid").unlink(missing_ok=True)
    if mutant.mid is not None:
        path.with_suffix(".mid").write_bytes(mutant.mid)
    return path, f"{name}: {mutant.how}"


def map_command(path: Path) -> None:
    """What `loadmaster map` does before it prints."""
    bundle = load_map(path)
    with geometry_errors(str(path)):
        quality_report(bundle)


def fuzz_maps(count: int, seed: int, folder: Path) -> Tally:
    tally = Tally()
    for i in range(count):
        path, how = map_case(seed, i, folder)
        tally.run(f"map {i}", how, MapError, map_command, path)
        path.unlink()
        path.with_suffix(".mid").unlink(missing_ok=True)
    return tally


# --- order files -------------------------------------------------------------------------
@functools.cache
def order_sources() -> list[tuple[str, bytes]]:
    """(name, bytes) of orders/s1..s3/*.xml, the same orders as JSON, and orders/examples."""
    sources = []
    for path in sorted(ORDERS.glob("s[123]/*.xml")):
        data = path.read_bytes()
        order = parse_order_xml(data, str(path))
        name = f"{path.parent.name}/{path.name}"
        sources.append((name, data))
        sources.append((name.replace(".xml", ".json"), order.model_dump_json(indent=1).encode()))
    for path in sorted((ORDERS / "examples").glob("*.json")):
        sources.append((f"examples/{path.name}", path.read_bytes()))
    return sources


def _mutated_order(rng: random.Random, name: str, data: bytes) -> mutations.Mutant:
    if name.endswith(".json") and rng.random() < 0.5:
        tree = mutations.mutate_json_tree(rng, data)
        if rng.random() < 0.7:
            return tree
        text = mutations.mutate(rng, tree.data)
        return mutations.Mutant(text.data, f"{tree.how}; {text.how}")
    return mutations.mutate(rng, data)


def order_case(seed: int, index: int, folder: Path) -> tuple[Path, str]:
    rng = random.Random(f"{seed}:order:{index}")
    name, data = rng.choice(order_sources())
    mutant = _mutated_order(rng, name, data)
    path = folder / f"order{index}{Path(name).suffix}"
    path.write_bytes(mutant.data)
    return path, f"{name}: {mutant.how}"


def fuzz_orders(count: int, seed: int, folder: Path, warehouse: Warehouse) -> Tally:
    tally = Tally()
    for i in range(count):
        path, how = order_case(seed, i, folder)
        tally.run(f"order {i}", how, OrderError, plan_file, path, warehouse)
        path.unlink()
    return tally


def replay(case: str, seed: int) -> None:
    """Run one case ("map 2880", "line 17", "session 3", "order 5") without catching anything
    but the documented error, so a traceback shows in full; its input is kept in a folder."""
    kind, _, number = case.partition(" ")
    index = int(number)
    folder = Path(tempfile.mkdtemp(prefix="loadmaster-fuzz-replay-"))
    try:
        if kind == "line":
            line = line_case(seed, index)
            print(f"input: {line!r}")
            _decode_and_encode(line)
        elif kind == "session":
            rng, lines = session_case(seed, index)
            print("input:", *(repr(line) for line in lines), sep="\n  ")
            _session(rng, lines)
        elif kind == "map":
            path, how = map_case(seed, index, folder)
            print(f"input: {path} ({how})")
            map_command(path)
        elif kind == "order":
            path, how = order_case(seed, index, folder)
            print(f"input: {path} ({how})")
            plan_file(path, load_map(MAPS / "vmac2011.mif").warehouse)
        else:
            raise SystemExit(f"unknown case {case!r}: line, session, map or order and a number")
    except (ProtocolError, MapError, OrderError) as error:
        print(f"refused as documented: {error}")
    else:
        print("accepted")


def _cap_memory(gigabytes: float) -> None:
    limit = int(gigabytes * (1 << 30))
    _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(
        resource.RLIMIT_AS, (limit, hard if hard != resource.RLIM_INFINITY else limit)
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        prog="python -m bench.fuzz", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--lines", type=int, default=100_000, help="protocol lines")
    parser.add_argument("--files", type=int, default=10_000, help="map and order files, half each")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--memory-gb", type=float, default=6.0, help="address-space cap")
    parser.add_argument("--replay", metavar="CASE", help='run one case, e.g. "map 2880"')
    args = parser.parse_args()
    _cap_memory(args.memory_gb)
    if args.replay:
        replay(args.replay, args.seed)
        return
    started = time.perf_counter()
    kinds = fuzz_protocol(args.lines, args.seed)
    warehouse = load_map(MAPS / "vmac2011.mif").warehouse
    with tempfile.TemporaryDirectory(prefix="loadmaster-fuzz-") as tmp:
        folder = Path(tmp)
        kinds["map_files"] = fuzz_maps(args.files // 2, args.seed, folder)
        orders = args.files - args.files // 2
        kinds["order_files"] = fuzz_orders(orders, args.seed, folder, warehouse)
    report = {
        "benchmark": "fuzz",
        "seed": args.seed,
        "tracebacks": sum(tally.tracebacks for tally in kinds.values()),
        "kinds": {kind: tally.report() for kind, tally in kinds.items()},
        "wall_s": round(time.perf_counter() - started, 1),
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
