"""`loadmaster demo`: the supervisor, one agent per dock and a scenario's orders, on loopback.

Everything runs as child processes of the demo (`loadmaster serve`, `loadmaster agent` x N),
each in its own process group so a Ctrl-C reaches only the demo, which then stops them in
order; on Linux each child also gets SIGTERM from the kernel if the demo itself dies, so no
child outlives it. The children's output goes to log files in a temporary folder, shown when
one of them fails. At the end the live run's Table III row is printed beside WAREHOUSim's row
for the same scenario, with the ratio of their makespans.

With `--vehicles vda5050` the agents speak VDA 5050 over MQTT instead of GoTo over TCP: the
demo starts a mosquitto of its own on a free loopback port (`loadmaster.broker`), the
supervisor with `--mqtt` and the agents with `--protocol vda5050`; with `--vehicles mixed`
every second agent does, so both kinds share the lanes.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
import webbrowser
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any, TextIO

import httpx

from loadmaster.broker import Broker, free_port
from runrecord import table
from runrecord.result import status_of
from warehouse.errors import InputError
from warehouse.mif import read_floorplan
from warehouse.model import NodeKind
from warehousim.runner import run_scenario, scenario_files

HOST = "127.0.0.1"
READY = re.compile(r"loadmaster serve: (?P<url>http://\S+?)/? tcp (?P<tcp>\S+)")
READY_TIMEOUT_S = 60.0
POLL_S = 0.5
STOP_TIMEOUT_S = 5.0
STALL_S = 1200.0  # simulated seconds without a delivery: give up waiting (as WAREHOUSim does)
PAPER_RATIO = (20 * 60 + 40) / (6 * 60 + 51)  # Table III, S1: USARSim 20:40 over WHSim 6:51
_PR_SET_PDEATHSIG = 1


class ChildFailed(Exception):
    """A child process exited while the demo still needed it (the message has its log tail)."""


@dataclass(frozen=True)
class ServiceAddress:
    url: str  # http://host:port, no trailing slash
    tcp: str  # host:port for the agents


def run(args: argparse.Namespace) -> int:
    for option, port in (("--http-port", args.http_port), ("--tcp-port", args.tcp_port)):
        _check_port_free(option, port)
    finished = False
    try:
        with live_stack(
            args.scenario, args.speed, args.http_port, args.tcp_port, args.vehicles
        ) as stack:
            posted_at = post_orders(stack.service, stack.order_paths)
            print(f"loadmaster demo: posted {len(stack.order_paths)} orders", flush=True)
            url = f"{stack.service.url}/"
            print(f"loadmaster demo: watch it at {url}", flush=True)
            if not args.no_browser and not _open_browser(url):
                print("loadmaster demo: no browser to open here; open the address yourself")
            live = follow(stack, posted_at, _Progress(sys.stdout))
            finished = True
            _compare(args.scenario, live)
            if not args.exit_when_done:
                print("loadmaster demo: still serving; Ctrl-C to stop", flush=True)
                _serve_until_interrupted(stack.children)
            return 0 if status_of(as_result(live)) == "ok" else 1
    except ChildFailed as failed:
        print(f"loadmaster demo: {failed}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\nloadmaster demo: stopping", file=sys.stderr)
        return 0 if finished else 130


@dataclass(frozen=True)
class LiveStack:
    """A running supervisor with one agent per dock, for one scenario of the reference map."""

    service: ServiceAddress
    children: _Children
    order_paths: list[Path]
    broker: Broker | None = None  # the stack's own mosquitto, for VDA 5050 vehicles


VDA_MANUFACTURER = "loadmaster"
"""The demo's VDA 5050 agents are `<this>/agv-<n>`: vehicle `loadmaster-agv-<n>`."""


@contextmanager
def live_stack(
    scenario: str,
    speed: float,
    http_port: int = 0,
    tcp_port: int = 0,
    vehicles: str = "goto",
    fleet: int | None = None,
) -> Iterator[LiveStack]:
    """Start `loadmaster serve` and the agents (`vehicles`: "goto" over TCP, "vda5050" over a
    mosquitto of the stack's own, or "mixed": every second agent speaks VDA 5050), one in
    each dock or in the first `fleet` docks; stop them all however the block ends.

    SIGTERM to this process behaves as Ctrl-C (KeyboardInterrupt) while the stack runs.
    """
    map_path, order_paths = scenario_files(scenario)
    docks = [s.name for s in read_floorplan(map_path).stations if s.kind is NodeKind.DOCK]
    docks = docks[:fleet]
    with (
        tempfile.TemporaryDirectory(prefix="loadmaster-demo-") as tmp,
        _children(Path(tmp)) as children,
    ):
        broker = _start_broker(children, Path(tmp)) if vehicles != "goto" else None
        service = _start_service(children, map_path, speed, http_port, tcp_port, Path(tmp), broker)
        names = [f"agv-{number}" for number in range(1, len(docks) + 1)]
        registered = []
        for number, (name, dock) in enumerate(zip(names, docks, strict=True)):
            argv = _agent_argv(name, dock, service, map_path)
            if broker is not None and (vehicles == "vda5050" or number % 2 == 1):
                argv += _vda_options(broker, speed)
                registered.append(f"{VDA_MANUFACTURER}-{name}")
            else:
                registered.append(name)
            children.start(name, argv)
        _wait_for_vehicles(service, children, registered)
        yield LiveStack(service, children, order_paths, broker)


def _start_broker(children: _Children, tmp: Path) -> Broker:
    """mosquitto as the first child: stopped last, after the supervisor."""
    broker = Broker(tmp, free_port())
    children.adopt("mosquitto", broker.start(preexec=_child_setup()))
    return broker


def _vda_options(broker: Broker, speed: float) -> list[str]:
    return [
        "--protocol",
        "vda5050",
        "--mqtt",
        broker.address,
        "--speed",
        str(speed),
        "--manufacturer",
        VDA_MANUFACTURER,
    ]


def _wait_for_vehicles(service: ServiceAddress, children: _Children, vehicles: list[str]) -> None:
    """Until every agent is registered, so the orders' clock does not start on an empty floor."""
    deadline = time.monotonic() + READY_TIMEOUT_S
    with httpx.Client(base_url=service.url, timeout=10) as client:
        while time.monotonic() < deadline:
            children.check()
            known = client.get("/vehicles").raise_for_status().json()
            if {v["id"] for v in known if v["registered"]} >= set(vehicles):
                return
            time.sleep(0.1)
    raise ChildFailed(f"the agents did not all register within {READY_TIMEOUT_S:.0f} s")


def _check_port_free(option: str, port: int) -> None:
    """Refuse a busy port up front, in one line, rather than as a child's traceback."""
    if port == 0:
        return
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((HOST, port))
        except OSError:
            raise InputError(option, f"port {port} on {HOST} is busy; choose another") from None


def stop_processes(processes: list[subprocess.Popen[bytes]]) -> None:
    """SIGTERM the running ones in reverse start order (agents before the supervisor, so they
    say BYE and save their state), wait up to STOP_TIMEOUT_S, then SIGKILL whatever is left."""
    running = [p for p in reversed(processes) if p.poll() is None]
    for process in running:
        process.terminate()
    deadline = time.monotonic() + STOP_TIMEOUT_S
    for process in running:
        try:
            process.wait(max(deadline - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


class _Children:
    """The demo's child processes, each with a log file; stopped in reverse start order."""

    def __init__(self, folder: Path) -> None:
        self._folder = folder
        self._processes: dict[str, subprocess.Popen[bytes]] = {}

    def log_path(self, name: str) -> Path:
        return self._folder / f"{name}.log"

    def start(self, name: str, argv: list[str]) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        with open(self.log_path(name), "wb") as log:
            self._processes[name] = subprocess.Popen(
                argv,
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env,
                preexec_fn=_child_setup(),
            )

    def adopt(self, name: str, process: subprocess.Popen[bytes]) -> None:
        """A child started elsewhere (its own log), stopped in turn with the others."""
        self._processes[name] = process

    def process(self, name: str) -> subprocess.Popen[bytes]:
        return self._processes[name]

    def check(self) -> None:
        """Raise ChildFailed if any child has exited."""
        for name, process in self._processes.items():
            code = process.poll()
            if code is not None:
                raise ChildFailed(f"{name} exited with status {code}:\n{self._tail(name)}")

    def stop(self) -> None:
        stop_processes(list(self._processes.values()))

    def _tail(self, name: str, lines: int = 15) -> str:
        text = self.log_path(name).read_text(errors="replace").splitlines()
        return "\n".join(f"  {line}" for line in text[-lines:])


@contextmanager
def _children(folder: Path) -> Iterator[_Children]:
    """Children that are stopped however the demo ends.

    SIGINT and SIGTERM both raise KeyboardInterrupt meanwhile (SIGINT explicitly, as a shell
    starts background jobs with it ignored); both are ignored while the children stop.
    """
    children = _Children(folder)
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield children
    finally:
        for sig in previous:
            signal.signal(sig, signal.SIG_IGN)
        children.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def _child_setup() -> Callable[[], None]:
    """Run in each child before exec: its own process group, and die with the demo (Linux)."""
    prctl = ctypes.CDLL(None, use_errno=True).prctl if sys.platform.startswith("linux") else None

    def setup() -> None:
        os.setpgid(0, 0)
        if prctl is not None:
            prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)

    return setup


def _loadmaster(*arguments: str) -> list[str]:
    return [sys.executable, "-m", "loadmaster", *arguments]


def _start_service(
    children: _Children,
    map_path: Path,
    speed: float,
    http_port: int,
    tcp_port: int,
    tmp: Path,
    broker: Broker | None = None,
) -> ServiceAddress:
    argv = _loadmaster(
        "serve",
        "--map",
        str(map_path),
        "--db",
        str(tmp / "loadmaster.db"),
        "--speed",
        str(speed),
        "--host",
        HOST,
        "--http-port",
        str(http_port),
        "--tcp-port",
        str(tcp_port),
    )
    if broker is not None:
        argv += ["--mqtt", broker.address]
    children.start("serve", argv)
    deadline = time.monotonic() + READY_TIMEOUT_S
    while time.monotonic() < deadline:
        match = READY.search(children.log_path("serve").read_text(errors="replace"))
        if match:
            return ServiceAddress(match["url"].rstrip("/"), match["tcp"])
        children.check()
        time.sleep(0.1)
    raise ChildFailed(f"loadmaster serve did not say it was ready within {READY_TIMEOUT_S:.0f} s")


def _agent_argv(vehicle: str, dock: str, service: ServiceAddress, map_path: Path) -> list[str]:
    return _loadmaster(
        "agent",
        "--id",
        vehicle,
        "--supervisor",
        service.tcp,
        "--map",
        str(map_path),
        "--dock",
        dock,
    )


def post_orders(service: ServiceAddress, order_paths: list[Path]) -> float:
    """POST each truck order file to the service; the service's simulated time just before.

    ChildFailed if the service refuses one.
    """
    with httpx.Client(base_url=service.url, timeout=10) as client:
        posted_at = float(client.get("/status").raise_for_status().json()["sim_s"])
        for path in order_paths:
            answer = client.post(
                "/orders", content=path.read_bytes(), headers={"content-type": "application/xml"}
            )
            if answer.status_code != 201:
                raise ChildFailed(
                    f"the service refused {path.name}: {answer.status_code} {answer.text[:500]}"
                )
    return posted_at


def follow(stack: LiveStack, posted_at: float, progress: _Progress | None = None) -> dict[str, Any]:
    """Poll GET /status until every pallet is delivered, the fleet deadlocks or the service
    halts it (its safety monitor saw two vehicles overlap, say).

    Returns the last status (its `makespan_s` runs from the first order to the last delivery,
    as in WAREHOUSim).
    """
    delivered, since = -1, posted_at
    with httpx.Client(base_url=stack.service.url, timeout=10) as client:
        while True:
            stack.children.check()
            status = client.get("/status").raise_for_status().json()
            if progress is not None:
                progress.show(status)
            if status["pallets_delivered"] != delivered:
                delivered, since = status["pallets_delivered"], status["sim_s"]
            stalled = status["sim_s"] - since > STALL_S
            ordered = status["pallets_ordered"]
            ended = status["deadlock"] or status["halted"] or stalled
            if ended or (ordered and delivered >= ordered):
                if progress is not None:
                    progress.finish(status, stalled)
                return {**status, "stalled": stalled}
            time.sleep(POLL_S)


class _Progress:
    """A bar redrawn in place on a terminal; one line per change otherwise."""

    def __init__(self, out: TextIO, width: int = 30) -> None:
        self._out = out
        self._tty = out.isatty()
        self._width = width
        self._last = ""

    def show(self, status: dict[str, Any]) -> None:
        done, ordered = status["pallets_delivered"], status["pallets_ordered"]
        if self._tty:
            filled = round(self._width * done / ordered) if ordered else 0
            bar = "#" * filled + "-" * (self._width - filled)
            line = f"\r[{bar}] {done}/{ordered} pallets loaded, {status['makespan_s']:.0f} s"
        else:
            line = f"{done}/{ordered} pallets loaded\n"
        if line != self._last:
            self._out.write(line)
            self._out.flush()
            self._last = line

    def finish(self, status: dict[str, Any], stalled: bool = False) -> None:
        if self._tty:
            self._out.write("\n")
        if status["deadlock"]:
            self._out.write("loadmaster demo: the fleet is deadlocked\n")
        elif status["halted"]:
            self._out.write(f"loadmaster demo: the service halted the fleet: {status['halted']}\n")
        elif stalled:
            self._out.write(f"loadmaster demo: no pallet loaded for {STALL_S:.0f} simulated s\n")
        self._out.flush()


def _compare(scenario: str, live: dict[str, Any]) -> None:
    """Print the live Table III row beside WAREHOUSim's, and the ratio of the makespans."""
    sim = run_scenario(scenario)
    rows = [table.row(f"{scenario} live", as_result(live)), table.row(f"{scenario} sim", sim)]
    print(table.render(rows))
    if sim["makespan_s"] > 0:
        ratio = live["makespan_s"] / sim["makespan_s"]
        print(
            f"makespan live / WAREHOUSim: {ratio:.2f} "
            f"(the paper's S1, USARSim / WHSim: {PAPER_RATIO:.2f})"
        )


def as_result(status: dict[str, Any]) -> dict[str, Any]:
    """The service's /status with the fields Table III rows need that it may not report."""
    return {
        "lower_bound_s": None,
        "moves_held": "-",
        "safety_violations": [],
        "order_violations": 0,
        **status,
    }


def _serve_until_interrupted(children: _Children) -> None:
    while True:
        children.check()
        time.sleep(POLL_S)


def _open_browser(url: str) -> bool:
    """Open `url` in a graphical browser if there is one; never a console browser, never fail."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return False
    try:
        return webbrowser.open(url)
    except webbrowser.Error:
        return False
