"""The processes of one fault run: `loadmaster serve` and its agents, killable and restartable.

Every process is a real `python -m loadmaster` child in its own session, with its output in a
log file of the run's folder. The supervisor listens on fixed ports chosen once, so a restart
on the same `--db` is found at the same address by agents that reconnect; each agent has its
own `--state` and `--pose-log` in the folder, so an agent restarted after `kill -9` starts
where its body stood. `kill` is SIGKILL: no BYE, no final save, as in a crash.
"""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import httpx

from loadmaster.demo import stop_processes

HOST = "127.0.0.1"
READY = re.compile(r"loadmaster serve: http://\S+ tcp \S+")
READY_TIMEOUT_S = 60.0


class StackFailed(Exception):
    """A process of the run would not start or register (the message says which)."""


@dataclass(frozen=True)
class AgentSpec:
    vehicle: str
    dock: str
    supervisor: str  # HOST:PORT it connects to (the supervisor's, or a proxy's)


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind((HOST, 0))
        return int(probe.getsockname()[1])


class Stack:
    """One run's supervisor and agents, all logging into `folder`."""

    def __init__(self, folder: Path, map_path: Path, speed: float) -> None:
        self.folder = folder
        self.map_path = map_path
        self.speed = speed
        self.http_port = free_port()
        self.tcp_port = free_port()
        self.url = f"http://{HOST}:{self.http_port}"
        self.tcp = f"{HOST}:{self.tcp_port}"
        self._processes: dict[str, subprocess.Popen[bytes]] = {}
        self._agents: dict[str, AgentSpec] = {}
        self.starts: dict[str, int] = {}
        self._killed: set[str] = set()  # killed by the run, to be restarted by it

    # --- the supervisor --------------------------------------------------------------------
    def start_service(self) -> None:
        """Start `loadmaster serve` on the run's db and ports; wait until it says it listens."""
        argv = [
            *("serve", "--map", str(self.map_path), "--db", str(self.folder / "loadmaster.db")),
            *("--speed", str(self.speed), "--host", HOST),
            *("--http-port", str(self.http_port), "--tcp-port", str(self.tcp_port)),
            *("--log", str(self.folder / "run.jsonl")),
        ]
        log = self._start("serve", argv)
        deadline = time.monotonic() + READY_TIMEOUT_S
        while time.monotonic() < deadline:
            text = log.read_text(errors="replace")
            if READY.findall(text)[self.starts["serve"] - 1 :]:
                return
            if self._processes["serve"].poll() is not None:
                raise StackFailed(f"loadmaster serve exited:\n{self.tail('serve')}")
            time.sleep(0.05)
        raise StackFailed("loadmaster serve did not say it was ready")

    # --- agents ----------------------------------------------------------------------------
    def start_agent(self, spec: AgentSpec) -> None:
        self._agents[spec.vehicle] = spec
        stem = self.folder / spec.vehicle
        argv = [
            *("agent", "--id", spec.vehicle, "--supervisor", spec.supervisor),
            *("--map", str(self.map_path), "--dock", spec.dock),
            *("--state", f"{stem}.state", "--pose-log", f"{stem}.poses.jsonl", "--verbose"),
        ]
        self._start(spec.vehicle, argv)

    def restart(self, name: str) -> None:
        """Start a killed process again, with the same arguments."""
        if name == "serve":
            self.start_service()
        else:
            self.start_agent(self._agents[name])

    def pose_logs(self) -> list[Path]:
        return sorted(self.folder / f"{v}.poses.jsonl" for v in self._agents)

    def wait_registered(self, timeout_s: float = READY_TIMEOUT_S) -> None:
        deadline = time.monotonic() + timeout_s
        with httpx.Client(base_url=self.url, timeout=5) as client:
            while time.monotonic() < deadline:
                self.check()
                known = client.get("/vehicles").raise_for_status().json()
                if {v["id"] for v in known if v["registered"]} >= set(self._agents):
                    return
                time.sleep(0.1)
        raise StackFailed("the agents did not all register")

    # --- any process -----------------------------------------------------------------------
    def kill(self, name: str) -> None:
        """SIGKILL, as in a crash: no goodbye, nothing saved."""
        process = self._processes[name]
        self._killed.add(name)
        process.kill()
        process.wait()

    def alive(self, name: str) -> bool:
        return self._processes[name].poll() is None

    def exited(self) -> list[tuple[str, int]]:
        """The processes that exited although the run did not kill them, with their status
        (another program on the machine may stop them too: a fault like any other)."""
        return [
            (name, code)
            for name, process in self._processes.items()
            if (code := process.poll()) is not None and name not in self._killed
        ]

    def check(self) -> None:
        """StackFailed if a process that should run has exited by itself."""
        for name, code in self.exited():
            raise StackFailed(f"{name} exited with status {code}:\n{self.tail(name)}")

    def stop(self) -> None:
        stop_processes(list(self._processes.values()))

    def log_path(self, name: str) -> Path:
        return self.folder / f"{name}.log"

    def tail(self, name: str, lines: int = 15) -> str:
        text = self.log_path(name).read_text(errors="replace").splitlines()
        return "\n".join(text[-lines:])

    def _start(self, name: str, arguments: list[str]) -> Path:
        path = self.log_path(name)
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        with path.open("ab") as log:
            self._processes[name] = subprocess.Popen(
                [sys.executable, "-m", "loadmaster", *arguments],
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env,
                start_new_session=True,
            )
        self.starts[name] = self.starts.get(name, 0) + 1
        self._killed.discard(name)
        return path


__all__ = ["AgentSpec", "Stack", "StackFailed", "free_port"]
