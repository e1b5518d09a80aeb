"""A mosquitto MQTT broker of our own on loopback, for the demo, the benchmarks and the tests.

Debian's `mosquitto` runs in the foreground with a config file that listens on 127.0.0.1
only, lets anyone in (nothing else can reach a loopback port) and keeps nothing on disk.
`Broker` may be stopped and started again on the same port (a test of a broker that goes
away); `mosquitto(folder)` is the usual start-use-stop.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

HOST = "127.0.0.1"
START_TIMEOUT_S = 10.0


class BrokerMissing(RuntimeError):
    """mosquitto is not installed."""


def program() -> str:
    """The mosquitto executable; BrokerMissing says how to install it."""
    found = shutil.which("mosquitto") or (
        "/usr/sbin/mosquitto" if Path("/usr/sbin/mosquitto").exists() else None
    )
    if found is None:
        raise BrokerMissing("mosquitto is not installed (apt-get install -y mosquitto)")
    return found


def free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return int(s.getsockname()[1])


@dataclass
class Broker:
    """A mosquitto process on 127.0.0.1:`port`, its config and log in `folder`."""

    folder: Path
    port: int
    process: subprocess.Popen[bytes] | None = None

    @property
    def url(self) -> str:
        return f"mqtt://{HOST}:{self.port}"

    @property
    def address(self) -> str:
        return f"{HOST}:{self.port}"

    def start(self, preexec: Callable[[], None] | None = None) -> subprocess.Popen[bytes]:
        """Start it (`preexec` runs in the child before exec) and wait until it listens."""
        config = self.folder / "mosquitto.conf"
        config.write_text(f"listener {self.port} {HOST}\nallow_anonymous true\npersistence false\n")
        with (self.folder / "mosquitto.log").open("ab") as log:
            self.process = subprocess.Popen(
                [program(), "-c", str(config)], stdout=log, stderr=log, preexec_fn=preexec
            )
        self._wait_listening()
        return self.process

    def stop(self) -> None:
        if self.process is not None:
            self.process.terminate()
            self.process.wait(10)
            self.process = None

    def _wait_listening(self) -> None:
        assert self.process is not None
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"mosquitto exited with {self.process.returncode}")
            with socket.socket() as s:
                if s.connect_ex((HOST, self.port)) == 0:
                    return
            time.sleep(0.05)
        raise RuntimeError(f"mosquitto did not listen on {self.port} within {START_TIMEOUT_S} s")


@contextmanager
def mosquitto(folder: Path) -> Iterator[Broker]:
    """A broker on a free loopback port for the block."""
    broker = Broker(folder, free_port())
    broker.start()
    try:
        yield broker
    finally:
        broker.stop()
