"""The state tracker: one vehicle's VDA 5050 messages in, the core's events out, in order."""

from __future__ import annotations

import json

import pytest

from protocol.vda5050.codec import MODELS
from server.core import commands as cmd
from server.core.events import (
    Arrived,
    Cleared,
    InFront,
    Lifted,
    VehicleBack,
    VehicleLost,
)
from server.vda5050 import Fault, StateTracker, Unreadable

ROUTE = ("n1", "n2", "Loading-A", "n2", "n1", "Dock-1")
DEPART = cmd.Proceed("agv1", "depart", "Dock-1", "L0", "n1")
CROSS_N1 = cmd.Proceed("agv1", "cross", "n1", "L1", "n2")
CROSS_N2 = cmd.Proceed("agv1", "cross", "n2", "L2", "Loading-A")
ENTER = cmd.Proceed("agv1", "enter", "Loading-A", None, "Loading-A")
ORDER = "run1-1"


def connection(header_id: int, state: str) -> bytes:
    return json.dumps(
        {
            "headerId": header_id,
            "timestamp": "2026-12-15T08:00:00.000Z",
            "version": "2.0.0",
            "manufacturer": "acme",
            "serialNumber": "001",
            "connectionState": state,
        }
    ).encode()


@pytest.fixture
def tracker(book):
    book.grant(DEPART, ROUTE)
    return StateTracker(book)


def test_leaving_the_dock_clears_it_and_the_approach_point_asks_to_go_on(tracker, make_state):
    waiting = [("L0>n1:approach", 4), ("L0>n1:stop", 6)]
    assert tracker.receive("state", make_state(1, ORDER, ("Dock-1", 0)), 1.0) == []
    out = tracker.receive("state", make_state(2, ORDER, ("L0>n1:clear", 2), waiting), 2.0)
    assert out == [Cleared(2.0, "agv1", "Dock-1")]
    out = tracker.receive("state", make_state(3, ORDER, ("L0>n1:approach", 4), waiting[1:]), 3.0)
    assert out == [InFront(3.0, "agv1", "n1")]


def test_milestones_passed_between_two_states_come_at_once_in_order(tracker, make_state):
    out = tracker.receive("state", make_state(1, ORDER, ("L0>n1:stop", 6)), 5.0)
    assert out == [Cleared(5.0, "agv1", "Dock-1"), InFront(5.0, "agv1", "n1")]


def test_a_node_still_in_node_states_is_not_reached(tracker, make_state):
    state = make_state(1, ORDER, ("L0>n1:approach", 4), [("L0>n1:clear", 2), ("L0>n1:approach", 4)])
    assert tracker.receive("state", state, 1.0) == []


def test_duplicated_and_out_of_order_states_are_skipped(tracker, make_state):
    ahead = make_state(7, ORDER, ("L0>n1:clear", 2), [("L0>n1:approach", 4)])
    assert tracker.receive("state", ahead, 1.0) == [Cleared(1.0, "agv1", "Dock-1")]
    assert tracker.receive("state", ahead, 1.1) == []
    late = make_state(6, ORDER, ("L0>n1:approach", 4))
    assert tracker.receive("state", late, 1.2) == []
    assert tracker.skipped == 2
    assert tracker.state is not None and tracker.state.header_id == 7


def test_an_update_after_the_vehicle_stopped_at_the_old_base_end_carries_on(
    tracker, book, make_state
):
    horizon = [("n1", 8), ("L1>n2:clear", 10)]
    at_end = make_state(1, ORDER, ("L0>n1:stop", 6), horizon)
    assert tracker.receive("state", at_end, 1.0)[-1] == InFront(1.0, "agv1", "n1")
    book.grant(CROSS_N1, ROUTE[1:])
    # the vehicle had not read the update yet, and says so again: nothing new
    assert tracker.receive("state", make_state(2, ORDER, ("L0>n1:stop", 6), horizon), 2.0) == []
    moving = make_state(3, ORDER, ("n1", 8), [("L1>n2:clear", 10)], orderUpdateId=1)
    assert tracker.receive("state", moving, 3.0) == []
    past = make_state(4, ORDER, ("L1>n2:approach", 12), [("L1>n2:stop", 14)], orderUpdateId=1)
    assert tracker.receive("state", past, 4.0) == [
        Cleared(4.0, "agv1", "n1"),
        InFront(4.0, "agv1", "n2"),
    ]


def test_an_update_while_driving_to_the_old_base_end_is_driven_through(tracker, book, make_state):
    assert tracker.receive("state", make_state(1, ORDER, ("L0>n1:approach", 4)), 1.0) == [
        Cleared(1.0, "agv1", "Dock-1"),
        InFront(1.0, "agv1", "n1"),
    ]
    book.grant(CROSS_N1, ROUTE[1:])
    state = make_state(2, ORDER, ("L1>n2:clear", 10), [("L1>n2:approach", 12)], orderUpdateId=1)
    assert tracker.receive("state", state, 2.0) == [Cleared(2.0, "agv1", "n1")]


def _at_loading(book, tracker, make_state) -> None:
    book.grant(CROSS_N1, ROUTE[1:])
    book.grant(CROSS_N2, ROUTE[2:])
    book.grant(ENTER, ROUTE[2:])
    events = tracker.receive("state", make_state(1, ORDER, ("Loading-A", 24)), 1.0)
    assert events[-1] == Arrived(1.0, "agv1", "Loading-A")
    assert [type(e).__name__ for e in events].count("InFront") == 3


def test_reaching_the_station_is_arrived_and_a_finished_pick_is_lifted(tracker, book, make_state):
    _at_loading(book, tracker, make_state)
    (order,) = book.command(cmd.Lift("agv1", "Loading-A"), ROUTE[2:])
    pick = order.nodes[0].actions[0].action_id
    at = ("Loading-A", 24)
    running = make_state(2, ORDER, at, actions=[(pick, "pick", "RUNNING")])
    assert tracker.receive("state", running, 2.0) == []
    finished = make_state(3, ORDER, at, actions=[(pick, "pick", "FINISHED")])
    assert tracker.receive("state", finished, 3.0) == [Lifted(3.0, "agv1")]
    again = make_state(4, ORDER, at, actions=[(pick, "pick", "FINISHED")])
    assert tracker.receive("state", again, 4.0) == []


def test_arrival_comes_before_a_lift_reported_in_the_same_state(tracker, book, make_state):
    book.grant(CROSS_N1, ROUTE[1:])
    book.grant(CROSS_N2, ROUTE[2:])
    book.grant(ENTER, ROUTE[2:])
    (order,) = book.command(cmd.Lift("agv1", "Loading-A"), ROUTE[2:])
    pick = order.nodes[0].actions[0].action_id
    state = make_state(1, ORDER, ("Loading-A", 24), actions=[(pick, "pick", "FINISHED")])
    events = tracker.receive("state", state, 1.0)
    assert events[-2:] == [Arrived(1.0, "agv1", "Loading-A"), Lifted(1.0, "agv1")]


def test_a_failed_pick_is_a_fault_with_the_vehicles_reason(tracker, book, make_state):
    _at_loading(book, tracker, make_state)
    (order,) = book.command(cmd.Lift("agv1", "Loading-A"), ROUTE[2:])
    pick = order.nodes[0].actions[0].action_id
    payload = json.loads(make_state(2, ORDER, ("Loading-A", 24)))
    payload["actionStates"] = [
        {"actionId": pick, "actionStatus": "FAILED", "resultDescription": "no pallet there"}
    ]
    out = tracker.receive("state", json.dumps(payload).encode(), 2.0)
    assert out == [Fault(2.0, "agv1", "pick at Loading-A failed: no pallet there")]


def test_actions_we_did_not_send_are_ignored(tracker, make_state):
    state = make_state(1, ORDER, actions=[("someone-else", "pick", "FINISHED")])
    assert tracker.receive("state", state, 1.0) == []


def test_an_error_the_vehicle_reports_is_a_fault_once(tracker, make_state):
    error = {
        "errorType": "orderUpdateError",
        "errorLevel": "WARNING",
        "errorDescription": "stitching order base not extending active order base",
        "errorReferences": [{"referenceKey": "orderId", "referenceValue": ORDER}],
    }
    out = tracker.receive("state", make_state(1, ORDER, errors=[error]), 1.0)
    assert out == [
        Fault(
            1.0,
            "agv1",
            "WARNING orderUpdateError: stitching order base not extending active order base "
            f"(orderId={ORDER})",
        )
    ]
    assert tracker.receive("state", make_state(2, ORDER, errors=[error]), 2.0) == []
    assert tracker.receive("state", make_state(3, ORDER), 3.0) == []
    assert len(tracker.receive("state", make_state(4, ORDER, errors=[error]), 4.0)) == 1


def test_states_of_an_order_we_did_not_issue_carry_no_progress(tracker, make_state):
    state = make_state(1, "from-before-a-restart", ("L0>n1:stop", 6))
    assert tracker.receive("state", state, 1.0) == []


def test_connection_broken_is_lost_and_online_again_is_back(tracker):
    assert tracker.receive("connection", connection(1, "ONLINE"), 1.0) == []
    assert tracker.receive("connection", connection(2, "CONNECTIONBROKEN"), 2.0) == [
        VehicleLost(2.0, "agv1")
    ]
    assert tracker.receive("connection", connection(2, "CONNECTIONBROKEN"), 2.5) == []
    assert tracker.receive("connection", connection(3, "OFFLINE"), 2.6) == []
    assert tracker.receive("connection", connection(0, "ONLINE"), 3.0) == [VehicleBack(3.0, "agv1")]


def test_a_vehicle_that_restarted_counts_its_states_from_zero_again(tracker, make_state):
    assert tracker.receive("state", make_state(50, ORDER), 1.0) == []
    tracker.receive("connection", connection(0, "OFFLINE"), 2.0)
    tracker.receive("connection", connection(1, "ONLINE"), 3.0)
    state = make_state(1, ORDER, ("L0>n1:clear", 2))
    assert tracker.receive("state", state, 4.0) == [Cleared(4.0, "agv1", "Dock-1")]


@pytest.mark.parametrize("subtopic", ["state", "connection", "factsheet", "visualization"])
@pytest.mark.parametrize("payload", [b"", b"{", b"null", b"[1]", b'{"headerId": -1}'])
def test_malformed_json_on_every_topic_is_unreadable_and_changes_nothing(
    tracker, make_state, subtopic, payload
):
    (out,) = tracker.receive(subtopic, payload, 1.0)
    assert isinstance(out, Unreadable)
    assert (out.vehicle, out.subtopic) == ("agv1", subtopic) and out.reason
    state = make_state(1, ORDER, ("L0>n1:clear", 2))
    assert tracker.receive("state", state, 2.0) == [Cleared(2.0, "agv1", "Dock-1")]


def test_a_message_naming_another_vehicle_is_unreadable(tracker, make_state):
    payload = json.loads(make_state(1, ORDER, ("L0>n1:clear", 2)))
    payload["serialNumber"] = "002"
    (out,) = tracker.receive("state", json.dumps(payload).encode(), 1.0)
    assert isinstance(out, Unreadable) and "acme/002" in out.reason


def test_unknown_subtopics_are_unreadable(tracker):
    assert sorted(MODELS) == sorted(
        ["order", "instantActions", "state", "connection", "visualization", "factsheet"]
    )
    (out,) = tracker.receive("telemetry", b"{}", 1.0)
    assert isinstance(out, Unreadable) and out.reason == "unknown subtopic"


def test_what_has_been_reported_is_forgotten(tracker, book, make_state):
    """A vehicle that runs for weeks must not make each state cost more than the last."""
    _at_loading(book, tracker, make_state)
    assert book.milestones == {}
    (order,) = book.command(cmd.Lift("agv1", "Loading-A"), ROUTE[2:])
    pick = order.nodes[0].actions[0].action_id
    finished = make_state(2, ORDER, ("Loading-A", 24), actions=[(pick, "pick", "FINISHED")])
    assert tracker.receive("state", finished, 2.0) == [Lifted(2.0, "agv1")]
    assert book.actions == {}
