"""Fault injection: real supervisors and agents, crashed and cut off at random, checked afterwards.

Each run starts `loadmaster serve` on a scenario's map with a fresh `--db`, four `loadmaster
agent`s (each with `--state` and `--pose-log`; one of them talks through a `FaultProxy`),
posts the scenario's orders and injects seeded random faults while the fleet works:

- `supervisor_kill`: SIGKILL the supervisor (after a random number of deliveries, at a
  random moment, or when vehicles queue on a lane while one works at a station) and start
  it again on the same `--db` after its `duration_s`; a third of them kill the restarted
  supervisor again `again_s` later, while its vehicles are still coming back;
- `agent_kill`: SIGKILL one agent and start it again with its `--state` after `duration_s`;
- `blackhole`: the proxied vehicle's link goes dark (no FIN, no RST) for `duration_s`, then
  resumes or is reset;
- `garble`: the proxy duplicates and reorders lines both ways for `duration_s`.

A process that exits without being killed by the run (another program may stop it) is
recorded as `external_exit` and started again, as after a crash.

A run ends when every pallet is delivered (and the faults are over) or at the timeout. It
passes when every pallet was delivered exactly once (the supervisor's orders and its
database, and the agents' own logs: as many lifts and drops as pallets), each truck was
loaded in order (stop groups never interleaved), and `bench.pose_log_check` finds no two
footprints overlapping in the agents' pose logs. A failed run keeps its folder (logs, db).

    python -m bench.faults --runs 20 [--seed S] [--speed K] [--scenarios s1 s2 s3]

prints one JSON object: every run, then a summary.
"""

from __future__ import annotations

import argparse
import json
import random
import shutil
import sqlite3
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import httpx

from bench.fault_proxy import FaultProxy
from bench.fault_stack import HOST, AgentSpec, Stack, StackFailed
from bench.pose_log_check import check_files
from warehouse.mif import read_floorplan
from warehouse.model import NodeKind
from warehousim.runner import scenario_files

KINDS = ("supervisor_kill", "agent_kill", "blackhole", "garble")
POLL_S = 0.1
BUSY_WAIT_S = 10.0
MAX_EXTERNAL_EXITS = 3  # per process: more and it is crashing, not being stopped
SETTLE_S = 2.0  # wall seconds of driving home recorded after the last delivery


@dataclass(frozen=True)
class Fault:
    """One planned fault: at `at_s` wall seconds into the run, or after `after_delivered`."""

    kind: str
    at_s: float | None = None
    after_delivered: int | None = None
    vehicle: str | None = None
    duration_s: float = 0.0
    drop: bool = False  # blackhole: reset the connection when the light returns
    when_busy: bool = False  # wait (up to BUSY_WAIT_S) for queued and working vehicles
    again_s: float | None = None  # kill the restarted supervisor again this soon after


@dataclass
class FaultRunOutcome:
    seed: int
    scenario: str
    faults: list[dict[str, Any]] = field(default_factory=list)
    delivered: int = 0
    expected: int = 0
    lost: int = 0
    duplicated: int = 0
    in_order: bool = False
    lifts: int = 0
    drops: int = 0
    overlaps: int = 0
    min_gap_m: float | None = None
    overlaps_paced: int = 0  # on the agents' pacing clock: informative, see pose_log_check
    duration_s: float = 0.0
    complete: bool = False
    problems: list[str] = field(default_factory=list)
    folder: str | None = None


def plan(
    rng: random.Random, vehicles: Sequence[str], proxied: str, expected: int, span_s: float
) -> list[Fault]:
    """One fault of each kind and, in half the runs, a second supervisor kill, at random
    moments within the first `span_s` wall seconds. A supervisor kill comes after a random
    number of deliveries, at a random moment, or at the first moment after one when a vehicle
    works at a station while two others share a lane (falling back to the moment itself)."""

    def moment() -> float:
        return round(rng.uniform(0.1 * span_s, span_s), 2)

    def down() -> float:
        return round(rng.uniform(0.2, 3.0), 2)

    def supervisor_kill() -> Fault:
        trigger = rng.choice(("delivered", "moment", "busy"))
        again = round(rng.uniform(0.2, 3.0), 2) if rng.random() < 1 / 3 else None
        if trigger == "delivered":
            count = rng.randint(1, expected - 1)
            return Fault("supervisor_kill", after_delivered=count, duration_s=down(), again_s=again)
        return Fault(
            "supervisor_kill",
            at_s=moment(),
            duration_s=down(),
            when_busy=trigger == "busy",
            again_s=again,
        )

    kills = [supervisor_kill() for _ in range(rng.choice((1, 2)))]
    return [
        *kills,
        Fault("agent_kill", at_s=moment(), vehicle=rng.choice(list(vehicles)), duration_s=down()),
        Fault(
            "blackhole",
            at_s=moment(),
            vehicle=proxied,
            duration_s=round(rng.uniform(1.0, 8.0), 2),
            drop=rng.random() < 0.5,
        ),
        Fault(
            "garble", at_s=moment(), vehicle=proxied, duration_s=round(rng.uniform(3.0, 10.0), 2)
        ),
    ]


class _Run:
    """Drives one run: polls the supervisor, injects the planned faults, ends them later."""

    def __init__(
        self, stack: Stack, proxy: FaultProxy, faults: list[Fault], timeout_s: float
    ) -> None:
        self.stack, self.proxy, self.timeout_s = stack, proxy, timeout_s
        self.pending = list(faults)
        self.later: list[tuple[float, Callable[[], None]]] = []
        self.injected: list[dict[str, Any]] = []
        self.status: dict[str, Any] | None = None
        self.orders: list[dict[str, Any]] = []
        self.problems: list[str] = []
        self._started = time.monotonic()
        self._client = httpx.Client(base_url=stack.url, timeout=2)

    def elapsed(self) -> float:
        return time.monotonic() - self._started

    def run(self) -> None:
        finished_at: float | None = None
        try:
            while True:
                self._restart_exited()
                current = self._get("/status")
                if current is not None:
                    self.status = current
                self._inject_due(None if current is None else current["pallets_delivered"])
                self._end_due()
                if current is not None and _all_delivered(current) and not self.later:
                    finished_at = finished_at if finished_at is not None else self.elapsed()
                    if self.elapsed() - finished_at >= SETTLE_S:
                        break
                if self.elapsed() > self.timeout_s:
                    self.problems.append(f"timeout after {self.timeout_s:.0f} s")
                    break
                time.sleep(POLL_S)
            orders = self._get("/orders")
            self.orders = orders if isinstance(orders, list) else []
        finally:
            self._client.close()

    def _restart_exited(self) -> None:
        """A process stopped from outside the run is recorded and started again, as after a
        crash; one that keeps exiting ends the run."""
        for name, status in self.stack.exited():
            self.injected.append(
                {"kind": "external_exit", "at_s": round(self.elapsed(), 2), "target": name}
                | {"status": status}
            )
            exits = sum(1 for f in self.injected if f.get("target") == name and "status" in f)
            if exits > MAX_EXTERNAL_EXITS:
                raise StackFailed(
                    f"{name} keeps exiting (status {status}):\n{self.stack.tail(name)}"
                )
            self.stack.restart(name)

    def _get(self, path: str) -> Any:
        if not self.stack.alive("serve"):
            return None
        try:
            return self._client.get(path).raise_for_status().json()
        except httpx.HTTPError:
            return None

    def _inject_due(self, delivered: int | None) -> None:
        for fault in list(self.pending):
            timed = fault.at_s is not None and self.elapsed() >= fault.at_s
            busy = None
            if timed and fault.when_busy and fault.at_s is not None:
                busy = self._busy()
                timed = busy or self.elapsed() >= fault.at_s + BUSY_WAIT_S
            counted = (
                fault.after_delivered is not None and (delivered or 0) >= fault.after_delivered
            )
            if (timed or (counted and delivered is not None)) and self._inject(fault, delivered):
                self.pending.remove(fault)
                if busy is not None:
                    self.injected[-1]["busy"] = busy

    def _busy(self) -> bool:
        """A vehicle loads or unloads at a station while two others hold one lane."""
        vehicles = self._get("/vehicles") or []
        working = any(v["phase"] in ("loading", "unloading") for v in vehicles)
        lanes = Counter(lane for v in vehicles for lane in set(v["released"]))
        return working and any(n >= 2 for n in lanes.values())

    def _inject(self, fault: Fault, delivered: int | None) -> bool:
        """Start the fault now; False if it cannot start yet (its process is down)."""
        target = "serve" if fault.kind == "supervisor_kill" else fault.vehicle
        assert target is not None
        if fault.kind in ("supervisor_kill", "agent_kill"):
            if not self.stack.alive(target):
                return False
            self.stack.kill(target)
            self._after(fault.duration_s, lambda: self._restart(target, fault))
        elif fault.kind == "blackhole":
            self.proxy.go_dark()
            self._after(fault.duration_s, lambda: self.proxy.go_light(fault.drop))
        else:
            self.proxy.garble(0.1, 0.1)
            self._after(fault.duration_s, lambda: self.proxy.garble(0.0, 0.0))
        record = {"kind": fault.kind, "at_s": round(self.elapsed(), 2), "delivered": delivered}
        record |= {"target": target, "duration_s": fault.duration_s}
        if fault.again_s is not None:
            record["again_s"] = fault.again_s
        if fault.kind == "blackhole":
            record["then"] = "drop" if fault.drop else "resume"
        self.injected.append(record)
        return True

    def _restart(self, target: str, fault: Fault) -> None:
        self.stack.restart(target)
        if fault.again_s is not None:  # killed again while the vehicles come back
            again = replace(fault, again_s=None, at_s=None, after_delivered=None)
            self._after(fault.again_s, lambda: self._inject_now(again))

    def _inject_now(self, fault: Fault) -> None:
        if not self._inject(fault, None):
            self.pending.append(replace(fault, at_s=0.0))

    def _after(self, seconds: float, action: Callable[[], None]) -> None:
        self.later.append((self.elapsed() + seconds, action))

    def _end_due(self) -> None:
        due = [entry for entry in self.later if entry[0] <= self.elapsed()]
        for entry in due:
            self.later.remove(entry)
            entry[1]()


def _all_delivered(status: dict[str, Any]) -> bool:
    return (
        bool(status["pallets_ordered"]) and status["pallets_delivered"] >= status["pallets_ordered"]
    )


def run_once(
    seed: int,
    scenario: str,
    speed: float,
    folder: Path,
    timeout_s: float,
    span_s: float,
    faults: Sequence[Fault] | None = None,
) -> FaultRunOutcome:
    """One run in `folder`: start, post the orders, inject, wait, stop, check.

    `faults` replaces the seeded plan (a blackhole or garble always hits the proxied vehicle,
    which the seed chooses).
    """
    rng = random.Random(seed)
    result = FaultRunOutcome(seed, scenario, folder=str(folder))
    map_path, order_paths = scenario_files(scenario)
    docks = [s.name for s in read_floorplan(map_path).stations if s.kind is NodeKind.DOCK]
    vehicles = [f"agv-{n}" for n in range(1, len(docks) + 1)]
    proxied = rng.choice(vehicles)
    stack = Stack(folder, map_path, speed)
    proxy = FaultProxy((HOST, stack.tcp_port), random.Random(rng.random()))
    proxy.start()
    started = time.monotonic()
    run: _Run | None = None
    try:
        stack.start_service()
        for vehicle, dock in zip(vehicles, docks, strict=True):
            address = f"{HOST}:{proxy.port}" if vehicle == proxied else stack.tcp
            stack.start_agent(AgentSpec(vehicle, dock, address))
        stack.wait_registered()
        result.expected = _post_orders(stack.url, order_paths)
        if faults is None:
            faults = plan(rng, vehicles, proxied, result.expected, span_s)
        run = _Run(stack, proxy, [_aimed(f, proxied) for f in faults], timeout_s)
        run.run()
        result.problems = run.problems + [f"not injected: {f.kind}" for f in run.pending]
        _check_orders(result, run.orders)
    except StackFailed as failed:
        result.problems.append(str(failed))
    finally:
        result.faults = run.injected if run is not None else []
        stack.stop()
        proxy.stop()
        result.duration_s = round(time.monotonic() - started, 2)
    _check_store(result, folder / "loadmaster.db")
    _check_poses(result, stack.pose_logs())
    _check_crashes(result, stack)
    result.complete = not [p for p in result.problems if not p.startswith("not injected")]
    return result


def _aimed(fault: Fault, proxied: str) -> Fault:
    if fault.kind in ("blackhole", "garble"):
        return replace(fault, vehicle=proxied)
    return fault


def _post_orders(url: str, order_paths: list[Path]) -> int:
    """POST each order file; the number of pallets they order."""
    with httpx.Client(base_url=url, timeout=10) as client:
        for path in order_paths:
            answer = client.post(
                "/orders", content=path.read_bytes(), headers={"content-type": "application/xml"}
            )
            if answer.status_code != 201:
                raise StackFailed(f"{path.name} refused: {answer.status_code} {answer.text}")
        return int(client.get("/status").raise_for_status().json()["pallets_ordered"])


def _check_orders(result: FaultRunOutcome, orders: list[dict[str, Any]]) -> None:
    """Delivered once each and loaded stop group by stop group, from the supervisor's view."""
    if not orders:
        result.problems.append("no order view at the end")
        return
    result.in_order = True
    for order in orders:
        group_of = {m: i for i, group in enumerate(order["missions"]) for m in group}
        loaded = [entry["mission"] for entry in order["loaded"]]
        groups = [group_of[m] for m in loaded]
        if groups != sorted(groups):
            result.in_order = False
            result.problems.append(f"{order['id']} loaded out of order: {loaded}")
        result.delivered += len(set(loaded))
        result.duplicated += len(loaded) - len(set(loaded))
    result.lost = result.expected - result.delivered
    if result.lost:
        result.problems.append(f"{result.lost} pallets not delivered")


def _check_store(result: FaultRunOutcome, db: Path) -> None:
    """The database's own record: one delivery row and one 'delivered' history entry each."""
    if not db.exists():
        return
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as connection:
        rows = connection.execute("SELECT count(*) FROM deliveries").fetchone()[0]
        history = connection.execute(
            "SELECT mission FROM history WHERE kind = 'delivered'"
        ).fetchall()
    connection.close()
    twice = sum(n - 1 for n in Counter(m for (m,) in history).values() if n > 1)
    result.duplicated = max(result.duplicated, twice)
    if twice:
        result.problems.append(f"{twice} missions delivered twice in the history")
    if rows != result.delivered:
        result.problems.append(f"{rows} delivery rows for {result.delivered} pallets delivered")


def _check_poses(result: FaultRunOutcome, logs: list[Path]) -> None:
    """The agents' own logs: no footprint overlap, and one lift and one drop per pallet."""
    report = check_files([p for p in logs if p.exists()])
    result.overlaps = len(report.overlaps)
    result.min_gap_m = None if report.min_gap_pair is None else round(report.min_gap_m, 4)
    result.lifts, result.drops = report.lifts, report.drops
    result.overlaps_paced = len(
        check_files([p for p in logs if p.exists()], clock="paced").overlaps
    )
    for overlap in report.overlaps[:5]:
        result.problems.append(
            f"{overlap.pair[0]} and {overlap.pair[1]} overlap by {overlap.depth_m:.3f} m "
            f"at unix {overlap.start_wall:.2f}-{overlap.end_wall:.2f}: {overlap.poses}"
        )
    if (report.lifts, report.drops) != (result.expected, result.expected):
        result.problems.append(
            f"{report.lifts} lifts and {report.drops} drops for {result.expected} pallets"
        )


def _check_crashes(result: FaultRunOutcome, stack: Stack) -> None:
    for log in sorted(stack.folder.glob("*.log")):
        if "Traceback" in log.read_text(errors="replace"):
            result.problems.append(f"a traceback in {log.name}")


def summary(results: list[FaultRunOutcome]) -> dict[str, Any]:
    gaps = [r.min_gap_m for r in results if r.min_gap_m is not None]
    return {
        "runs": len(results),
        "runs_complete": sum(r.complete for r in results),
        "total_overlaps": sum(r.overlaps for r in results),
        "total_overlaps_paced": sum(r.overlaps_paced for r in results),
        "pallets_lost": sum(max(r.lost, 0) for r in results),
        "pallets_duplicated": sum(r.duplicated for r in results),
        "runs_in_order": sum(r.in_order for r in results),
        "min_gap_m": min(gaps) if gaps else None,
        "faults_injected": dict(Counter(f["kind"] for r in results for f in r.faults)),
        "runs_with_external_exits": sum(
            any(f["kind"] == "external_exit" for f in r.faults) for r in results
        ),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m bench.faults", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--speed", type=float, default=10.0)
    parser.add_argument("--scenarios", nargs="+", default=["s1", "s2", "s3"])
    parser.add_argument("--timeout", type=float, default=300.0, help="wall seconds per run")
    parser.add_argument("--span", type=float, help="faults start within this many wall s")
    parser.add_argument("--keep", action="store_true", help="keep the folders of passed runs")
    args = parser.parse_args(argv)
    span_s = args.span if args.span is not None else 400.0 / args.speed
    base = Path(tempfile.mkdtemp(prefix="loadmaster-faults-"))
    results: list[FaultRunOutcome] = []
    for index in range(args.runs):
        seed, scenario = args.seed + index, args.scenarios[index % len(args.scenarios)]
        folder = base / f"run-{index:02d}-{scenario}-seed{seed}"
        folder.mkdir()
        result = run_once(seed, scenario, args.speed, folder, args.timeout, span_s)
        if result.complete and not args.keep:
            shutil.rmtree(folder)
            result.folder = None
        results.append(result)
        print(json.dumps({"run": index, **asdict(result)}), file=sys.stderr, flush=True)
    print(json.dumps({"runs": [asdict(r) for r in results], "summary": summary(results)}, indent=2))
    return 0 if all(r.complete for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
