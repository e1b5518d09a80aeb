"""`loadmaster replay`'s server side: the map, the clock, the endpoints, the event stream (the
log's reader and the views' fold are the run record's: tests/runrecord)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import httpx
import pytest

from loadmaster.cli import main
from runrecord.reader import read_run_log
from server import replay as rp
from server.core.supervisor import Phase
from server.replay import clock as replay_clock
from warehouse.errors import InputError

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def log_path(run_log: Path) -> Path:
    return run_log


@pytest.fixture
def replay(log_path: Path) -> rp.Replay:
    log = read_run_log(log_path)
    warehouse, floorplan = rp.load_replay_map(log)
    return rp.Replay(log, warehouse, floorplan)


def kind_of(record: dict[str, Any]) -> str:
    return next((k for k in ("snapshot", "clock", "poses") if k in record), "notice")


def test_header_naming_a_missing_map_is_an_input_error(tmp_path: Path) -> None:
    log = tmp_path / "run.jsonl"
    log.write_text('{"header": "loadmaster-run", "map": "nowhere.mif"}\n')
    with pytest.raises(InputError, match="map nowhere.mif not found"):
        rp.load_replay_map(read_run_log(log))


def test_replay_command_with_a_bad_log_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.jsonl"
    bad.write_text("[1, 2]\n")
    assert main(["replay", str(bad), "--no-browser", "--http-port", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("loadmaster replay: ") and "bad.jsonl:1" in err and "\n" not in err


def test_clock_pauses_seeks_and_changes_speed(monkeypatch: pytest.MonkeyPatch) -> None:
    wall = [100.0]
    monkeypatch.setattr(replay_clock.time, "monotonic", lambda: wall[0])
    clock = rp.ReplayClock(end_s=50.0)
    wall[0] += 2
    assert clock.now() == pytest.approx(2.0)
    clock.set(playing=None, speed=5.0, t=None)
    wall[0] += 2
    assert clock.now() == pytest.approx(12.0)
    clock.set(playing=False, speed=None, t=None)
    wall[0] += 10
    assert clock.now() == pytest.approx(12.0)
    clock.set(playing=None, speed=None, t=40.0)
    assert clock.now() == 40.0 and clock.seeks == 1
    clock.set(playing=True, speed=None, t=None)
    wall[0] += 100
    assert clock.now() == 50.0  # stops at the end of the log


def test_endpoints_answer_like_the_live_service_and_refuse_orders(replay_url: str) -> None:
    with httpx.Client(base_url=replay_url, timeout=5) as client:
        paused = client.post("/replay", json={"playing": False, "t": 30}).json()
        assert paused["mode"] == "replay" and paused["playing"] is False and paused["t"] == 30
        status = client.get("/status").json()
        assert status["mode"] == "replay" and status["sim_s"] == 30
        assert {"distance_m", "idle_pct", "waiting_pct", "pallets_ordered"} <= status.keys()
        lanes = client.get("/map").json()
        assert {f["geometry"]["type"] for f in lanes["features"]} == {"Point", "LineString"}
        vehicles = client.get("/vehicles").json()
        assert {"id", "pose", "phase", "route", "held", "released"} <= vehicles[0].keys()
        assert [o["id"] for o in client.get("/orders").json()] == ["T1", "T2"]
        refused = client.post("/orders", content=b"<order/>")
        assert refused.status_code == 409
        assert refused.headers["content-type"] == "application/problem+json"
        page = client.get("/")
        assert page.status_code == 200 and "<canvas" in page.text
        assert client.get("/web/app.js").status_code == 200
        assert client.post("/replay", json={"speed": -1}).status_code == 422


def test_event_stream_starts_with_a_snapshot_then_sends_records_as_they_come_due(
    replay_url: str,
) -> None:
    httpx.post(f"{replay_url}/replay", json={"playing": True, "t": 0, "speed": 20}, timeout=5)
    kinds: list[str] = []
    with httpx.stream("GET", f"{replay_url}/events", timeout=10) as stream:
        for line in stream.iter_lines():
            if line.startswith("data: "):
                kinds.append(kind_of(json.loads(line.removeprefix("data: "))))
            if len(kinds) >= 40:
                break
    assert kinds[0] == "snapshot"
    assert "poses" in kinds and "clock" in kinds


def test_floorplan_of_a_mif_map_becomes_floor_and_obstacle_polygons(tmp_path: Path) -> None:
    reference = REPO / "maps" / "vmac2011.mif"
    log = tmp_path / "run.jsonl"
    log.write_text(json.dumps({"header": "loadmaster-run", "map": str(reference)}) + "\n")
    warehouse, floorplan = rp.load_replay_map(read_run_log(log))
    kinds = {f["properties"]["kind"] for f in floorplan["features"]}
    assert kinds == {"floor", "obstacles"}
    assert warehouse.docks


def test_event_stream_carries_each_changed_vehicle_view_of_the_fold(replay_url: str) -> None:
    httpx.post(f"{replay_url}/replay", json={"playing": True, "t": 0, "speed": 50}, timeout=5)
    views: list[dict[str, Any]] = []
    with httpx.stream("GET", f"{replay_url}/events", timeout=10) as stream:
        for line in stream.iter_lines():
            item = json.loads(line.removeprefix("data: ")) if line.startswith("data: ") else {}
            if "vehicle_view" in item:
                views.append(item["vehicle_view"])
            if "clock" in item and item["clock"]["t"] >= item["clock"]["end_s"]:
                break
    now = httpx.get(f"{replay_url}/vehicles", timeout=5).json()
    assert {v["phase"] for v in views} <= {str(phase) for phase in Phase}
    assert {v["id"] for v in views if v["held"]} >= {"agv-2", "agv-3"}  # as the log has it
    assert "agv-3" in {v["id"] for v in views if v["phase"] == "waiting_to_drop"}
    for vehicle in {v["id"] for v in now}:
        shown = [without_pose(v) for v in views if v["id"] == vehicle]
        assert all(a != b for a, b in zip(shown, shown[1:], strict=False)), "a view was resent"
        assert shown[-1] == without_pose(next(v for v in now if v["id"] == vehicle))


def without_pose(view: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in view.items() if k != "pose"}
