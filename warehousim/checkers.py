"""Independent checkers: they watch WAREHOUSim's physical vehicles, not the scheduler's beliefs.

They only check: nothing here steers a vehicle (followers follow `server.core.motion.convoy`).

- `LaneOccupancy`: who is physically on each lane (from entry to clearing its end), never
  more than the capacity, never two directions at once.
- `FootprintChecker`: the 0.762 m x 0.635 m rectangles of two AGVs never overlap (separating
  axis test on oriented rectangles, sampled along the exact motion; more finely while a
  vehicle drives a tight arc, so that none turns more between two looks than in a spot turn).
- `LoadingOrderChecker`: each truck's pallets arrive stop group by stop group, last stop first.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from itertools import combinations, product
from typing import Literal

from warehouse.agv import AgvSpec
from warehouse.footprint import Pose, footprints_overlap
from warehouse.model import Warehouse
from warehouse.orders.missions import Mission

ViolationKind = Literal["lane-capacity", "lane-direction", "collision", "loading-order"]


@dataclass
class Violation:
    time: float
    kind: ViolationKind
    detail: str


@dataclass
class LaneOccupancy:
    warehouse: Warehouse
    on_lane: dict[str, list[tuple[str, str]]] = field(
        default_factory=dict
    )  # lane -> (vehicle, toward)
    violations: list[Violation] = field(default_factory=list)
    peak: dict[str, int] = field(default_factory=dict)  # lane -> most vehicles on it at once

    def enter(self, time: float, vehicle: str, lane: str, toward: str) -> None:
        occupants = [(v, t) for v, t in self.on_lane.get(lane, []) if v != vehicle]
        occupants.append((vehicle, toward))
        self.on_lane[lane] = occupants
        self.peak[lane] = max(self.peak.get(lane, 0), len(occupants))
        capacity = self.warehouse.lanes[lane].capacity
        if len(occupants) > capacity:
            self.violations.append(
                Violation(time, "lane-capacity", f"{lane} holds {len(occupants)} > {capacity}")
            )
        if len({t for _, t in occupants}) > 1:
            who = ", ".join(f"{v}->{t}" for v, t in occupants)
            self.violations.append(Violation(time, "lane-direction", f"{lane}: {who}"))

    def leave(self, vehicle: str, lane: str) -> None:
        self.on_lane[lane] = [(v, t) for v, t in self.on_lane.get(lane, []) if v != vehicle]


NEAR_M = 5.0
"""Pairs of AGVs farther apart than this are not looked at: far more than two footprints'
diagonals, so no overlap is missed, and the closest approach is exact whenever it is nearer."""


@dataclass
class FootprintChecker:
    agv: AgvSpec
    violations: list[Violation] = field(default_factory=list)
    min_gap_m: float = math.inf  # smallest centre distance seen between two AGVs within NEAR_M
    _reported: set[tuple[str, str]] = field(default_factory=set)

    def check(self, time: float, poses: dict[str, Pose]) -> None:
        near = near_pairs(poses, NEAR_M)
        for a, b in near:
            distance = math.dist(poses[a][:2], poses[b][:2])
            self.min_gap_m = min(self.min_gap_m, distance)
            if footprints_overlap(poses[a], poses[b], self.agv):
                if (a, b) not in self._reported:
                    self._reported.add((a, b))
                    self.violations.append(
                        Violation(time, "collision", f"{a} and {b} overlap at {distance:.2f} m")
                    )
            else:
                self._reported.discard((a, b))
        self._reported.intersection_update(near)


def near_pairs(poses: dict[str, Pose], radius: float) -> list[tuple[str, str]]:
    """Name pairs (sorted, first name first) whose centres may be within `radius`: a grid of
    `radius` cells, each cell against itself and the four after it (the other four see it as
    theirs), so a fleet of hundreds costs what its neighbourhoods cost rather than every pair."""
    grid: dict[tuple[int, int], list[str]] = {}
    for name, (x, y, _) in poses.items():
        grid.setdefault((math.floor(x / radius), math.floor(y / radius)), []).append(name)
    pairs: list[tuple[str, str]] = []
    for (cx, cy), names in grid.items():
        pairs.extend(combinations(names, 2))
        for cell in ((cx + 1, cy - 1), (cx + 1, cy), (cx + 1, cy + 1), (cx, cy + 1)):
            pairs.extend(product(names, grid.get(cell, ())))
    return sorted((a, b) if a < b else (b, a) for a, b in pairs)


@dataclass
class LoadingOrderChecker:
    """Checks deliveries against the order's stop groups, independently of the mission book."""

    groups: dict[str, list[Counter[str]]] = field(default_factory=dict)  # order -> per group
    progress: dict[str, int] = field(default_factory=dict)
    violations: list[Violation] = field(default_factory=list)

    def add_order(self, order_id: str, groups: tuple[tuple[Mission, ...], ...]) -> None:
        self.groups[order_id] = [Counter(m.pallet for m in g) for g in groups if g]
        self.progress[order_id] = 0

    def delivered(self, time: float, order_id: str, pallet: str) -> None:
        groups = self.groups[order_id]
        index = self.progress[order_id]
        while index < len(groups) and sum(groups[index].values()) == 0:
            index += 1
        if index >= len(groups) or groups[index][pallet] <= 0:
            self.violations.append(
                Violation(time, "loading-order", f"{order_id}: pallet {pallet} out of sequence")
            )
            return
        groups[index][pallet] -= 1
        self.progress[order_id] = index
