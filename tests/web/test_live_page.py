"""The page in a real browser against `loadmaster serve` with one real agent (pymunk AGV)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import httpx
import pytest

pytestmark = pytest.mark.browser

ORDER = Path(__file__).resolve().parents[2] / "orders" / "s1" / "T1.xml"


def test_uploaded_order_appears_in_the_orders_panel_and_the_vehicle_drives(
    live_url: str, open_page: Callable[..., Any]
) -> None:
    watch = open_page(live_url)
    page = watch.page
    page.wait_for_selector("#vehicles li[data-vehicle='agv-1']")
    assert page.locator("#mode").inner_text() == "live"
    assert not page.locator("#replay").is_visible()
    page.wait_for_function("() => window.loadmaster.polygons.length > 0")  # walls drawn
    page.set_input_files("#upload", str(ORDER))
    page.wait_for_selector("#message:not(.error)")
    assert "accepted" in page.locator("#message").inner_text()
    page.wait_for_selector("[data-order='S1-T1']", timeout=10_000)
    assert "Truck-1" in page.locator("[data-order='S1-T1']").inner_text()
    start = page.evaluate(
        "() => { const v = window.loadmaster.vehicles.get('agv-1'); return [v.x, v.y]; }"
    )
    page.wait_for_function(
        "(s) => { const v = window.loadmaster.vehicles.get('agv-1');"
        " return Math.hypot(v.x - s[0], v.y - s[1]) > 0.3; }",
        arg=start,
        timeout=20_000,
    )
    page.wait_for_timeout(500)
    watch.screenshot("live-desktop")
    assert watch.errors == []


def test_bad_order_file_shows_the_servers_problem_message(
    live_url: str, open_page: Callable[..., Any], tmp_path: Path
) -> None:
    bad = tmp_path / "bad-order.json"
    bad.write_text('{"stops": []}', encoding="utf-8")
    watch = open_page(live_url)
    page = watch.page
    page.wait_for_function("() => window.loadmaster.lanes.size > 0")
    page.set_input_files("#upload", str(bad))
    page.wait_for_selector("#message.error")
    text = page.locator("#message").inner_text()
    assert text.startswith("bad-order.json:")
    assert "truck" in text  # the server's detail names the missing field
    watch.screenshot("live-bad-order")
    unexpected = [e for e in watch.errors if "status of 400" not in e]
    assert unexpected == []


def test_order_file_dropped_on_the_page_is_posted_as_xml(
    live_url: str, open_page: Callable[..., Any]
) -> None:
    second = ORDER.with_name("T2.xml")
    watch = open_page(live_url)
    page = watch.page
    page.wait_for_function("() => window.loadmaster.lanes.size > 0")
    page.evaluate(
        """([name, text]) => {
      const data = new DataTransfer();
      data.items.add(new File([text], name, { type: "" }));
      for (const type of ["dragenter", "dragover", "drop"]) {
        window.dispatchEvent(new DragEvent(type, { dataTransfer: data, bubbles: true }));
      }
    }""",
        [second.name, second.read_text(encoding="utf-8")],
    )
    page.wait_for_selector("[data-order='S1-T2']", timeout=10_000)
    assert page.locator("#drop-hint").is_hidden()
    assert watch.errors == []


def test_list_shows_each_phase_the_server_folds_as_the_vehicle_works(
    live_url: str, open_page: Callable[..., Any], shown_as_told: Callable[..., Any]
) -> None:
    watch = open_page(live_url)
    page = watch.page
    page.wait_for_selector("#vehicles li[data-vehicle='agv-1']")
    posted = httpx.post(
        f"{live_url}/orders",
        content=ORDER.read_bytes(),
        headers={"content-type": "application/xml"},
        timeout=5,
    )
    assert posted.status_code in (201, 409)  # 409: an earlier test posted it, agv-1 is at it
    phases: set[str] = set()
    deadline = time.monotonic() + 90
    while len(phases) < 3:  # the page follows the stream's views, never /vehicles
        assert time.monotonic() < deadline, f"only {sorted(phases)} seen"
        phases.add(shown_as_told(page, live_url, 15)["agv-1"][0])
        page.wait_for_timeout(200)
    assert phases <= {"parked", "to_pickup", "loading", "to_drop", "unloading", "homing"}
    assert watch.errors == []
