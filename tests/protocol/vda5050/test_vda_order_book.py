"""The order book: the core's grants as one VDA 5050 order per route, base and horizon."""

from __future__ import annotations

import math

import pytest

from protocol.vda5050 import Order
from server.core import commands as cmd
from server.core.motion.marks import MarkKind
from server.vda5050 import Layout, OrderBook
from warehouse.model import Lane, Node, NodeKind, Warehouse

ROUTE = ("n1", "n2", "Loading-A", "n2", "n1", "Dock-1")
DEPART = cmd.Proceed("agv1", "depart", "Dock-1", "L0", "n1")
CROSS_N1 = cmd.Proceed("agv1", "cross", "n1", "L1", "n2")
CROSS_N2 = cmd.Proceed("agv1", "cross", "n2", "L2", "Loading-A")
ENTER = cmd.Proceed("agv1", "enter", "Loading-A", None, "Loading-A")


def ids(order: Order, released: bool) -> list[tuple[str, int]]:
    return [(n.node_id, n.sequence_id) for n in order.nodes if n.released == released]


def to_loading(book: OrderBook) -> list[Order]:
    return [
        book.grant(DEPART, ROUTE),
        book.grant(CROSS_N1, ROUTE[1:]),
        book.grant(CROSS_N2, ROUTE[2:]),
        book.grant(ENTER, ROUTE[2:]),
    ]


def test_first_grant_releases_the_lane_up_to_the_stop_in_front_of_its_end(book):
    order = book.grant(DEPART, ROUTE)
    assert (order.order_id, order.order_update_id) == ("run1-1", 0)
    assert ids(order, True) == [
        ("Dock-1", 0),
        ("L0>n1:clear", 2),
        ("L0>n1:approach", 4),
        ("L0>n1:stop", 6),
    ]
    assert [e.sequence_id for e in order.edges if e.released] == [1, 3, 5]


def test_the_rest_of_the_route_is_the_horizon(book):
    horizon = ids(book.grant(DEPART, ROUTE), False)
    assert horizon[0] == ("n1", 8)
    assert [n for n, _ in horizon if ":" not in n] == [
        "n1",
        "n2",
        "Loading-A",
        "n2",
        "n1",
        "Dock-1",
    ]
    assert horizon[-1] == ("Dock-1", 48)


def test_each_grant_is_an_update_stitched_to_the_end_of_the_base(book):
    first, second = book.grant(DEPART, ROUTE), book.grant(CROSS_N1, ROUTE[1:])
    assert (second.order_id, second.order_update_id) == (first.order_id, 1)
    assert ids(second, True) == [
        ("L0>n1:stop", 6),
        ("n1", 8),
        ("L1>n2:clear", 10),
        ("L1>n2:approach", 12),
        ("L1>n2:stop", 14),
    ]
    assert ids(second, False) == ids(first, False)[4:]


def test_enter_releases_the_station_itself(book):
    orders = to_loading(book)
    assert ids(orders[-1], True) == [("L2>Loading-A:stop", 22), ("Loading-A", 24)]
    assert orders[-1].order_update_id == 3


def test_reaching_released_nodes_stands_for_the_core_events(book):
    to_loading(book)
    marks = {m.node_id: m.marks for m in book.milestones.values()}
    assert marks == {
        "L0>n1:clear": ((MarkKind.CLEARED, "Dock-1"),),
        "L0>n1:approach": ((MarkKind.IN_FRONT, "n1"),),
        "L1>n2:clear": ((MarkKind.CLEARED, "n1"),),
        "L1>n2:approach": ((MarkKind.IN_FRONT, "n2"),),
        "L2>Loading-A:clear": ((MarkKind.CLEARED, "n2"),),
        "L2>Loading-A:approach": ((MarkKind.IN_FRONT, "Loading-A"),),
        "Loading-A": ((MarkKind.ARRIVED, "Loading-A"),),
    }


def test_node_positions_come_from_the_lane_graph(book, warehouse):
    order = book.grant(DEPART, ROUTE)
    by_id = {n.node_id: n for n in reversed(order.nodes)}  # the first visit of each node
    clear = by_id["L0>n1:clear"].node_position
    assert clear is not None
    radius, half = warehouse.nodes["Dock-1"].radius_m, 0.762 / 2
    assert (clear.x, clear.y, clear.theta) == (pytest.approx(radius + half), 0.0, 0.0)
    assert (clear.map_id, clear.allowed_deviation_xy) == ("hall", 0.25)
    n1 = by_id["n1"].node_position
    assert n1 is not None and (n1.x, n1.y, n1.theta) == (8.0, 0.0, 0.0)
    up = by_id["L2>Loading-A:clear"].node_position
    assert up is not None and up.theta == pytest.approx(math.pi / 2)
    down = by_id["L2>n2:clear"].node_position
    assert down is not None and down.theta == pytest.approx(-math.pi / 2)
    back = order.nodes[-5].node_position  # n1 again, on the way home
    assert order.nodes[-5].node_id == "n1" and back is not None
    assert back.theta == pytest.approx(math.pi)
    station = by_id["Loading-A"].node_position
    assert station is not None and station.theta == pytest.approx(math.pi / 2)


def test_edges_are_the_lanes_and_their_lengths_add_up(book):
    order = book.grant(DEPART, ROUTE)
    on_l0 = [e for e in order.edges if e.edge_id == "L0"][:4]
    assert sum(e.length or 0 for e in on_l0) == pytest.approx(8.0)


def test_a_new_route_starts_a_new_order_at_the_end_of_the_base(book):
    to_loading(book)
    book.command(cmd.Rerouted("agv1", ("Loading-A", "n2", "n1", "Truck-1")), ())
    depart = cmd.Proceed("agv1", "depart", "Loading-A", "L2", "n2")
    (order,) = book.command(depart, ("n2", "n1", "Truck-1"))
    assert isinstance(order, Order)
    assert (order.order_id, order.order_update_id) == ("run1-2", 0)
    assert order.nodes[0].node_id == "Loading-A" and order.nodes[0].sequence_id == 24
    assert ids(order, False)[-1][0] == "Truck-1"
    assert book.order_ids == {"run1-1", "run1-2"}


def test_lift_is_a_hard_pick_on_the_station_the_vehicle_stands_at(book):
    to_loading(book)
    (order,) = book.command(cmd.Lift("agv1", "Loading-A"), ("Loading-A", "n2"))
    assert isinstance(order, Order) and order.order_update_id == 4
    station = order.nodes[0]
    assert (station.node_id, station.sequence_id, station.released) == ("Loading-A", 24, True)
    (pick,) = station.actions
    assert (pick.action_type, pick.blocking_type) == ("pick", "HARD")
    assert {p.key: p.value for p in pick.action_parameters} == {
        "stationType": "floor",
        "loadType": "EPAL",
    }
    assert book.actions[pick.action_id].kind == "lift"
    assert all(not n.released for n in order.nodes[1:])


def test_drop_is_a_hard_drop(book):
    to_loading(book)
    (order,) = book.command(cmd.Drop("agv1", "Loading-A"), ("Loading-A",))
    assert isinstance(order, Order)
    (drop,) = order.nodes[0].actions
    assert drop.action_type == "drop" and book.actions[drop.action_id].kind == "drop"


def test_lift_away_from_the_station_is_refused(book):
    book.grant(DEPART, ROUTE)
    with pytest.raises(ValueError, match="not standing at Loading-A"):
        book.command(cmd.Lift("agv1", "Loading-A"), ("n1",))


def test_a_route_that_does_not_start_where_the_grant_ends_is_refused(book):
    with pytest.raises(ValueError, match="does not start at n1"):
        book.grant(DEPART, ("n2", "Dock-1"))


def test_crossing_a_node_the_vehicle_is_not_heading_to_is_refused(book):
    book.grant(DEPART, ROUTE)
    with pytest.raises(ValueError, match="not on a lane to n2"):
        book.grant(cmd.Proceed("agv1", "cross", "n2", "L2", "Loading-A"), ("Loading-A",))


@pytest.mark.parametrize(
    "output",
    [
        cmd.Hold("agv1", "n1", "busy"),
        cmd.Parked("agv1", "Dock-1"),
        cmd.OrderCompleted("o-1"),
        cmd.Proceed("agv2", "depart", "Dock-2", "L9", "n9"),
    ],
)
def test_notices_and_other_vehicles_outputs_send_nothing(book, output):
    assert book.command(output, ROUTE) == []


def test_a_follower_stops_a_slot_behind_and_asks_only_once_it_is_the_front(book):
    order = book.grant(DEPART, ROUTE, ahead=1)
    released = ids(order, True)
    assert released[-1] == ("L0>n1:slot1", 4)
    assert all(m[0] is not MarkKind.IN_FRONT for ms in book.milestones.values() for m in ms.marks)
    moved = book.move_up(0, ROUTE)
    assert moved.order_update_id == 1
    assert [n for n, _ in ids(moved, True)] == ["L0>n1:slot1", "L0>n1:stop"]
    stop = book.milestones[6]
    assert (stop.node_id, stop.marks) == ("L0>n1:stop", ((MarkKind.IN_FRONT, "n1"),))


def test_points_at_the_same_place_merge_their_marks():
    nodes = {
        "D": Node("D", NodeKind.DOCK, 0.0, 0.0),
        "n": Node("n", NodeKind.INTERSECTION, 3.0, 0.0),
        "S": Node("S", NodeKind.LOADING, 3.0, 3.0),
    }
    lanes = {
        "a": Lane("a", "D", "n", ((0.0, 0.0), (3.0, 0.0))),
        "b": Lane("b", "n", "S", ((3.0, 0.0), (3.0, 3.0))),
    }
    from protocol.vda5050 import AgvId

    book = OrderBook("v", AgvId("m", "s"), Layout(Warehouse(nodes, lanes)), "D", map_id="m")
    order = book.grant(cmd.Proceed("v", "depart", "D", "a", "n"), ("n", "S"))
    assert [n for n, _ in ids(order, True)] == ["D", "a>n:clear", "a>n:stop"]
    assert book.milestones[2].marks == ((MarkKind.CLEARED, "D"), (MarkKind.IN_FRONT, "n"))


def test_cancel_withdraws_the_order_and_the_next_starts_where_the_vehicle_stopped(book):
    book.grant(DEPART, ROUTE)
    message = book.cancel()
    (action,) = message.actions
    assert (action.action_type, action.blocking_type) == ("cancelOrder", "HARD")
    book.vehicle_at("L0>n1:clear", 2, standing=True)
    order = book.move_up(0, ROUTE)
    assert (order.order_id, order.order_update_id) == ("run1-2", 0)
    assert (order.nodes[0].node_id, order.nodes[0].sequence_id) == ("L0>n1:clear", 2)


def test_a_follower_goes_no_further_than_a_slot_behind_the_vehicle_ahead(book):
    order = book.grant(DEPART, ROUTE, ahead=1, limit_s=2.5)
    assert [n for n, _ in ids(order, True)] == ["Dock-1", "L0>n1:clear", "L0>n1:behind2.50"]
    assert book.released_s == pytest.approx(2.5)
    closer = book.move_up(1, ROUTE, limit_s=4.0)
    assert [n for n, _ in ids(closer, True)] == ["L0>n1:behind2.50", "L0>n1:behind4.00"]
    assert [e.length for e in closer.edges if e.released] == [pytest.approx(1.5)]
    front = book.move_up(0, ROUTE)
    assert [n for n, _ in ids(front, True)][-1] == "L0>n1:stop"
    in_front = [m.node_id for m in book.milestones.values() if m.marks[0][0] is MarkKind.IN_FRONT]
    assert in_front == ["L0>n1:approach"]


def test_a_follower_held_at_the_node_is_released_along_the_new_lane_later(book):
    book.grant(DEPART, ROUTE)
    crossed = book.grant(CROSS_N1, ROUTE[1:], ahead=1, limit_s=-1.0)
    assert [n for n, _ in ids(crossed, True)] == ["L0>n1:stop", "n1"]
    assert book.released_s == 0.0  # along L1, not where L0 ended
    moved = book.move_up(1, ROUTE[1:], limit_s=3.0)
    assert [n for n, _ in ids(moved, True)] == ["n1", "L1>n2:clear", "L1>n2:behind3.00"]
    assert book.milestones[10].marks == ((MarkKind.CLEARED, "n1"),)
