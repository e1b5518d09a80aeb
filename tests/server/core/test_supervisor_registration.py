"""The supervisor's safety at the door: vehicles that register somewhere out on the floor.

After a supervisor restart, vehicles report where they are (`VehicleRegistered.position`).
They are where they are, but two reports that cannot both be true are bad input and must be
refused, not folded into a fleet state that breaks the lane rules the policies rely on.

Map: Dock-1 --d1-- a ====ab (capacity 1)==== b --d2-- Dock-2, and Truck-1 off b.
"""

from __future__ import annotations

import pytest

from server.core import commands as cmd
from server.core import events as ev
from server.core.scheduling.fleet_state import AtStation, OnLane
from server.core.supervisor import Supervisor
from warehouse.model import Lane, Node, NodeKind, Warehouse


@pytest.fixture
def corridor() -> Warehouse:
    spots = {
        "Dock-1": (NodeKind.DOCK, 0.0, 0.0),
        "a": (NodeKind.INTERSECTION, 6.0, 0.0),
        "b": (NodeKind.INTERSECTION, 16.0, 0.0),
        "Dock-2": (NodeKind.DOCK, 22.0, 0.0),
        "Truck-1": (NodeKind.UNLOADING, 16.0, 6.0),
    }
    nodes = {name: Node(name, kind, x, y) for name, (kind, x, y) in spots.items()}
    ends = {"d1": ("Dock-1", "a"), "ab": ("a", "b"), "d2": ("Dock-2", "b"), "t1": ("Truck-1", "b")}
    lanes = {
        lane: Lane(lane, u, v, (nodes[u].position, nodes[v].position), 1)
        for lane, (u, v) in ends.items()
    }
    return Warehouse(nodes=nodes, lanes=lanes, name="corridor")


def test_a_vehicle_registered_in_its_dock_is_parked(corridor: Warehouse) -> None:
    supervisor = Supervisor(corridor)
    assert supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1")) == []
    assert supervisor.position_of("v1") == AtStation("Dock-1")
    assert supervisor.fleet.vehicles == []


def test_a_vehicle_registered_at_a_station_is_sent_home(corridor: Warehouse) -> None:
    supervisor = Supervisor(corridor)
    out = supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1", AtStation("Truck-1")))
    assert out == [cmd.Proceed("v1", "depart", "Truck-1", "t1", "b")]
    assert supervisor.route_of("v1") == ("b", "a", "Dock-1")


def test_a_dock_belongs_to_one_vehicle(corridor: Warehouse) -> None:
    supervisor = Supervisor(corridor)
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1"))
    with pytest.raises(ValueError, match="dock Dock-1 belongs to another vehicle"):
        supervisor.handle(ev.VehicleRegistered(0.0, "v2", "Dock-1"))


def test_registrations_that_put_two_vehicles_head_on_in_one_lane_are_refused(
    corridor: Warehouse,
) -> None:
    supervisor = Supervisor(corridor)
    supervisor.handle(ev.VehicleRegistered(0.0, "v1", "Dock-1", OnLane("ab", "a")))
    with pytest.raises(ValueError):
        supervisor.handle(ev.VehicleRegistered(0.0, "v2", "Dock-2", OnLane("ab", "b")))
