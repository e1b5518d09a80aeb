"""VdaVehicle: VDA 5050 orders in, a pymunk AGV driving them, states out; no MQTT, no clock.

The orders come from the supervisor's own OrderBook over the small lane graph of the VDA
tests (tests/protocol/vda5050/conftest.py), so the vehicle is checked against what master
control really sends; every state is checked against the official 2.0.0 schema.
"""

from __future__ import annotations

import json
import math
import random
from dataclasses import dataclass
from pathlib import Path

import pytest
from jsonschema import Draft202012Validator
from shapely.geometry import box

from agents.driver import VehicleDriver
from agents.vda_factsheet import factsheet
from agents.vda_vehicle import VdaVehicle
from agents.vehicle import SimulatedVehicle
from protocol.vda5050 import Action, AgvId, Edge, Node, NodePosition, Order, encode
from server.core import commands as cmd
from server.vda5050 import Layout, OrderBook
from tests.protocol.vda5050.conftest import load_lanes
from warehouse.floorplan import Floorplan, StationMark
from warehouse.model import NodeKind

AGV = AgvId("acme", "001")
SCHEMAS = Path(__file__).resolve().parents[1] / "data" / "vda5050"
HALL = Floorplan(
    "hall.mif",
    box(-3, -11, 19, 11),
    box(30, 30, 31, 31),
    (
        StationMark("Dock-1", NodeKind.DOCK, 0.0, 0.0, None, 1),
        StationMark("Loading-A", NodeKind.LOADING, 16.0, 8.0, "P", 2),
        StationMark("Truck-1", NodeKind.UNLOADING, 8.0, 8.0, None, 3),
    ),
)
TO_LOADING = [
    (cmd.Proceed("agv1", "depart", "Dock-1", "L0", "n1"), ("n1", "n2", "Loading-A")),
    (cmd.Proceed("agv1", "cross", "n1", "L1", "n2"), ("n2", "Loading-A")),
    (cmd.Proceed("agv1", "cross", "n2", "L2", "Loading-A"), ("Loading-A",)),
    (cmd.Proceed("agv1", "enter", "Loading-A", None, "Loading-A"), ("Loading-A",)),
    (cmd.Lift("agv1", "Loading-A"), ("Loading-A",)),
]
TO_TRUCK = [
    (cmd.Rerouted("agv1", ("Loading-A", "n2", "n1", "Truck-1")), ()),
    (cmd.Proceed("agv1", "depart", "Loading-A", "L2", "n2"), ("n2", "n1", "Truck-1")),
    (cmd.Proceed("agv1", "cross", "n2", "L1", "n1"), ("n1", "Truck-1")),
    (cmd.Proceed("agv1", "cross", "n1", "L3", "Truck-1"), ("Truck-1",)),
    (cmd.Proceed("agv1", "enter", "Truck-1", None, "Truck-1"), ("Truck-1",)),
    (cmd.Drop("agv1", "Truck-1"), ("Truck-1",)),
]


@pytest.fixture
def state_schema() -> Draft202012Validator:
    return Draft202012Validator(json.loads((SCHEMAS / "2.0.0" / "state.schema").read_text()))


@pytest.fixture
def book() -> OrderBook:
    return OrderBook("agv1", AGV, Layout(load_lanes()), "Dock-1", map_id="hall", order_prefix="r")


def _vehicle(at: str = "Dock-1", pose: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> VdaVehicle:
    driver = VehicleDriver(SimulatedVehicle(HALL, pose), HALL.stations)
    return VdaVehicle(AGV, driver, "hall", at)


def _run(vehicle: VdaVehicle, seconds: float, schema: Draft202012Validator | None = None) -> None:
    """Advance `seconds` of simulated time, checking the state after every event."""
    end = vehicle.driver.vehicle.time + seconds
    while vehicle.driver.vehicle.time < end - 1e-9:
        if vehicle.advance(end) and schema is not None:
            _check(vehicle, schema)


def _check(vehicle: VdaVehicle, schema: Draft202012Validator) -> None:
    state = json.loads(
        encode(vehicle.state().model_copy(update={"timestamp": "2026-12-15T08:00:00.000Z"}))
    )
    assert [e.message for e in schema.iter_errors(state)] == []


def _send(
    vehicle: VdaVehicle, book: OrderBook, steps: list, schema=None, seconds: float = 30.0
) -> None:
    for output, route in steps:
        for message in book.command(output, route):
            vehicle.receive(
                "order" if isinstance(message, Order) else "instantActions", encode(message)
            )
            assert vehicle.errors == (), vehicle.errors
        _run(vehicle, seconds, schema)


def test_a_whole_mission_from_the_order_book_lifts_at_loading_and_drops_at_the_truck(
    book, state_schema
) -> None:
    vehicle = _vehicle()
    _send(vehicle, book, TO_LOADING, state_schema)
    state = vehicle.state()
    assert state.last_node_id == "Loading-A"
    assert [a.action_status for a in state.action_states] == ["FINISHED"]
    assert state.loads == ({"loadId": "P"},)
    _send(vehicle, book, TO_TRUCK, state_schema)
    state = vehicle.state()
    assert state.last_node_id == "Truck-1" and state.loads == ()
    assert [(a.action_type, a.action_status) for a in state.action_states] == [("drop", "FINISHED")]
    x, y, _ = vehicle.driver.vehicle.pose
    assert math.hypot(x - 8.0, y - 8.0) < 0.05
    assert state.node_states == () and state.edge_states == () and not state.driving


def _orders(book: OrderBook, steps: list) -> list[Order]:
    return [m for output, route in steps for m in book.command(output, route)]


def test_an_update_that_comes_after_the_vehicle_stopped_at_the_base_end_sends_it_on(book) -> None:
    vehicle = _vehicle()
    first, second = _orders(book, TO_LOADING[:2])
    vehicle.receive("order", encode(first))
    _run(vehicle, 30.0)
    standing = vehicle.state()
    assert standing.last_node_id == "L0>n1:stop" and not standing.driving
    assert all(not n.released for n in standing.node_states)
    vehicle.receive("order", encode(second))
    assert vehicle.errors == ()
    _run(vehicle, 30.0)
    state = vehicle.state()
    assert state.order_update_id == 1 and state.last_node_id == "L1>n2:stop"
    x, _, _ = vehicle.driver.vehicle.pose
    assert x > 14.0


def test_a_stale_update_is_refused_with_an_error_and_changes_nothing(book) -> None:
    vehicle = _vehicle()
    first, second = _orders(book, TO_LOADING[:2])
    vehicle.receive("order", encode(first))
    vehicle.receive("order", encode(second))
    vehicle.receive("order", encode(first))  # update 0 after update 1
    (error,) = vehicle.errors
    assert error.error_type == "orderUpdateError" and "older" in (error.error_description or "")
    vehicle.receive("order", encode(second))  # the same update again: a duplicate, ignored
    assert len(vehicle.errors) == 1
    _run(vehicle, 40.0)
    assert vehicle.state().last_node_id == "L1>n2:stop"


@pytest.mark.parametrize(
    "payload",
    [b"{not json", b"[]", b'{"headerId": 1}', b"\xff\xfe", b'{"orderId": 3}'],
)
def test_an_unreadable_order_is_a_validation_error_and_the_next_good_one_runs(
    book, payload, state_schema
) -> None:
    vehicle = _vehicle()
    vehicle.receive("order", payload)
    (error,) = vehicle.errors
    assert error.error_type == "validationError"
    _check(vehicle, state_schema)
    vehicle.receive("order", encode(_orders(book, TO_LOADING[:1])[0]))
    assert vehicle.errors == ()
    _run(vehicle, 20.0)
    assert vehicle.state().last_node_id == "L0>n1:stop"


def test_an_order_whose_first_node_is_not_where_the_vehicle_stands_is_refused(book) -> None:
    vehicle = _vehicle(pose=(3.0, 0.0, 0.0))
    vehicle.receive("order", encode(_orders(book, TO_LOADING[:1])[0]))
    (error,) = vehicle.errors
    assert error.error_type == "orderError" and "3.00 m away" in (error.error_description or "")
    assert vehicle.state().order_id == ""


def test_an_update_that_does_not_start_at_the_base_end_is_refused(book) -> None:
    vehicle = _vehicle()
    first, second = _orders(book, TO_LOADING[:2])
    vehicle.receive("order", encode(first))
    skipped = second.model_copy(update={"nodes": second.nodes[1:], "edges": second.edges[1:]})
    vehicle.receive("order", encode(skipped))
    (error,) = vehicle.errors
    assert error.error_type == "orderUpdateError"
    assert vehicle.state().order_update_id == 0


def test_cancel_order_brakes_drops_the_order_and_finishes_once_standing(book) -> None:
    vehicle = _vehicle()
    vehicle.receive("order", encode(_orders(book, TO_LOADING[:1])[0]))
    _run(vehicle, 2.0)
    assert vehicle.driving
    vehicle.receive("instantActions", encode(book.cancel()))
    state = vehicle.state()
    assert state.node_states == () and state.edge_states == ()
    assert [a.action_status for a in state.action_states] == ["RUNNING"]
    _run(vehicle, 5.0)
    state = vehicle.state()
    assert not state.driving and [a.action_status for a in state.action_states] == ["FINISHED"]
    x, _, _ = vehicle.driver.vehicle.pose
    assert 0.5 < x < 7.0  # stopped on the spot, short of the base end


def test_cancel_order_without_an_order_fails_with_no_order_to_cancel(book) -> None:
    vehicle = _vehicle()
    vehicle.receive("instantActions", encode(book.cancel()))
    assert [e.error_type for e in vehicle.errors] == ["noOrderToCancel"]
    assert [a.action_status for a in vehicle.state().action_states] == ["FAILED"]


def test_an_action_the_vehicle_does_not_know_fails_and_the_order_goes_on(book) -> None:
    vehicle = _vehicle()
    order = _orders(book, TO_LOADING[:1])[0]
    dance = order.nodes[0].actions + (
        Action(action_type="dance", action_id="d1", blocking_type="HARD"),
    )
    first = order.nodes[0].model_copy(update={"actions": dance})
    vehicle.receive("order", encode(order.model_copy(update={"nodes": (first, *order.nodes[1:])})))
    state = vehicle.state()
    assert [(a.action_id, a.action_status) for a in state.action_states] == [("d1", "FAILED")]
    _run(vehicle, 20.0)
    assert vehicle.state().last_node_id == "L0>n1:stop"


def test_the_factsheet_is_valid_against_the_2_1_0_schema() -> None:
    schema = Draft202012Validator(json.loads((SCHEMAS / "2.1.0" / "factsheet.schema").read_text()))
    sheet = json.loads(
        encode(factsheet(AGV).model_copy(update={"timestamp": "2026-12-15T08:00:00.000Z"}))
    )
    assert [e.message for e in schema.iter_errors(sheet)] == []


def _corner_order(second_released: bool, deviation: float | None = 0.25) -> Order:
    """Dock-1 (0,0) -> n1 (6,0) -> n2 (6,6): two edges meeting at a right angle at n1, the
    second in the base or only in the horizon; `deviation` is each node's allowedDeviationXy."""
    spots = [("Dock-1", 0.0, 0.0), ("n1", 6.0, 0.0), ("n2", 6.0, 6.0)]
    nodes = tuple(
        Node(
            node_id=name,
            sequence_id=2 * i,
            released=i < 2 or second_released,
            node_position=NodePosition(x=x, y=y, map_id="hall", allowed_deviation_xy=deviation),
        )
        for i, (name, x, y) in enumerate(spots)
    )
    edges = tuple(
        Edge(
            edge_id=f"e{i}",
            sequence_id=2 * i + 1,
            released=i < 1 or second_released,
            start_node_id=spots[i][0],
            end_node_id=spots[i + 1][0],
        )
        for i in range(2)
    )
    return Order(
        manufacturer=AGV.manufacturer,
        serial_number=AGV.serial_number,
        order_id="corner",
        order_update_id=0,
        nodes=nodes,
        edges=edges,
    )


@dataclass
class _Corner:
    """How the vehicle drove the corner at n1: slowest there, nearest to it, and where it was
    when it reported n1 reached."""

    slowest: float
    nearest: float
    reported_at: float
    vehicle: VdaVehicle


def _drive_the_corner(second_released: bool, deviation: float | None = 0.25) -> _Corner:
    vehicle = _vehicle()
    _run(vehicle, 0.1)  # an agent steps its vehicle all along, orders or not
    vehicle.receive("order", encode(_corner_order(second_released, deviation)))
    assert vehicle.errors == ()
    slowest = nearest = reported_at = math.inf
    end = vehicle.driver.vehicle.time + 30.0
    while vehicle.driver.vehicle.time < end - 1e-9:
        vehicle.advance(min(vehicle.driver.vehicle.time + 0.05, end))
        x, y, _ = vehicle.driver.vehicle.pose
        off = math.hypot(x - 6.0, y)
        nearest = min(nearest, off)
        if off < 0.5:
            slowest = min(slowest, vehicle.driver.vehicle.speed)
        if vehicle.state().last_node_id == "n1" and math.isinf(reported_at):
            reported_at = off
    return _Corner(slowest, nearest, reported_at, vehicle)


def test_a_junction_bend_whose_next_edge_is_in_the_base_is_driven_through() -> None:
    corner = _drive_the_corner(second_released=True)
    assert corner.slowest > 0.2
    state = corner.vehicle.state()
    assert state.last_node_id == "n2" and not state.driving
    x, y, _ = corner.vehicle.driver.vehicle.pose
    assert math.hypot(x - 6.0, y - 6.0) < 0.05


def test_a_driven_through_junction_passes_within_the_nodes_allowed_deviation() -> None:
    # VDA 5050 counts a node as traversed only within its allowedDeviationXy: the arc the
    # corridor allows here would pass 0.45 m from n1 (pure pursuit keeps 2 cm to the arc)
    for deviation in (0.25, 0.1):
        corner = _drive_the_corner(second_released=True, deviation=deviation)
        assert corner.slowest > 0.2
        assert corner.nearest <= deviation + 0.02
        assert corner.reported_at <= deviation + 0.02


def test_a_junction_bend_at_a_node_that_allows_no_deviation_is_a_stop() -> None:
    corner = _drive_the_corner(second_released=True, deviation=None)
    assert corner.slowest < 0.05
    assert corner.vehicle.state().last_node_id == "n2"


def test_a_junction_bend_at_the_end_of_the_base_is_a_stop() -> None:
    corner = _drive_the_corner(second_released=False)
    assert corner.slowest < 0.05
    state = corner.vehicle.state()
    assert state.last_node_id == "n1" and not state.driving
    x, y, _ = corner.vehicle.driver.vehicle.pose
    assert math.hypot(x - 6.0, y) < 0.05


@pytest.mark.parametrize("seed", range(8))
def test_grants_at_any_moment_report_every_released_node_once_in_order(seed: int) -> None:
    """The whole mission from the order book, each grant after a seeded pause: none (the next
    edge joins while the vehicle drives), part of a drive, or long enough to stop at the base
    end. Every released node must be reported, in order (advance returns after each), and
    the mission end at the truck, whichever joins were rounded."""
    rng = random.Random(seed)
    book = OrderBook("agv1", AGV, Layout(load_lanes()), "Dock-1", map_id="hall", order_prefix="r")
    vehicle = _vehicle()
    reported = [0]
    released = [0]

    def drive(seconds: float) -> None:
        end = vehicle.driver.vehicle.time + seconds
        while vehicle.driver.vehicle.time < end - 1e-9:
            vehicle.advance(end)
            if vehicle.state().last_node_sequence_id != reported[-1]:
                reported.append(vehicle.state().last_node_sequence_id)

    drive(0.1)
    for output, route in TO_LOADING + TO_TRUCK:
        for message in book.command(output, route):
            assert isinstance(message, Order)
            released.extend(n.sequence_id for n in message.nodes[1:] if n.released)
            vehicle.receive("order", encode(message))
            assert vehicle.errors == ()
        drive(rng.choice([0.0, 0.01, rng.uniform(0.0, 2.0), rng.uniform(0.0, 8.0), 30.0]))
    drive(60.0)
    state = vehicle.state()
    assert reported == released
    assert state.last_node_id == "Truck-1" and not state.driving and state.node_states == ()
    assert {(a.action_type, a.action_status) for a in state.action_states} <= {
        ("pick", "FINISHED"),
        ("drop", "FINISHED"),
    }
    assert ("drop", "FINISHED") in {(a.action_type, a.action_status) for a in state.action_states}
    x, y, _ = vehicle.driver.vehicle.pose
    assert math.hypot(x - 8.0, y - 8.0) < 0.05
