"""Edges along a bending lane carry the lane as a NURBS trajectory, and our vehicle drives it.

A VDA 5050 edge without a trajectory is the straight line between its nodes; a lane that
bends between two nodes would be cut short (through the wall beside the bend).
"""

from __future__ import annotations

import json
import math

from shapely.geometry import box

from agents.driver import VehicleDriver
from agents.nurbs import trajectory_points
from agents.vda_vehicle import VdaVehicle
from agents.vehicle import SimulatedVehicle
from protocol.vda5050 import AgvId, ControlPoint, Trajectory, encode, stamped
from server.core import commands as cmd
from server.vda5050 import Layout, OrderBook
from tests.protocol.vda5050.test_vda_schemas import WHEN
from warehouse.floorplan import Floorplan
from warehouse.model import Lane, Node, NodeKind, Warehouse

AGV = AgvId("acme", "bend")


def _bent() -> Warehouse:
    """Dock-1 (0,0) -L0- n1 (6,0) -L1- n2 (16,10), L1 an L: 10 m east, then 10 m north."""
    nodes = {
        "Dock-1": Node("Dock-1", NodeKind.DOCK, 0.0, 0.0),
        "n1": Node("n1", NodeKind.INTERSECTION, 6.0, 0.0),
        "n2": Node("n2", NodeKind.INTERSECTION, 16.0, 10.0),
    }
    lanes = {
        "L0": Lane("L0", "Dock-1", "n1", ((0.0, 0.0), (6.0, 0.0))),
        "L1": Lane("L1", "n1", "n2", ((6.0, 0.0), (16.0, 0.0), (16.0, 10.0))),
    }
    return Warehouse(nodes=nodes, lanes=lanes, name="bent")


def _orders() -> list:
    book = OrderBook("v", AGV, Layout(_bent()), "Dock-1", map_id="hall")
    return [
        *book.command(cmd.Proceed("v", "depart", "Dock-1", "L0", "n1"), ("n1", "n2")),
        *book.command(cmd.Proceed("v", "cross", "n1", "L1", "n2"), ("n2",)),
    ]


def test_an_edge_across_the_bend_carries_the_lane_and_is_valid_against_both_schemas(schema):
    orders = _orders()
    bent = [e for o in orders for e in o.edges if e.trajectory is not None]
    assert bent and all(e.edge_id == "L1" for e in bent)
    assert all((16.0, 0.0) in [(p.x, p.y) for p in e.trajectory.control_points] for e in bent)
    assert all(e.trajectory is None for o in orders for e in o.edges if not e.released)
    straight = [e for o in orders for e in o.edges if e.edge_id == "L0"]
    assert straight and all(e.trajectory is None for e in straight)
    for version in ("2.0.0", "2.1.0"):
        for order in orders:
            data = json.loads(encode(stamped(order, 1, WHEN)))
            assert [e.message for e in schema(version, "order").iter_errors(data)] == []


def test_our_vehicle_drives_round_the_bend_not_across_it():
    hall = Floorplan("hall.mif", box(-2, -2, 18, 12), box(30, 30, 31, 31), ())
    driver = VehicleDriver(SimulatedVehicle(hall, (0.0, 0.0, 0.0)), ())
    vehicle = VdaVehicle(AGV, driver, "hall", "Dock-1")
    nearest = math.inf
    for order in _orders():
        vehicle.receive("order", encode(order))
        assert vehicle.errors == ()
        end = driver.vehicle.time + 40.0
        while driver.vehicle.time < end:
            vehicle.advance(min(driver.vehicle.time + 0.1, end))
            x, y, _ = driver.vehicle.pose
            nearest = min(nearest, math.hypot(x - 16.0, y))
    # straight from n1 to n2 it would stay 7 m away from the corner; the arc the vehicle drives
    # round it (timing.turns = arc) passes r (1 / cos 45 - 1) = 0.45 m inside
    assert nearest < 0.6
    x, y, _ = driver.vehicle.pose
    assert x > 15.5 and y > 6.0


def test_a_degree_1_trajectory_is_its_polyline_and_a_weighted_degree_2_one_a_circle():
    polyline = Trajectory(
        degree=1,
        knot_vector=(0.0, 0.0, 0.5, 1.0, 1.0),
        control_points=(ControlPoint(x=0, y=0), ControlPoint(x=1, y=0), ControlPoint(x=1, y=1)),
    )
    assert trajectory_points(polyline) == [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    quarter = Trajectory(
        degree=2,
        knot_vector=(0.0, 0.0, 0.0, 1.0, 1.0, 1.0),
        control_points=(
            ControlPoint(x=1, y=0),
            ControlPoint(x=1, y=1, weight=math.sqrt(0.5)),
            ControlPoint(x=0, y=1),
        ),
    )
    points = trajectory_points(quarter)
    assert points[0] == (1.0, 0.0) and points[-1] == (0.0, 1.0) and len(points) == 9
    assert all(abs(math.hypot(x, y) - 1.0) < 1e-9 for x, y in points)


def test_a_trajectory_whose_knots_do_not_fit_is_refused_in_the_state():
    hall = Floorplan("hall.mif", box(-2, -2, 18, 12), box(30, 30, 31, 31), ())
    vehicle = VdaVehicle(AGV, VehicleDriver(SimulatedVehicle(hall, (0.0, 0.0, 0.0))), "hall", "x")
    order = _orders()[1]
    edges = tuple(
        e.model_copy(
            update={"trajectory": e.trajectory.model_copy(update={"knot_vector": (0.0, 1.0)})}
        )
        if e.trajectory is not None
        else e
        for e in order.edges
    )
    first = _orders()[0]
    vehicle.receive("order", encode(first))
    vehicle.receive("order", encode(order.model_copy(update={"edges": edges})))
    (error,) = vehicle.errors
    assert error.error_type == "orderUpdateError" and "knots" in (error.error_description or "")
