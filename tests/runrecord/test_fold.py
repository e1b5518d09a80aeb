"""The one fold of a run's records into vehicle timelines, in the core's phase names."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runrecord.fold import Timeline, fold
from runrecord.reader import parse_run_log
from runrecord.schema import Record
from runrecord.writer import RecordWriter
from server.core.supervisor import Phase
from warehouse.errors import InputError

MISSION = "T1/s1/A/1"


def records(*rows: tuple[float, str, dict[str, Any]]) -> list[Record]:
    """Records as a log would hold them: (t, "event:Kind" or "output:Kind", fields)."""
    out = []
    for line, (t, kind, fields) in enumerate(rows, start=2):
        family, name = kind.split(":")
        out.append(Record(line, t, {"t": t, family: name, **fields}))
    return out


def registered(vehicle: str = "a", **fields: Any) -> tuple[float, str, dict[str, Any]]:
    return (0.0, "event:VehicleRegistered", {"vehicle": vehicle, "dock": "D", **fields})


ONE_MISSION = records(
    registered(),
    (2.0, "output:MissionAssigned", {"vehicle": "a", "mission": MISSION, "route": []}),
    (2.0, "output:Proceed", {"vehicle": "a", "via": "D", "lane": "l1", "to": "L"}),
    (5.0, "event:Arrived", {"vehicle": "a", "station": "L"}),
    (7.0, "event:Lifted", {"vehicle": "a"}),
    (7.0, "output:Hold", {"vehicle": "a", "node": "L", "reason": "busy"}),
    (8.0, "output:Hold", {"vehicle": "a", "node": "L", "reason": "still busy"}),
    (9.0, "output:Proceed", {"vehicle": "a", "via": "L", "lane": "l2", "to": "T"}),
    (12.0, "event:Arrived", {"vehicle": "a", "station": "T"}),
    (14.0, "event:Dropped", {"vehicle": "a"}),
    (14.0, "output:Delivered", {"vehicle": "a", "mission": MISSION, "order_id": "T1"}),
    (14.0, "output:Proceed", {"vehicle": "a", "via": "T", "lane": "l3", "to": "D"}),
    (18.0, "event:Arrived", {"vehicle": "a", "station": "D"}),
    (18.0, "output:Parked", {"vehicle": "a", "dock": "D"}),
)


def test_one_mission_goes_through_the_cores_phases_in_order() -> None:
    timeline = fold(ONE_MISSION, 20.0)
    shown = [(s.phase, s.held, s.start, s.end) for s in timeline.spans]
    assert shown == [
        (Phase.PARKED, False, 0.0, 2.0),
        (Phase.TO_PICKUP, False, 2.0, 5.0),
        (Phase.LOADING, False, 5.0, 7.0),
        (Phase.TO_DROP, True, 7.0, 9.0),
        (Phase.TO_DROP, False, 9.0, 12.0),
        (Phase.UNLOADING, False, 12.0, 14.0),
        (Phase.HOMING, False, 14.0, 18.0),
        (Phase.PARKED, False, 18.0, 20.0),
    ]
    assert timeline.deliveries == [14.0]
    assert timeline.granted_lanes["a"] == [(4, "l1"), (9, "l2"), (13, "l3")]


def test_a_hold_counts_from_the_first_denial_at_its_node_until_the_grant() -> None:
    timeline = Timeline()
    for record in ONE_MISSION[:7]:
        timeline.apply(record)
    vehicle = timeline.vehicles["a"]
    assert vehicle.held and vehicle.held_reason == "still busy" and vehicle.held_at == "L"
    assert timeline.time_in(None, 8.5, held=True) == pytest.approx(1.5)  # open span, to 8.5
    for record in ONE_MISSION[7:]:
        timeline.apply(record)
    assert not timeline.vehicles["a"].held
    assert dict(timeline.held_at_node) == {"L": 2.0}
    assert dict(timeline.held_on_lane) == {"l1": 2.0}  # it stood on the lane it came by


def test_idle_is_parked_and_not_held_over_the_span_asked() -> None:
    timeline = fold(ONE_MISSION, 20.0)
    assert timeline.time_in(Phase.PARKED, 14.0) == 2.0
    assert timeline.time_in(Phase.PARKED, 20.0) == 4.0
    assert timeline.time_in(None, 20.0, held=True) == 2.0


def test_a_vehicle_registered_out_on_the_floor_with_its_pallet_is_to_drop() -> None:
    position = {"OnLane": {"lane": "l2", "toward": "T"}}
    timeline = fold(records(registered(position=position, mission=MISSION, carrying=True)), 1.0)
    vehicle = timeline.vehicles["a"]
    assert (vehicle.phase, vehicle.carrying, vehicle.mission) == (Phase.TO_DROP, "A", MISSION)
    homing = fold(records(registered(position=position)), 1.0).vehicles["a"]
    assert homing.phase == Phase.HOMING


def test_sent_home_by_a_reroute_a_parked_vehicle_is_homing() -> None:
    rows = records(registered(), (1.0, "output:Rerouted", {"vehicle": "a", "route": []}))
    assert fold(rows, 2.0).vehicles["a"].phase == Phase.HOMING


def test_a_vehicle_registered_again_after_a_restart_is_one_vehicle_with_closed_spans() -> None:
    rows = records(
        registered(),
        (2.0, "output:MissionAssigned", {"vehicle": "a", "mission": MISSION, "route": []}),
        (5.0, "event:VehicleRegistered", {"vehicle": "a", "dock": "D"}),
    )
    timeline = fold(rows, 6.0)
    assert list(timeline.vehicles) == ["a"]
    assert [(s.phase, s.start, s.end) for s in timeline.spans] == [
        (Phase.PARKED, 0.0, 2.0),
        (Phase.TO_PICKUP, 2.0, 5.0),
        (Phase.PARKED, 5.0, 6.0),
    ]


def test_a_vehicle_seen_before_it_registered_is_refused_with_the_line() -> None:
    rows = records((1.0, "event:Lifted", {"vehicle": "ghost"}))
    with pytest.raises(InputError, match="before it registered") as caught:
        fold(rows, 1.0, source="run.jsonl")
    assert caught.value.where == "run.jsonl:2"


def test_a_vehicle_id_that_is_not_text_is_refused() -> None:
    with pytest.raises(InputError, match="must be a string"):
        fold(records((1.0, "event:Lifted", {"vehicle": 3})), 1.0)


# --- property: the file changes nothing ---------------------------------------------------
VEHICLES = ("a", "b", "c")
NODES = ("n1", "n2", "L", "T", "D")
_fields = {
    "output:Hold": st.fixed_dictionaries(
        {"node": st.sampled_from(NODES), "reason": st.sampled_from(["busy", "lane"])}
    ),
    "output:Proceed": st.fixed_dictionaries(
        {
            "via": st.sampled_from(NODES),
            "lane": st.sampled_from([None, "l1", "l2"]),
            "to": st.sampled_from(NODES),
        }
    ),
    "output:MissionAssigned": st.fixed_dictionaries(
        {"mission": st.sampled_from(["T1/s1/A/1", "T2/s2/B/1"]), "route": st.just(["n1"])}
    ),
    "output:Rerouted": st.fixed_dictionaries({"route": st.just(["n2"])}),
    "event:Arrived": st.fixed_dictionaries({"station": st.sampled_from(NODES)}),
    "event:Lifted": st.just({}),
    "event:Dropped": st.just({}),
    "output:Delivered": st.just({"mission": "T1/s1/A/1", "order_id": "T1"}),
    "output:Parked": st.just({"dock": "D"}),
    "event:VehicleLost": st.just({}),
    "event:VehicleBack": st.just({}),
}


@st.composite
def streams(draw: st.DrawFn) -> list[tuple[float, str, dict[str, Any]]]:
    """Registrations at t = 0, then vehicle records in any time order, with ticks and poses."""
    fleet = draw(st.lists(st.sampled_from(VEHICLES), min_size=1, max_size=3, unique=True))
    rows = [registered(vehicle) for vehicle in fleet]
    times = st.floats(0.0, 100.0, allow_nan=False).map(lambda t: round(t, 3))
    for _ in range(draw(st.integers(0, 40))):
        t = draw(times)
        kind = draw(st.sampled_from([*_fields, "event:Tick", "poses"]))
        if kind == "event:Tick":
            rows.append((t, kind, {}))
        elif kind == "poses":
            rows.append((t, "poses", {"poses": {v: [t, 1.0, 0.5] for v in fleet}}))
        else:
            vehicle = draw(st.sampled_from(fleet))
            rows.append((t, kind, {"vehicle": vehicle, **draw(_fields[kind])}))
    return rows


def in_memory(rows: list[tuple[float, str, dict[str, Any]]]) -> list[Record]:
    out = []
    for line, (t, kind, fields) in enumerate(rows, start=2):
        family, _, name = kind.partition(":")
        data = {"t": t, **fields} if family == "poses" else {"t": t, family: name, **fields}
        out.append(Record(line, t, data))
    return out


@settings(max_examples=200, deadline=None)
@given(streams())
def test_the_fold_of_a_written_then_read_stream_is_the_fold_of_the_records(
    rows: list[tuple[float, str, dict[str, Any]]],
) -> None:
    memory = in_memory(rows)
    stream = io.StringIO()
    writer = RecordWriter(stream)
    writer.header(source="test")
    for record in memory:
        writer.record(record.data)
    figures = ("distance_m", "makespan_s", "idle_pct", "waiting_pct", "pallets_delivered")
    writer.result(100.0, dict.fromkeys(figures, 0))
    log = parse_run_log(stream.getvalue().splitlines(), Path("run.jsonl"))
    end_s = max(record.t for record in memory)
    assert log.end_s == end_s
    ordered = sorted(memory, key=lambda record: record.t)  # stable: ties keep written order
    assert fold(log.records, end_s) == fold(ordered, end_s)
    timeline = fold(ordered, end_s)
    for vehicle in timeline.vehicles:
        spans = [s for s in timeline.spans if s.vehicle == vehicle]
        assert all(a.end == b.start for a, b in zip(spans, spans[1:], strict=False))
        assert sum(s.end - s.start for s in spans) == pytest.approx(end_s)


def test_a_pipelined_pallet_waits_in_its_dock_and_then_goes_to_the_truck() -> None:
    waiting = records(
        registered(),
        (2.0, "output:MissionAssigned", {"vehicle": "a", "mission": MISSION, "route": []}),
        (5.0, "event:Arrived", {"vehicle": "a", "station": "L"}),
        (7.0, "event:Lifted", {"vehicle": "a"}),
        (7.0, "output:WaitingToDrop", {"vehicle": "a", "mission": MISSION}),
        (10.0, "event:Arrived", {"vehicle": "a", "station": "D"}),
        (15.0, "output:DropReleased", {"vehicle": "a", "mission": MISSION}),
        (19.0, "event:Arrived", {"vehicle": "a", "station": "T"}),
    )
    timeline = fold(waiting, 20.0)
    assert timeline.time_in(Phase.WAITING_TO_DROP, 20.0) == 8.0
    assert timeline.time_in(Phase.TO_DROP, 20.0) == 4.0
    assert timeline.time_in(Phase.UNLOADING, 20.0) == 1.0
