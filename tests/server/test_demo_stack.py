"""The whole stack on loopback: a real `loadmaster serve`, real agent processes, S1 at 50x."""

from __future__ import annotations

from pathlib import Path

import pytest

from server.demo import as_result, follow, live_stack, post_orders
from warehousim import table

REPO = Path(__file__).resolve().parents[2]

pytestmark = [
    pytest.mark.skipif(
        not (REPO / "server" / "command.py").exists(),
        reason="server/command.py (loadmaster serve) does not exist yet",
    ),
    pytest.mark.timeout(120),
]


def test_live_s1_at_50x_delivers_every_pallet_in_order_without_wall_contacts() -> None:
    with live_stack("s1", speed=50) as stack:
        status = follow(stack, post_orders(stack.service, stack.order_paths))
        agent_logs = {
            name: stack.children.log_path(name).read_text()
            for name in ("agv-1", "agv-2", "agv-3", "agv-4")
        }
    assert not status["deadlock"]
    assert status["pallets_delivered"] == status["pallets_ordered"] == 12
    assert status["collisions"] == 0
    assert table.status_of(as_result(status)) == "ok"
    for name, text in agent_logs.items():
        assert "welcomed" in text, f"{name} never got a WELCOME:\n{text}"
        assert "wall contact" not in text, f"{name} touched a wall:\n{text}"
