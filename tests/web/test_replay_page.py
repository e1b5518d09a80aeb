"""The page in a real browser against a real `loadmaster replay` server."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import httpx
import pytest

pytestmark = pytest.mark.browser

POSITIONS = "() => [...window.loadmaster.vehicles.values()].map(v => [v.id, v.x, v.y])"
PAINTED = """() => {
  const c = document.getElementById('map');
  const data = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let painted = 0;
  for (let i = 3; i < data.length; i += 4 * 7) if (data[i] > 0) painted++;
  return painted / (data.length / (4 * 7));
}"""


def control(url: str, **body: Any) -> dict[str, Any]:
    response = httpx.post(f"{url}/replay", json=body, timeout=5)
    response.raise_for_status()
    result: dict[str, Any] = response.json()
    return result


def first_hold(url: str) -> float:
    """The time of the first Hold notice in the log the server replays."""
    log = Path(httpx.get(f"{url}/replay", timeout=5).json()["log"])
    for line in log.read_text(encoding="utf-8").splitlines():
        record = json.loads(line)
        if record.get("output") == "Hold":
            return float(record["t"])
    raise AssertionError("the log has no Hold")


def test_replay_page_draws_map_and_lists_vehicles_without_console_errors(
    replay_url: str, open_page: Callable[..., Any]
) -> None:
    control(replay_url, t=0, playing=True, speed=2)
    watch = open_page(replay_url)
    page = watch.page
    page.wait_for_selector("#vehicles li[data-vehicle='agv-4']")
    page.wait_for_function("() => window.loadmaster.lanes.size > 0")
    assert page.evaluate(PAINTED) > 0.02  # lanes, stations and vehicles on the canvas
    assert page.locator("#mode").inner_text() == "replay"
    assert page.locator("#replay").is_visible()
    assert not page.locator("#upload-label").is_visible()  # a replay takes no orders
    page.wait_for_selector("[data-order='T1']")
    page.wait_for_timeout(1500)
    watch.screenshot("replay-desktop")
    assert watch.errors == []


def test_vehicles_move_between_two_moments(replay_url: str, open_page: Callable[..., Any]) -> None:
    control(replay_url, t=0, playing=True, speed=4)
    page = open_page(replay_url).page
    page.wait_for_function("() => window.loadmaster.vehicles.size === 4")
    before = page.evaluate(POSITIONS)
    page.wait_for_function(
        f"(before) => JSON.stringify(({POSITIONS})()) !== JSON.stringify(before)",
        arg=before,
        timeout=10_000,
    )
    after = dict((v, (x, y)) for v, x, y in page.evaluate(POSITIONS))
    moved = [v for v, x, y in before if (x, y) != after[v]]
    assert moved


def test_pause_freezes_the_replay_and_play_resumes_it(
    replay_url: str, open_page: Callable[..., Any]
) -> None:
    control(replay_url, t=5, playing=True, speed=2)
    watch = open_page(replay_url)
    page = watch.page
    page.wait_for_function("() => document.getElementById('play').textContent === 'Pause'")
    page.click("#play")
    page.wait_for_function("() => document.getElementById('play').textContent === 'Play'")
    paused_at = control(replay_url)["t"]
    page.wait_for_timeout(600)
    assert control(replay_url)["t"] == paused_at
    frozen = page.evaluate(POSITIONS)
    page.wait_for_timeout(600)
    assert page.evaluate(POSITIONS) == frozen
    page.click("#play")
    page.wait_for_function("() => document.getElementById('play').textContent === 'Pause'")
    page.wait_for_function(
        "(t) => window.loadmaster.clock && window.loadmaster.clock.t > t", arg=paused_at
    )
    assert watch.errors == []


def test_time_slider_seeks_to_a_hold_and_the_list_shows_its_reason(
    replay_url: str, open_page: Callable[..., Any]
) -> None:
    control(replay_url, t=0, playing=False)
    page = open_page(replay_url).page
    page.wait_for_function("() => window.loadmaster.vehicles.size === 4")
    held_at = first_hold(replay_url)
    slider = page.locator("#slider")
    slider.evaluate(
        "(el, t) => { el.value = String(t); el.dispatchEvent(new Event('change')); }", held_at
    )
    page.wait_for_selector("#vehicles .reason", timeout=10_000)
    assert "held:" in page.locator("#vehicles .reason").first.inner_text()
    assert abs(control(replay_url)["t"] - held_at) < 0.2


def test_zoom_buttons_and_drag_change_the_view(
    replay_url: str, open_page: Callable[..., Any]
) -> None:
    page = open_page(replay_url).page
    page.wait_for_function("() => window.loadmaster.view.fitted")
    scale = page.evaluate("() => window.loadmaster.view.scale")
    page.click("#zoom-in")
    assert page.evaluate("() => window.loadmaster.view.scale") > scale
    ox = page.evaluate("() => window.loadmaster.view.ox")
    box = page.locator("#map").bounding_box()
    assert box is not None
    page.mouse.move(box["x"] + 200, box["y"] + 200)
    page.mouse.down()
    page.mouse.move(box["x"] + 320, box["y"] + 240, steps=4)
    page.mouse.up()
    assert page.evaluate("() => window.loadmaster.view.ox") == pytest.approx(ox + 120, abs=2)
    page.click("#zoom-fit")
    assert page.evaluate("() => window.loadmaster.view.scale") == pytest.approx(scale)


def test_phone_layout_puts_the_panels_below_the_map(
    replay_url: str, open_page: Callable[..., Any]
) -> None:
    control(replay_url, t=30, playing=True, speed=1)
    watch = open_page(replay_url, width=390, height=844)
    page = watch.page
    page.wait_for_selector("#vehicles li[data-vehicle='agv-1']")
    canvas = page.locator("#map").bounding_box()
    panels = page.locator(".panels").bounding_box()
    assert canvas is not None and panels is not None
    assert panels["y"] >= canvas["y"] + canvas["height"] - 1
    assert canvas["width"] <= 390 and panels["width"] <= 390
    page.wait_for_timeout(800)
    watch.screenshot("replay-phone")
    assert watch.errors == []


def test_fifty_vehicles_at_ten_hertz_are_drawn_once_per_frame_at_their_newest_pose(
    replay_url: str, open_page: Callable[..., Any]
) -> None:
    control(replay_url, t=0, playing=False)
    watch = open_page(replay_url)
    page = watch.page
    page.wait_for_function("() => window.loadmaster.lanes.size > 0")
    result = page.evaluate(
        """async () => {
      const app = window.loadmaster;
      let frames = 0;
      let counting = true;
      const tick = () => { frames++; if (counting) requestAnimationFrame(tick); };
      requestAnimationFrame(tick);
      const draws0 = app.draws;
      let maxPending = 0;
      for (let step = 0; step < 20; step++) {
        const poses = {};
        for (let i = 0; i < 50; i++) poses[`bulk-${i}`] = [i * 0.5, step * 0.1, 0];
        app.receive({ t: step / 10, poses });
        maxPending = Math.max(maxPending, app.pending.size);
        await new Promise((done) => setTimeout(done, 100));
      }
      await new Promise((done) => setTimeout(done, 1200));
      counting = false;
      const last = app.vehicles.get('bulk-49');
      return { frames, draws: app.draws - draws0, maxPending, x: last.x, y: last.y };
    }"""
    )
    assert result["maxPending"] <= 50  # one pending pose per vehicle, never a backlog
    assert result["draws"] <= result["frames"] + 1
    assert result["x"] == pytest.approx(24.5) and result["y"] == pytest.approx(1.9)
    assert watch.errors == []


def test_list_follows_the_replayed_views_to_a_hold_and_a_wait_to_drop(
    replay_url: str, open_page: Callable[..., Any], shown_as_told: Callable[..., Any]
) -> None:
    # the log (tests/conftest.py): agv-2 is held from 9.8 s to 26.2 s, agv-3 waits to drop
    # from 21.0 s to 67.6 s; the page starts at 5 s and gets there by the stream alone
    control(replay_url, t=5, playing=False)
    watch = open_page(replay_url)
    page = watch.page
    page.wait_for_function("() => window.loadmaster.vehicles.size === 4")
    before = shown_as_told(page, replay_url)
    assert before["agv-2"][1] == "no" and before["agv-3"][0] == "to_pickup"
    control(replay_url, playing=True, speed=3)  # no seek: no snapshot after this
    deadline = time.monotonic() + 20
    while control(replay_url)["t"] < 23.0:
        assert time.monotonic() < deadline, "the replay clock did not get to 23 s"
        page.wait_for_timeout(50)
    paused = control(replay_url, playing=False)["t"]
    assert paused < 26.0, "paused too late to see the hold"
    after = shown_as_told(page, replay_url)
    assert after["agv-2"][:2] == ["to_pickup", "yes"]
    assert after["agv-3"][0] == "waiting_to_drop"
    assert page.locator("#vehicles li[data-vehicle='agv-2'] .reason").is_visible()
    assert watch.errors == []
