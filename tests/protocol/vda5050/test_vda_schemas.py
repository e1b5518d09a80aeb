"""Every message we send, checked against the official VDA 5050 JSON schemas."""

from __future__ import annotations

import json
from datetime import UTC, datetime

import pytest

from protocol.vda5050 import encode, stamped
from server.core import commands as cmd

WHEN = datetime(2026, 12, 15, 8, 0, tzinfo=UTC)

MISSION = [
    # a whole mission: out of the dock, to the loading station, lift, to the truck, drop, home
    (cmd.Proceed("agv1", "depart", "Dock-1", "L0", "n1"), ("n1", "n2", "Loading-A")),
    (cmd.Proceed("agv1", "cross", "n1", "L1", "n2"), ("n2", "Loading-A")),
    (cmd.Proceed("agv1", "cross", "n2", "L2", "Loading-A"), ("Loading-A",)),
    (cmd.Proceed("agv1", "enter", "Loading-A", None, "Loading-A"), ("Loading-A",)),
    (cmd.Lift("agv1", "Loading-A"), ("Loading-A",)),
    (cmd.Rerouted("agv1", ("Loading-A", "n2", "n1", "Truck-1")), ()),
    (cmd.Proceed("agv1", "depart", "Loading-A", "L2", "n2"), ("n2", "n1", "Truck-1")),
    (cmd.Proceed("agv1", "cross", "n2", "L1", "n1"), ("n1", "Truck-1")),
    (cmd.Proceed("agv1", "cross", "n1", "L3", "Truck-1"), ("Truck-1", "n1", "Dock-1")),
    (cmd.Proceed("agv1", "enter", "Truck-1", None, "Truck-1"), ("Truck-1", "n1", "Dock-1")),
    (cmd.Drop("agv1", "Truck-1"), ("Truck-1", "n1", "Dock-1")),
    (cmd.Proceed("agv1", "depart", "Truck-1", "L3", "n1"), ("n1", "Dock-1")),
    (cmd.Proceed("agv1", "cross", "n1", "L0", "Dock-1"), ("Dock-1",)),
    (cmd.Proceed("agv1", "enter", "Dock-1", None, "Dock-1"), ("Dock-1",)),
]


def _mission_orders(book):
    orders = []
    for header_id, (output, route) in enumerate(MISSION):
        for message in book.command(output, route):
            orders.append(stamped(message, header_id, WHEN))
    return orders


def test_every_order_of_a_mission_is_valid_against_the_2_0_0_and_2_1_0_schemas(book, schema):
    orders = _mission_orders(book)
    assert len(orders) == 13
    for version in ("2.0.0", "2.1.0"):
        validator = schema(version, "order")
        for order in orders:
            errors = [e.message for e in validator.iter_errors(json.loads(encode(order)))]
            assert errors == [], (order.order_id, order.order_update_id, errors)


def test_orders_keep_the_rules_a_vehicle_checks(book):
    """Base before horizon, even node and odd edge sequenceIds in steps of one, edges joining
    their neighbours, and every update stitched to the end of the base before it."""
    previous_end = None
    for order in _mission_orders(book):
        nodes, edges = order.nodes, order.edges
        assert nodes[0].released and nodes[0].sequence_id % 2 == 0
        assert len(edges) == len(nodes) - 1
        released = [n.released for n in nodes]
        assert released == sorted(released, reverse=True)
        for i, edge in enumerate(edges):
            assert edge.sequence_id == nodes[i].sequence_id + 1 == nodes[i + 1].sequence_id - 1
            assert (edge.start_node_id, edge.end_node_id) == (
                nodes[i].node_id,
                nodes[i + 1].node_id,
            )
            assert edge.released == nodes[i + 1].released
        if previous_end is not None:
            assert (nodes[0].node_id, nodes[0].sequence_id) == previous_end
        base = [n for n in nodes if n.released]
        previous_end = (base[-1].node_id, base[-1].sequence_id)


def test_cancel_order_is_valid_against_the_2_1_0_instant_actions_schema(book, schema):
    message = stamped(book.cancel(), 1, WHEN)
    validator = schema("2.1.0", "instantActions")
    assert [e.message for e in validator.iter_errors(json.loads(encode(message)))] == []


def test_the_2_0_0_instant_actions_schema_has_the_action_name_erratum(book, schema):
    """2.0.0's instantActions.schema asks for `actionName` where its own specification, its
    order schema and the vehicles use `actionType` (fixed in 2.1.0): we send `actionType`."""
    message = json.loads(encode(stamped(book.cancel(), 1, WHEN)))
    errors = [e.message for e in schema("2.0.0", "instantActions").iter_errors(message)]
    assert errors == ["'actionName' is a required property"]


@pytest.mark.parametrize("version", ["2.0.0", "2.1.0"])
def test_the_test_states_are_valid_too(make_state, schema, version):
    state = json.loads(make_state(1, "o", ("n1", 2), [("n2", 4)], [("a", "pick", "RUNNING")]))
    assert [e.message for e in schema(version, "state").iter_errors(state)] == []


def test_cancel_order_with_the_vda_5050_lib_alias_is_still_valid_against_2_1_0(book, schema):
    message = json.loads(encode(stamped(book.cancel(), 1, WHEN), instant_actions_alias=True))
    assert [e.message for e in schema("2.1.0", "instantActions").iter_errors(message)] == []
