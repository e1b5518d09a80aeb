"""Fixtures for the browser tests: real `loadmaster` servers, headless chromium (the run log
they replay is `run_log`, from tests/conftest.py).

Servers run as real processes on ephemeral loopback ports (`--http-port 0`); the address comes
from the line they print. Chromium is Debian's (`apt-get install chromium`): without it every
browser test is skipped with that reason. Screenshots go to artifacts/ (gitignored).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "artifacts"
CHROMIUM_ARGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
START_TIMEOUT_S = 60


def start_server(args: list[str], pattern: str) -> tuple[subprocess.Popen[str], re.Match[str]]:
    """Start `loadmaster ARGS` and wait for its address line (matching `pattern`)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "loadmaster", *args],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    assert proc.stdout is not None
    lines: list[str] = []
    for line in proc.stdout:
        lines.append(line)
        found = re.search(pattern, line)
        if found:
            return proc, found
        if len(lines) > 200:
            break
    stop(proc)
    raise AssertionError("server did not start:\n" + "".join(lines))


def stop(proc: subprocess.Popen[str]) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    if proc.stdout is not None:
        proc.stdout.close()


@pytest.fixture(scope="session")
def chromium() -> Iterator[Any]:
    executable = shutil.which("chromium")
    if executable is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()


@pytest.fixture(scope="session")
def replay_url(run_log: Path) -> Iterator[str]:
    log = run_log
    proc, found = start_server(
        ["replay", str(log), "--http-port", "0", "--no-browser"],
        r"loadmaster replay: (http://\S+)",
    )
    try:
        yield found.group(1).rstrip("/")
    finally:
        stop(proc)


REFERENCE_MAP = REPO / "maps" / "vmac2011.mif"


@pytest.fixture(scope="session")
def live_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """`loadmaster serve` on the reference map at 5x speed, with one agent in Dock-1."""
    with _live(tmp_path_factory.mktemp("live")) as url:
        yield url


@pytest.fixture(scope="session")
def guarded_live(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, str]]:
    """As `live_url`, with an api token and a read token given in files: (url, api token)."""
    folder = tmp_path_factory.mktemp("guarded")
    (folder / "api.token").write_text("page-api-token\n")
    (folder / "read.token").write_text("page-read-token\n")
    tokens = ["--api-token-file", str(folder / "api.token")]
    tokens += ["--read-token-file", str(folder / "read.token")]
    with _live(folder, *tokens) as url:
        yield url, "page-api-token"


@contextmanager
def _live(folder: Path, *options: str) -> Iterator[str]:
    serve, found = start_server(
        [
            "serve",
            "--map",
            str(REFERENCE_MAP),
            "--http-port",
            "0",
            "--tcp-port",
            "0",
            "--db",
            str(folder / "live.db"),
            "--speed",
            "5",
            *options,
        ],
        r"loadmaster serve: (http://\S+?)/? tcp (\S+)",
    )
    agent = None
    try:
        agent, _ = start_server(
            ["agent", "--id", "agv-1", "--supervisor", found.group(2), "--dock", "Dock-1"],
            r"welcomed by the supervisor",
        )
        yield found.group(1)
    finally:
        if agent is not None:
            stop(agent)
        stop(serve)


class PageWatch:
    """A page plus every console error and uncaught exception it produced."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.errors: list[str] = []
        page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: self.errors.append(f"uncaught: {e}"))

    def screenshot(self, name: str) -> Path:
        ARTIFACTS.mkdir(exist_ok=True)
        path = ARTIFACTS / f"{name}.png"
        self.page.screenshot(path=str(path), full_page=True)
        return path


@pytest.fixture
def open_page(chromium: Any) -> Iterator[Callable[..., PageWatch]]:
    contexts: list[Any] = []

    def _open(url: str, width: int = 1280, height: int = 800) -> PageWatch:
        context = chromium.new_context(viewport={"width": width, "height": height})
        contexts.append(context)
        watch = PageWatch(context.new_page())
        watch.page.goto(url)
        return watch

    try:
        yield _open
    finally:
        for context in contexts:
            context.close()


SHOWN = """() => Object.fromEntries([...document.querySelectorAll('#vehicles li')].map(
  (li) => [li.dataset.vehicle, [li.dataset.phase, li.dataset.held, li.dataset.mission]]))"""


def told(url: str) -> dict[str, list[str]]:
    """What `/vehicles` says of each registered vehicle, as the page's list marks it."""
    views = httpx.get(f"{url}/vehicles", timeout=5).json()
    return {
        v["id"]: [v["phase"], "yes" if v["held"] else "no", v["mission"] or ""]
        for v in views
        if v["registered"]
    }


@pytest.fixture
def shown_as_told() -> Callable[[Any, str, float], dict[str, list[str]]]:
    """Wait until the page's vehicle list (phase, held, mission of each vehicle) is what the
    server says at that moment (read before and after the page, so a change in between does
    not count), and return it; fail after `timeout_s` with both sides."""

    def _wait(page: Any, url: str, timeout_s: float = 10.0) -> dict[str, list[str]]:
        deadline = time.monotonic() + timeout_s
        while True:
            before = told(url)
            shown = page.evaluate(SHOWN)
            if shown == before == told(url):
                return before
            if time.monotonic() > deadline:
                raise AssertionError(f"the page shows {shown}, the server says {before}")
            page.wait_for_timeout(100)

    return _wait
