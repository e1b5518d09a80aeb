"""The live safety monitor: the poses vehicles report, checked against each other (sans-I/O).

Each agent's physics world holds only walls and its own body, so nothing there sees two AGVs
drive through each other; the scheduler only knows what it granted. This monitor is the third,
independent view: every POSE is compared with the latest pose of each nearby vehicle, and a pair
whose footprints come closer than `near_miss_m` (a near miss) or overlap is counted once per
encounter (until the pair is apart again) and returned as an alarm. Poses older than `stale_s`
of wall time are not compared: a silent vehicle's last pose says little about where it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

from warehouse.agv import AgvSpec
from warehouse.footprint import Pose, footprint_gap


class Severity(StrEnum):
    NEAR_MISS = "near_miss"
    OVERLAP = "overlap"


@dataclass(frozen=True)
class Encounter:
    """Two vehicles closer than allowed: `gap_m` < 0 is how deep their footprints overlap."""

    severity: Severity
    vehicles: tuple[str, str]
    gap_m: float
    at: tuple[float, float]


@dataclass
class _Seen:
    pose: Pose
    wall: float
    cell: tuple[int, int]


@dataclass
class SafetyMonitor:
    agv: AgvSpec
    near_miss_m: float = 0.1
    stale_s: float = 2.0
    overlaps: int = 0
    near_misses: int = 0
    min_gap_m: float = math.inf
    _seen: dict[str, _Seen] = field(default_factory=dict)
    _grid: dict[tuple[int, int], set[str]] = field(default_factory=dict)
    _open: dict[tuple[str, str], Severity] = field(default_factory=dict)

    @property
    def _cell_m(self) -> float:
        return 2 * self.agv.half_diagonal_m + self.near_miss_m

    def observe(self, vehicle: str, pose: Pose, wall: float) -> list[Encounter]:
        """A vehicle reported `pose` at wall time `wall`: the encounters it starts."""
        self._move(vehicle, pose, wall)
        found: list[Encounter] = []
        partners = {o for pair in self._open if vehicle in pair for o in pair if o != vehicle}
        for other in sorted(partners | set(self._neighbours(vehicle))):
            seen = self._seen[other]
            pair = (min(vehicle, other), max(vehicle, other))
            if wall - seen.wall > self.stale_s:
                continue
            gap = footprint_gap(pose, seen.pose, self.agv)
            self.min_gap_m = min(self.min_gap_m, max(gap, 0.0))
            severity = self._severity(gap)
            before = self._open.get(pair)
            if severity is None:
                self._open.pop(pair, None)
                continue
            if before is None or (before is Severity.NEAR_MISS and severity is Severity.OVERLAP):
                self._open[pair] = severity
                self._count(severity)
                at = ((pose[0] + seen.pose[0]) / 2, (pose[1] + seen.pose[1]) / 2)
                found.append(Encounter(severity, pair, gap, at))
        return found

    def forget(self, vehicle: str) -> None:
        """The vehicle left the fleet (its pose means nothing any more)."""
        seen = self._seen.pop(vehicle, None)
        if seen is not None:
            self._grid[seen.cell].discard(vehicle)
        self._open = {p: s for p, s in self._open.items() if vehicle not in p}

    def _severity(self, gap: float) -> Severity | None:
        if gap < 0:
            return Severity.OVERLAP
        if gap < self.near_miss_m:
            return Severity.NEAR_MISS
        return None

    def _count(self, severity: Severity) -> None:
        if severity is Severity.OVERLAP:
            self.overlaps += 1
        else:
            self.near_misses += 1

    def _move(self, vehicle: str, pose: Pose, wall: float) -> None:
        cell = (math.floor(pose[0] / self._cell_m), math.floor(pose[1] / self._cell_m))
        old = self._seen.get(vehicle)
        if old is not None and old.cell != cell:
            self._grid[old.cell].discard(vehicle)
        self._grid.setdefault(cell, set()).add(vehicle)
        self._seen[vehicle] = _Seen(pose, wall, cell)

    def _neighbours(self, vehicle: str) -> set[str]:
        cx, cy = self._seen[vehicle].cell
        return {
            other
            for dx in (-1, 0, 1)
            for dy in (-1, 0, 1)
            for other in self._grid.get((cx + dx, cy + dy), ())
            if other != vehicle
        }
