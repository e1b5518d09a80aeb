"""Simulated time paced by the wall clock, for the agents' physics clocks (GoTo and VDA 5050).

The physics runs `scale` simulated seconds per wall second from a base point. When it falls
further behind than `max_lag_s` of wall time (a busy machine, a long pause for the
supervisor's answer) it is not made to catch up in one burst: the base moves to now and it
goes on by one tick, so the vehicle never jumps; `dropped_s` adds up the simulated time
given up so (the run then takes longer in the supervisor's clock than the vehicle's).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Pacing:
    scale: float = 1.0
    max_lag_s: float = 0.5  # wall seconds of physics caught up at most
    tick_s: float = 0.02  # wall seconds per step of the clock
    sim_base: float = 0.0
    wall_base: float = 0.0
    dropped_s: float = 0.0

    def rebase(self, sim_now: float, wall_now: float, scale: float | None = None) -> None:
        """Go on from here (and at `scale` from now on, if given)."""
        self.sim_base, self.wall_base = sim_now, wall_now
        if scale is not None:
            self.scale = scale

    def target(self, sim_now: float, wall_now: float) -> float:
        """The simulated time the physics should reach by `wall_now`."""
        target = self.sim_base + self.scale * (wall_now - self.wall_base)
        if target - sim_now > self.scale * self.max_lag_s:
            self.rebase(sim_now, wall_now)
            self.dropped_s += target - sim_now
            target = sim_now + self.scale * self.tick_s
        return target
