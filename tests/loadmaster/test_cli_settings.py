"""`loadmaster [--preset] [--settings FILE] sim|serve`: the tree a command line resolves."""

from __future__ import annotations

import asyncio
import json
import signal
import sys
from pathlib import Path

import httpx
import pytest

from loadmaster.cli import _parser, main, settings_from_args
from server.command import credentials_from, settings_from
from server.core.settings import PAPER

REPO = Path(__file__).resolve().parents[2]


def _sim(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict[str, object]:
    assert main(argv) == 0
    result: dict[str, object] = json.loads(capsys.readouterr().out)
    return result


def test_sim_runs_the_paper_preset_before_or_after_the_subcommand(capsys) -> None:
    after = _sim(["sim", "--preset", "paper", "--scenario", "s1", "--json"], capsys)
    before = _sim(["--preset", "paper", "sim", "--scenario", "s1", "--json"], capsys)
    for result in (after, before):
        assert result["settings"] == PAPER.recorded() and result["lanes"] == "two-way"
    assert after["makespan_s"] == before["makespan_s"]


def test_a_settings_file_over_the_preset_and_flags_over_the_file(tmp_path, capsys) -> None:
    path = tmp_path / "site.toml"
    path.write_text('preset = "paper"\n[supervisor]\nseed = 4\npolicy = "bankers"\n')
    result = _sim(
        ["--settings", str(path), "sim", "--scenario", "s1", "--json", "--seed", "2"], capsys
    )
    assert result["seed"] == 2 and result["policy"] == "bankers" and result["lanes"] == "two-way"
    settings = result["settings"]
    assert isinstance(settings, dict) and settings["preset"] == "paper"


def test_pipeline_depth_flag_sets_the_supervisor_and_refuses_a_negative(capsys) -> None:
    strict = _sim(["sim", "--scenario", "s2", "--pipeline-depth", "0", "--json"], capsys)
    default = _sim(["sim", "--scenario", "s2", "--json"], capsys)
    assert strict["settings"]["supervisor"]["pipeline_depth"] == 0  # type: ignore[index]
    assert default["settings"]["supervisor"]["pipeline_depth"] == 2  # type: ignore[index]
    assert default["makespan_s"] < strict["makespan_s"]  # type: ignore[operator]
    with pytest.raises(SystemExit) as refused:
        main(["sim", "--scenario", "s2", "--pipeline-depth", "-1"])
    assert refused.value.code == 2
    assert "--pipeline-depth: need a whole number >= 0" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[timing]\nlift = 3", "site.toml: timing.lift: unknown key"),
        ('[layout]\nlanes = "both"', "site.toml: layout.lanes: expected one of"),
    ],
)
def test_a_bad_settings_file_exits_2_naming_the_key(tmp_path, capsys, text, message) -> None:
    path = tmp_path / "site.toml"
    path.write_text(text)
    assert main(["sim", "--settings", str(path), "--scenario", "s1"]) == 2
    assert message in capsys.readouterr().err


def test_a_missing_settings_file_or_unknown_preset_exits_2(tmp_path, capsys) -> None:
    assert main(["sim", "--settings", str(tmp_path / "none.toml"), "--scenario", "s1"]) == 2
    assert "none.toml: cannot read it" in capsys.readouterr().err
    assert main(["serve", "--preset", "fast"]) == 2
    assert "--preset: unknown preset 'fast'" in capsys.readouterr().err


def test_serve_derives_the_service_settings_from_the_tree_and_its_flags() -> None:
    args = _parser().parse_args(["serve", "--preset", "paper", "--speed", "5"])
    args.tree = settings_from_args(args)
    settings = settings_from(args, credentials_from(args))
    assert settings.supervisor == PAPER.supervisor and settings.live.speed == 5.0
    assert args.tree.layout.lanes == PAPER.layout.lanes


async def test_serve_with_the_paper_preset_records_its_tree_in_the_run_log(tmp_path) -> None:
    log = tmp_path / "run.jsonl"
    process = await asyncio.create_subprocess_exec(
        sys.executable,
        "-m",
        "loadmaster",
        "serve",
        "--preset",
        "paper",
        *("--http-port", "0", "--tcp-port", "0", "--db", str(tmp_path / "s.db")),
        *("--log", str(log)),
        cwd=REPO,
        stdout=asyncio.subprocess.PIPE,
        stderr=asyncio.subprocess.PIPE,
    )
    try:
        assert process.stdout is not None
        line = (await asyncio.wait_for(process.stdout.readline(), 60)).decode()
        assert line.startswith("loadmaster serve: http://"), line
        async with httpx.AsyncClient(base_url=line.split()[2]) as client:
            assert (await client.get("/status")).status_code == 200
    finally:
        process.send_signal(signal.SIGTERM)
        await asyncio.wait_for(process.wait(), 30)
    header = json.loads(log.read_text().splitlines()[0])
    assert header["settings"] == PAPER.recorded()
    assert header["lanes"] == "two-way" and header["config"]["planner"] == "munkres_sa"
