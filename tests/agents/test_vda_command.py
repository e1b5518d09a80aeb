"""`loadmaster agent --protocol vda5050`: bad options are one line on stderr and exit 2."""

from __future__ import annotations

import pytest

from loadmaster.cli import main

BASE = ["agent", "--protocol", "vda5050", "--id", "agv-1"]


@pytest.mark.parametrize(
    ("extra", "said"),
    [
        (["--dock", "Dock-1"], "--mqtt"),
        (["--dock", "Dock-1", "--mqtt", "nohost"], "--mqtt"),
        (["--dock", "Dock-9", "--mqtt", "127.0.0.1:1"], "--dock"),
        (["--dock", "Dock-1", "--mqtt", "127.0.0.1:1", "--speed", "0"], "--speed"),
        (["--dock", "Dock-1", "--mqtt", "127.0.0.1:1", "--state", "s.json"], "--state"),
    ],
)
def test_a_bad_vda5050_agent_option_exits_2_naming_it(
    extra: list[str], said: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*BASE, *extra]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"loadmaster agent: {said}")
