"""The live supervisor's simulation clock: wall time scaled by --speed, plus a restored offset.

The core only knows simulation seconds. Here `now()` maps the monotonic wall clock onto them
(sim = offset + (wall - start) * speed) and `wall_delay(sim_t)` says how long to sleep until a
simulation time comes, so timer ticks fire when the core asked for them.
"""

from __future__ import annotations

import time
from collections.abc import Callable


class SimClock:
    """Monotonic simulation time; `offset` is the time restored from a previous run's database."""

    def __init__(
        self, speed: float, offset: float = 0.0, wall: Callable[[], float] = time.monotonic
    ) -> None:
        if speed <= 0:
            raise ValueError(f"speed must be positive, got {speed}")
        self.speed = speed
        self.offset = offset
        self._wall = wall
        self._start = wall()

    def now(self) -> float:
        return self.offset + (self._wall() - self._start) * self.speed

    def wall_delay(self, sim_time: float) -> float:
        """Wall seconds until `sim_time` (0 if it has passed)."""
        return max(0.0, (sim_time - self.now()) / self.speed)
