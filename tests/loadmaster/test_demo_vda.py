"""`loadmaster demo --vehicles vda5050` end to end: its own mosquitto, the supervisor with
`--mqtt` and four pymunk agents speaking VDA 5050, S1 at 25x, exiting when the trucks are
loaded."""

from __future__ import annotations

import subprocess
import sys

import pytest

from loadmaster.broker import BrokerMissing, program

pytestmark = pytest.mark.timeout(240)


def test_the_vda5050_demo_loads_all_twelve_pallets_and_exits_0() -> None:
    try:
        program()
    except BrokerMissing as missing:
        pytest.skip(str(missing))
    argv = [sys.executable, "-m", "loadmaster", "demo", "--vehicles", "vda5050"]
    argv += ["--speed", "25", "--exit-when-done", "--no-browser"]
    argv += ["--http-port", "0", "--tcp-port", "0"]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=220)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "12/12 pallets loaded" in done.stdout
    live = next(line for line in done.stdout.splitlines() if line.startswith("s1 live"))
    assert "12/12" in live and live.rstrip().endswith("ok")
    assert "makespan live / WAREHOUSim" in done.stdout
