"""The VDA 5050 codec: what it reads, what it writes, and how it refuses."""

from __future__ import annotations

import json
from datetime import UTC, datetime

import pytest

from protocol.vda5050 import (
    MAX_PAYLOAD,
    AgvId,
    Connection,
    DecodeError,
    InstantActions,
    Order,
    State,
    Topic,
    decode,
    encode,
    parse_topic,
    stamped,
    subscriptions,
)
from protocol.vda5050.codec import MODELS

HEADER = {
    "headerId": 1,
    "timestamp": "2026-12-15T08:00:00.000Z",
    "version": "2.0.0",
    "manufacturer": "acme",
    "serialNumber": "001",
}


def test_state_is_read_with_python_names(make_state):
    state = decode("state", make_state(7, "o-1", ("n1", 4), [("n2", 6)]))
    assert isinstance(state, State)
    assert (state.header_id, state.order_id, state.last_node_id) == (7, "o-1", "n1")
    assert state.node_states[0].sequence_id == 6


def test_state_with_fields_we_do_not_know_is_still_read(make_state):
    state = decode("state", make_state(1, maps=[{"mapId": "hall"}], zoneSetId="z"))
    assert isinstance(state, State) and state.zone_set_id == "z"


def test_connection_is_read():
    message = decode("connection", json.dumps({**HEADER, "connectionState": "ONLINE"}).encode())
    assert isinstance(message, Connection) and message.connection_state == "ONLINE"


@pytest.mark.parametrize("subtopic", sorted(MODELS))
@pytest.mark.parametrize(
    ("payload", "reason"),
    [
        (b"{", "not JSON"),
        (b"\xff\xfe", "not JSON"),
        (b"[]", "message: Input should be an object"),
        (b'"state"', "message: Input should be an object"),
        (b"{}", "Field required"),
        (json.dumps({**HEADER, "headerId": "1"}).encode(), "headerId: Input should be a valid"),
        (json.dumps({**HEADER, "headerId": True}).encode(), "headerId: Input should be a valid"),
    ],
)
def test_malformed_payload_on_every_topic_is_a_decode_error_with_a_reason(
    subtopic, payload, reason
):
    with pytest.raises(DecodeError) as caught:
        decode(subtopic, payload)
    assert caught.value.where == subtopic
    assert reason in caught.value.reason
    assert "\n" not in str(caught.value)


def test_wrong_field_deep_in_a_state_is_named_by_its_path(make_state):
    payload = json.loads(make_state(1, waiting=[("n1", 2)]))
    payload["nodeStates"][0]["sequenceId"] = "two"
    with pytest.raises(DecodeError, match=r"nodeStates\.0\.sequenceId: Input should be a valid"):
        decode("state", json.dumps(payload).encode())


def test_unknown_enum_value_is_refused_with_the_allowed_ones():
    payload = json.dumps({**HEADER, "connectionState": "UP"}).encode()
    with pytest.raises(DecodeError, match="connectionState: Input should be 'ONLINE'"):
        decode("connection", payload)


def test_many_problems_are_summarised():
    with pytest.raises(DecodeError, match=r"and \d+ more"):
        decode("state", b"{}")


def test_a_version_1_message_is_refused():
    payload = json.dumps({**HEADER, "version": "1.1.0", "connectionState": "ONLINE"}).encode()
    with pytest.raises(DecodeError, match="version '1.1.0' is not 2.x"):
        decode("connection", payload)


def test_oversized_payload_is_refused_before_parsing():
    with pytest.raises(DecodeError, match="exceeds"):
        decode("state", b" " * (MAX_PAYLOAD + 1))


def test_unknown_subtopic_is_refused():
    with pytest.raises(DecodeError, match="unknown subtopic"):
        decode("telemetry", b"{}")


def test_encode_writes_camel_case_and_leaves_unset_fields_out():
    message = InstantActions(manufacturer="acme", serial_number="001", actions=())
    data = json.loads(encode(message))
    assert data == {
        "headerId": 0,
        "timestamp": "",
        "version": "2.0.0",
        "manufacturer": "acme",
        "serialNumber": "001",
        "actions": [],
    }


def test_stamped_sets_header_id_and_utc_timestamp():
    message = InstantActions(manufacturer="acme", serial_number="001", actions=())
    when = datetime(2026, 12, 15, 8, 30, 1, 250000, tzinfo=UTC)
    out = stamped(message, 5, when)
    assert (out.header_id, out.timestamp) == (5, "2026-12-15T08:30:01.250Z")
    assert message.header_id == 0


def test_an_order_survives_encode_and_decode(book):
    from server.core.commands import Proceed

    order = book.grant(Proceed("agv1", "depart", "Dock-1", "L0", "n1"), ("n1", "Dock-1"))
    again = decode("order", encode(order))
    assert isinstance(again, Order) and again == order


def test_topics_name_interface_version_vehicle_and_subtopic():
    topic = Topic("uagv", AgvId("acme", "001"), "order")
    assert str(topic) == "uagv/v2/acme/001/order"
    assert parse_topic("uagv/v2/acme/001/state") == Topic("uagv", AgvId("acme", "001"), "state")
    assert subscriptions() == [
        "uagv/v2/+/+/state",
        "uagv/v2/+/+/connection",
        "uagv/v2/+/+/factsheet",
        "uagv/v2/+/+/visualization",
    ]


@pytest.mark.parametrize(
    ("name", "reason"),
    [
        ("uagv/v1/acme/001/state", "not a VDA 5050 v2 topic"),
        ("uagv/v2/acme/state", "not a VDA 5050 v2 topic"),
        ("uagv/v2/acme/001/telemetry", "unknown subtopic"),
    ],
)
def test_foreign_topics_are_refused(name, reason):
    with pytest.raises(DecodeError, match=reason):
        parse_topic(name)


@pytest.mark.parametrize("part", ["", "a/b", "a+", "#"])
def test_vehicle_names_that_cannot_be_topic_levels_are_refused(part):
    with pytest.raises(ValueError, match="cannot be an MQTT topic level"):
        AgvId(part, "001")


def test_instant_actions_can_also_carry_the_name_vda_5050_lib_reads():
    message = InstantActions(manufacturer="acme", serial_number="001", actions=())
    assert "instantActions" not in json.loads(encode(message))
    data = json.loads(encode(message, instant_actions_alias=True))
    assert data["instantActions"] == data["actions"] == []


def test_a_boolean_is_not_a_number():
    position = {"x": True, "y": 0, "theta": 0, "mapId": "hall", "positionInitialized": True}
    payload = json.dumps({**HEADER, "agvPosition": position}).encode()
    with pytest.raises(DecodeError, match="agvPosition.x: Input should be a valid number"):
        decode("visualization", payload)
