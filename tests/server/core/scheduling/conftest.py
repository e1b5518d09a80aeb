"""Builders shared by the scheduling tests: hand-drawn lane graphs, truck orders, random walks.

Hand-drawn maps name every node and lane, so a test can place vehicles exactly where the
specification it reads as needs them. Helpers are handed out as fixtures because the test
suite runs in importlib mode, where a conftest cannot be imported as a module.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import pytest

from server.core.routing import Router
from server.core.scheduling.fleet_state import AtStation, FleetState
from server.core.scheduling.policies import SafetyPolicy
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehouse.orders.missions import Mission
from warehousim.engine import SimOrder

LaneSpec = tuple[str, str, str, int]  # lane id, end a, end b, capacity
MapBuilder = Callable[[Sequence[LaneSpec], Mapping[str, NodeKind]], Warehouse]


def build_map(lanes: Sequence[LaneSpec], stations: Mapping[str, NodeKind]) -> Warehouse:
    """A warehouse from lane specs; nodes not named in `stations` are intersections.

    Positions are spread out on a lattice so that every lane has a positive length.
    """
    names = sorted({end for _, a, b, _ in lanes for end in (a, b)})
    nodes = {
        name: Node(name, stations.get(name, NodeKind.INTERSECTION), 10.0 * i, 7.0 * (i % 3))
        for i, name in enumerate(names)
    }
    built = {
        lane_id: Lane(lane_id, a, b, (nodes[a].position, nodes[b].position), capacity)
        for lane_id, a, b, capacity in lanes
    }
    return Warehouse(nodes=nodes, lanes=built, name="hand-drawn")


@pytest.fixture(scope="session")
def make_map() -> MapBuilder:
    return build_map


def stop_groups(
    order_id: str, truck: str, stops: Sequence[Mapping[str, int]]
) -> tuple[tuple[Mission, ...], ...]:
    """Missions for one truck, grouped last stop first (as `warehouse.orders.missions` does)."""
    groups: list[tuple[Mission, ...]] = []
    numbered = list(enumerate(stops, start=1))
    for rank, (stop, pallets) in enumerate(reversed(numbered)):
        group = [
            Mission(f"{order_id}/s{stop}/{p}/{k}", order_id, truck, stop, rank, p, f"Loading-{p}")
            for p, count in sorted(pallets.items())
            for k in range(1, count + 1)
        ]
        groups.append(tuple(group))
    return tuple(groups)


def random_orders(warehouse: Warehouse, rng: random.Random, max_pallets: int) -> list[SimOrder]:
    """One order per truck with 1..3 stops and at least one pallet in all, at most `max_pallets`."""
    pallets = [n.pallet for n in warehouse.loading_stations if n.pallet is not None]
    orders: list[SimOrder] = []
    budget = max_pallets
    for truck in warehouse.trucks:
        stops: list[dict[str, int]] = []
        for _ in range(rng.randint(1, 3)):
            if budget <= 0:
                break
            kind = rng.choice(pallets)
            count = rng.randint(1, min(3, budget))
            budget -= count
            stops.append({kind: count})
        if stops:
            order_id = f"O-{truck.id}"
            orders.append(SimOrder(order_id, stop_groups(order_id, truck.id, stops)))
    return orders


@pytest.fixture(scope="session")
def make_orders() -> Callable[[Warehouse, random.Random, int], list[SimOrder]]:
    return random_orders


@dataclass(frozen=True)
class Walk:
    """A random start and the states reached from it by random physically possible moves."""

    warehouse: Warehouse
    states: tuple[FleetState, ...]


def random_routes(warehouse: Warehouse, rng: random.Random, vehicles: int) -> FleetState:
    """`vehicles` vehicles leave their docks on routes dock -> loading -> truck -> own dock."""
    router = Router(warehouse, k=3)
    docks = [d.id for d in warehouse.docks][:vehicles]
    positions: dict[str, AtStation] = {}
    paths: dict[str, tuple[str, ...]] = {}
    for index, dock in enumerate(docks, start=1):
        loading = rng.choice(warehouse.loading_stations).id
        truck = rng.choice(warehouse.trucks).id
        first = rng.choice(router.candidates(dock, loading, truck))
        home = rng.choice(router.candidates(truck, dock, dock))
        positions[f"v{index}"] = AtStation(dock)
        paths[f"v{index}"] = first + home[1:]
    return FleetState.build(warehouse, positions, paths)


def random_walk(
    warehouse: Warehouse, seed: int, vehicles: int, steps: int, policy: SafetyPolicy
) -> Walk:
    """States reached by random moves that `policy` admits (under mutex: unsafe ones too)."""
    rng = random.Random(seed)
    state = random_routes(warehouse, rng, vehicles)
    states = [state]
    for _ in range(steps):
        movers = [
            v
            for v in state.vehicles
            if not state.is_finished(v) and policy.admits_move(state, v).allowed
        ]
        if not movers:
            break
        state = state.advanced(rng.choice(movers))
        states.append(state)
    return Walk(warehouse, tuple(states))


@pytest.fixture(scope="session")
def make_walk() -> Callable[[Warehouse, int, int, int, SafetyPolicy], Walk]:
    return random_walk
