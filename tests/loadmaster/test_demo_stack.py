"""The whole stack on loopback: a real `loadmaster serve`, real agent processes, S1 at 25x.

One live run (about half a minute) is shared by the tests below. 25x keeps the run faithful
on a busy two-core machine (bench/live_vs_sim.py measures how far the speed-up can go).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from loadmaster.demo import as_result, follow, live_stack, post_orders
from runrecord.result import status_of

REPO = Path(__file__).resolve().parents[2]
SPEED = 25.0
VEHICLES = ("agv-1", "agv-2", "agv-3", "agv-4")

pytestmark = pytest.mark.timeout(150)


@pytest.fixture(scope="module")
def live_s1() -> tuple[dict[str, Any], dict[str, str]]:
    """The final /status of a live S1 run and each agent's log."""
    with live_stack("s1", speed=SPEED) as stack:
        status = follow(stack, post_orders(stack.service, stack.order_paths))
        logs = {name: stack.children.log_path(name).read_text() for name in VEHICLES}
    return status, logs


def test_live_s1_delivers_every_pallet_in_order_without_deadlock(
    live_s1: tuple[dict[str, Any], dict[str, str]],
) -> None:
    status, logs = live_s1
    assert not status["deadlock"]
    assert status["pallets_delivered"] == status["pallets_ordered"] == 12
    assert status["order_violations"] == 0
    for name, text in logs.items():
        assert "welcomed" in text, f"{name} never got a WELCOME:\n{text}"


def test_live_s1_agents_report_no_wall_contact(
    live_s1: tuple[dict[str, Any], dict[str, str]],
) -> None:
    status, logs = live_s1
    touching = {name: text for name, text in logs.items() if "wall contact" in text}
    assert not touching, "\n".join(f"{n}:\n{t}" for n, t in touching.items())
    assert status["collisions"] == 0
    assert status_of(as_result(status)) == "ok"
