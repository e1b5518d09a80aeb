"""`loadmaster demo`: the parts that need no running service (ports, progress, browser, table)."""

from __future__ import annotations

import io
import socket
import subprocess
import sys
import time
import webbrowser
from pathlib import Path

import pytest

from loadmaster import demo
from runrecord import table

REPO = Path(__file__).resolve().parents[2]
STATUS = {
    "pallets_delivered": 3,
    "pallets_ordered": 12,
    "distance_m": 201.5,
    "makespan_s": 95.0,
    "idle_pct": 0.0,
    "waiting_pct": 4.25,
    "collisions": 0,
    "deadlock": False,
    "halted": None,
}


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_busy_port_is_reported_in_one_line_with_exit_status_2() -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        result = subprocess.run(
            [sys.executable, "-m", "loadmaster", "demo", "--http-port", str(port), "--no-browser"],
            capture_output=True,
            text=True,
            timeout=60,
            cwd=REPO,
        )
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert f"port {port}" in result.stderr and "busy" in result.stderr
    assert "--http-port" in result.stderr


def test_progress_without_a_terminal_prints_one_plain_line_per_change() -> None:
    out = io.StringIO()
    progress = demo._Progress(out)
    for delivered in (0, 0, 1, 1, 2):
        progress.show({**STATUS, "pallets_delivered": delivered})
    progress.finish(STATUS)
    assert out.getvalue().splitlines() == [
        "0/12 pallets loaded",
        "1/12 pallets loaded",
        "2/12 pallets loaded",
    ]


def test_progress_on_a_terminal_redraws_a_bar_in_place() -> None:
    out = _Terminal()
    progress = demo._Progress(out, width=12)
    progress.show({**STATUS, "pallets_delivered": 6})
    progress.finish(STATUS)
    assert out.getvalue() == "\r[######------] 6/12 pallets loaded, 95 s\n"


def test_a_deadlock_is_said_at_the_end_of_the_progress() -> None:
    out = io.StringIO()
    demo._Progress(out).finish({**STATUS, "deadlock": True})
    assert "deadlocked" in out.getvalue()


def test_no_browser_is_tried_on_linux_without_a_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)

    def never(url: str) -> bool:
        raise AssertionError("a console browser would take over the terminal")

    monkeypatch.setattr(webbrowser, "open", never)
    assert demo._open_browser("http://127.0.0.1:8000/") is False


def test_a_failing_browser_never_fails_the_demo(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DISPLAY", ":0")

    def broken(url: str) -> bool:
        raise webbrowser.Error("could not locate runnable browser")

    monkeypatch.setattr(webbrowser, "open", broken)
    assert demo._open_browser("http://127.0.0.1:8000/") is False


def test_the_service_status_makes_a_table_iii_row() -> None:
    row = table.row("s1 live", demo.as_result(STATUS))
    assert row[:6] == ("s1 live", "202 m", "1:35", "3/12", "0.00%", "4.25%")
    assert row[-1] == "INCOMPLETE"


def test_the_ready_line_of_the_service_gives_both_addresses() -> None:
    match = demo.READY.search("noise\nloadmaster serve: http://127.0.0.1:8123 tcp 127.0.0.1:7123\n")
    assert match is not None
    assert (match["url"], match["tcp"]) == ("http://127.0.0.1:8123", "127.0.0.1:7123")


def _alive(pid: int) -> bool:
    """Running (a zombie waiting to be reaped counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


SLEEPER = [sys.executable, "-c", "import time; time.sleep(120)"]


def test_children_are_stopped_when_the_demo_block_ends(tmp_path: Path) -> None:
    with demo._children(tmp_path) as children:
        children.start("sleeper", SLEEPER)
        process = children._processes["sleeper"]
        children.check()
    assert process.returncode is not None


def test_a_child_that_exits_early_is_reported_with_its_log(tmp_path: Path) -> None:
    with demo._children(tmp_path) as children:
        children.start("broken", [sys.executable, "-c", "import sys; sys.exit('no map here')"])
        children._processes["broken"].wait()
        with pytest.raises(demo.ChildFailed, match="(?s)broken exited with status 1.*no map here"):
            children.check()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_children_die_with_the_demo_even_when_it_is_killed(tmp_path: Path) -> None:
    script = (
        "import sys, time\n"
        "from pathlib import Path\n"
        "from loadmaster import demo\n"
        f"with demo._children(Path({str(tmp_path)!r})) as children:\n"
        f"    children.start('sleeper', {SLEEPER!r})\n"
        "    print(children._processes['sleeper'].pid, flush=True)\n"
        "    time.sleep(120)\n"
    )
    parent = subprocess.Popen(
        [sys.executable, "-c", script], cwd=REPO, stdout=subprocess.PIPE, text=True
    )
    try:
        assert parent.stdout is not None
        child = int(parent.stdout.readline())
        assert _alive(child)
        parent.kill()
        parent.wait()
        for _ in range(100):
            if not _alive(child):
                break
            time.sleep(0.05)
        assert not _alive(child)
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        if parent.stdout is not None:
            parent.stdout.close()


def test_a_stall_is_said_at_the_end_of_the_progress() -> None:
    out = io.StringIO()
    demo._Progress(out).finish(STATUS, stalled=True)
    assert "no pallet loaded for 1200 simulated s" in out.getvalue()


def test_a_halt_is_said_with_its_reason_at_the_end_of_the_progress() -> None:
    out = io.StringIO()
    reason = "safety monitor: agv-1 and agv-4 overlap 0.61 m at 32.85, 11.16"
    demo._Progress(out).finish({**STATUS, "halted": reason})
    assert f"the service halted the fleet: {reason}" in out.getvalue()
