"""The League of Robot Runners start kit's own planner on the same problem (`--start-kit DIR`).

DIR is MAPF-Competition/Start-Kit as `fetch` brings it (a git directory, bare or a checkout;
its tag v2.1.2 is used) or a plain copy of the kit whose version.txt says 2.1.2. The kit is
built once per commit in a cache folder outside the repository (`$XDG_CACHE_HOME/loadmaster/
lorr-start-kit`, else ~/.cache/...) with Debian's build-essential, cmake and libboost-all-dev,
as the kit's own compile.sh does, and run as its README says: `lifelong -i PROBLEM -o OUT -s
STEPS -t 100` (100 ms of planning per timestep, the limit our figures are compared against).
Its throughput is `numTaskFinished` in OUT over the steps. Its planner is anytime, so its runs
do not repeat bit for bit (NOTES.md: 5.73 +- 0.11 tasks per step on warehouse_small_200).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

TAG = "v2.1.2"
VERSION = "2.1.2"
PLAN_TIME_LIMIT_MS = 100
BUILD_HINT = "on Debian: apt-get install build-essential cmake libboost-all-dev"


class StartKitError(RuntimeError):
    """The kit could not be found, built or run; the message says which and why."""


@dataclass(frozen=True)
class KitRun:
    tasks_finished: int
    steps: int
    source: str  # the commit built, or the plain folder's digest
    command: tuple[str, ...]
    wall_s: float

    @property
    def tasks_per_step(self) -> float:
        return self.tasks_finished / self.steps if self.steps else 0.0


def cache_root() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "loadmaster" / "lorr-start-kit"


def run_start_kit(
    kit: Path,
    problem: Path,
    steps: int,
    cache: Path | None = None,
    plan_ms: int = PLAN_TIME_LIMIT_MS,
) -> KitRun:
    """Build the kit at `kit` (once) and run its default planner on `problem` for `steps`,
    with `plan_ms` of planning per timestep (the competition's 100 unless asked)."""
    binary, source = build(kit, cache or cache_root())
    with tempfile.TemporaryDirectory(prefix="lorr-kit-") as out_dir:
        out = Path(out_dir) / "out.json"
        command = (
            str(binary),
            *("-i", str(problem.resolve()), "-o", str(out), "-s", str(steps)),
            *("-t", str(plan_ms), "-c", "3", "-l", str(Path(out_dir) / "kit.log")),
        )
        started = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        wall_s = time.perf_counter() - started
        if done.returncode != 0 or not out.is_file():
            log = Path(out_dir) / "kit.log"
            tail = (log.read_text(errors="replace") if log.is_file() else done.stderr)[-1500:]
            raise StartKitError(
                f"the start kit failed on {problem} (exit {done.returncode}):\n{tail}"
            )
        finished = json.loads(out.read_text())["numTaskFinished"]
    return KitRun(int(finished), steps, source, command, round(wall_s, 3))


def build(kit: Path, cache: Path) -> tuple[Path, str]:
    """The kit's `lifelong` program, built in `cache/<source>` unless it is there already."""
    source = _source_id(kit)
    folder = cache / source
    binary = folder / "src" / "build" / "lifelong"
    if binary.is_file():
        return binary, source
    for program in ("cmake", "make", "c++"):
        if shutil.which(program) is None:
            raise StartKitError(
                f"{program} is not installed: cannot build the start kit ({BUILD_HINT})"
            )
    work = folder / "src"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    _unpack(kit, source, work)
    for step in (
        ["cmake", "-B", "build", "./", "-DPYTHON=false", "-DCMAKE_BUILD_TYPE=Release"],
        ["make", "-C", "build", f"-j{os.cpu_count() or 1}"],
    ):
        done = subprocess.run(step, cwd=work, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            tail = (done.stdout + done.stderr)[-1500:]
            raise StartKitError(
                f"building the start kit failed at {step[0]} ({BUILD_HINT}):\n{tail}"
            )
    if not binary.is_file():
        raise StartKitError(f"the start kit built no {binary}")
    return binary, source


def _source_id(kit: Path) -> str:
    """The commit of TAG in a git directory; for a plain copy of the kit, a digest of its path
    and version (it is rebuilt only when it moves)."""
    if not kit.exists():
        raise StartKitError(f"{kit} does not exist")
    if _is_git(kit):
        done = _git(kit, "rev-parse", "--verify", "--quiet", f"{TAG}^{{commit}}")
        if done.returncode != 0:
            raise StartKitError(f"{kit} has no tag {TAG}: fetch MAPF-Competition/Start-Kit")
        return done.stdout.strip()
    version = kit / "version.txt"
    if not version.is_file() or version.read_text().strip() != VERSION:
        raise StartKitError(
            f"{kit} is neither a git directory of the start kit nor a copy of version {VERSION}"
        )
    return "plain-" + hashlib.sha256(str(kit.resolve()).encode()).hexdigest()[:16]


def _unpack(kit: Path, source: str, work: Path) -> None:
    if not _is_git(kit):
        shutil.copytree(kit, work, dirs_exist_ok=True)
        return
    archive = subprocess.run(["git", "-C", str(kit), "archive", source], capture_output=True)
    if archive.returncode != 0:
        raise StartKitError(f"git archive {source} failed: {archive.stderr.decode()[-500:]}")
    subprocess.run(["tar", "-x", "-C", str(work)], input=archive.stdout, check=True)


def _is_git(kit: Path) -> bool:
    """A checkout (`.git` in it) or a bare git directory, as `fetch` leaves it; not a plain
    folder that merely lies inside some other repository."""
    bare = (kit / "HEAD").is_file() and (kit / "objects").is_dir()
    return (bare or (kit / ".git").exists()) and shutil.which("git") is not None


def _git(kit: Path, *arguments: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["git", "-C", str(kit), *arguments], capture_output=True, text=True)
