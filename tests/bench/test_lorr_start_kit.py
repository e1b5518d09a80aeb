"""`--start-kit DIR`: the kit found in a git directory or a plain copy, built once in a cache
with cmake, run on the problem, its count read from its output. The kit here is a stand-in
with the real kit's command line (a few lines of C++ that finish one task per two steps and
echo what they were given), built and run for real; the real kit is a benchmark, not a test."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from bench.lorr.start_kit import TAG, StartKitError, build, run_start_kit
from tests.bench.test_lorr import write_problem

pytestmark = pytest.mark.skipif(
    any(shutil.which(p) is None for p in ("cmake", "make", "c++", "git")),
    reason="cmake, make, a C++ compiler and git are needed to build a start kit",
)

LIFELONG = r"""
#include <cstdlib>
#include <fstream>
#include <string>
int main(int argc, char** argv) {
    std::string in, out; int steps = 0, limit = 0;
    for (int i = 1; i + 1 < argc; i += 2) {
        std::string key = argv[i], value = argv[i + 1];
        if (key == "-i") in = value;
        if (key == "-o") out = value;
        if (key == "-s") steps = std::atoi(value.c_str());
        if (key == "-t") limit = std::atoi(value.c_str());
    }
    if (in.empty() || !std::ifstream(in)) return 3;
    std::ofstream(out) << "{\"numTaskFinished\": " << steps / 2 << ", \"limit\": " << limit << "}";
    return 0;
}
"""
CMAKE = """cmake_minimum_required(VERSION 3.16)
project(lifelong CXX)
add_executable(lifelong main.cpp)
"""


def _kit_files(folder: Path) -> Path:
    folder.mkdir(parents=True)
    (folder / "main.cpp").write_text(LIFELONG)
    (folder / "CMakeLists.txt").write_text(CMAKE)
    (folder / "version.txt").write_text("2.1.2\n")
    return folder


def _git(folder: Path, *arguments: str) -> None:
    subprocess.run(
        ["git", "-C", str(folder), "-c", "user.name=t", "-c", "user.email=t@t", *arguments],
        check=True,
        capture_output=True,
    )


@pytest.fixture
def kit_repo(tmp_path: Path) -> Path:
    """A checkout with the tag, and a later commit on top whose kit would not build."""
    folder = _kit_files(tmp_path / "Start-Kit")
    _git(folder, "init", "-q")
    _git(folder, "add", ".")
    _git(folder, "commit", "-qm", "kit")
    _git(folder, "tag", TAG)
    (folder / "main.cpp").write_text("this is not C++")
    _git(folder, "commit", "-qam", "newer kit")
    return folder


def test_the_tagged_kit_is_built_once_in_the_cache_and_run_on_the_problem(kit_repo, tmp_path):
    problem = write_problem(tmp_path, ["0", "6"])
    cache = tmp_path / "cache"
    run = run_start_kit(kit_repo, problem, 30, cache)
    assert (run.tasks_finished, run.tasks_per_step) == (15, 0.5)
    assert run.command[1:3] == ("-i", str(problem.resolve()))
    assert run.command[7:9] == ("-t", "100")
    binary, source = build(kit_repo, cache)
    assert binary.is_relative_to(cache / source) and len(source) == 40  # the tag's commit
    built_at = binary.stat().st_mtime_ns
    run_start_kit(kit_repo, problem, 10, cache)
    assert binary.stat().st_mtime_ns == built_at  # not built again


def test_a_bare_git_directory_as_fetch_leaves_it_works_too(kit_repo, tmp_path):
    bare = tmp_path / "bare.git"
    subprocess.run(["git", "clone", "-q", "--bare", str(kit_repo), str(bare)], check=True)
    run = run_start_kit(bare, write_problem(tmp_path, ["0"]), 8, tmp_path / "cache")
    assert run.tasks_finished == 4


def test_a_plain_copy_of_the_kit_is_built_from_where_it_lies(tmp_path):
    plain = _kit_files(tmp_path / "copy")
    run = run_start_kit(plain, write_problem(tmp_path, ["0"]), 6, tmp_path / "cache")
    assert run.tasks_finished == 3 and run.source.startswith("plain-")


def test_a_repository_without_the_tag_or_a_copy_of_another_version_is_refused(tmp_path):
    other = _kit_files(tmp_path / "other")
    _git(other, "init", "-q")
    _git(other, "add", ".")
    _git(other, "commit", "-qm", "kit")
    with pytest.raises(StartKitError, match="no tag v2.1.2"):
        build(other, tmp_path / "cache")
    old = _kit_files(tmp_path / "old")
    (old / "version.txt").write_text("1.1.5\n")
    with pytest.raises(StartKitError, match="version 2.1.2"):
        build(old, tmp_path / "cache")


def test_a_kit_that_does_not_build_says_where_and_how_to_get_the_tools(tmp_path):
    broken = _kit_files(tmp_path / "broken")
    (broken / "main.cpp").write_text("this is not C++")
    with pytest.raises(StartKitError, match="failed at make.*libboost-all-dev"):
        build(broken, tmp_path / "cache")


def test_the_command_prints_both_throughputs_and_their_ratio(kit_repo, tmp_path, capsys):
    from bench.lorr.__main__ import main

    problem = write_problem(tmp_path, ["0", "6", "28", "34"])
    home = tmp_path / "home"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("XDG_CACHE_HOME", str(home))
        assert (
            main(
                [
                    str(problem),
                    "--steps",
                    "30",
                    "--planner",
                    "munkres",
                    "--start-kit",
                    str(kit_repo),
                ]
            )
            == 0
        )
    result = json.loads(capsys.readouterr().out)
    assert result["start_kit_tasks_per_step"] == 0.5
    assert result["ratio"] == round(result["tasks_per_step"] / 0.5, 3)
    assert result["start_kit"]["tag"] == TAG and result["start_kit"]["tasks_finished"] == 15
    assert result["start_kit"]["plan_time_limit_ms"] == 100
    assert (home / "loadmaster" / "lorr-start-kit").is_dir()


def test_the_kit_can_be_given_more_planning_time(kit_repo, tmp_path):
    run = run_start_kit(kit_repo, write_problem(tmp_path, ["0"]), 4, tmp_path / "cache", 1000)
    assert run.command[7:9] == ("-t", "1000")
