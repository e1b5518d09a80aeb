"""A simulated AGV: a pymunk World driven by a PathFollower, plus timed lift and drop.

No clock and no network: whoever owns it (the agent process, a test, a benchmark) calls
`step()` once per `dt` of simulated time and reads the properties.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from agents.controller import PathFollower
from sim2d.world import World
from warehouse.agv import AGV, AgvSpec, VehicleTiming
from warehouse.floorplan import Floorplan


class ActionRefused(Exception):
    """A lift or drop that the vehicle cannot do in its present state (the message says why)."""


class SimulatedVehicle:
    """One AGV in its own physics world, commanded the way the GoTo protocol commands it."""

    def __init__(
        self,
        floorplan: Floorplan,
        start_pose: tuple[float, float, float],
        dt: float = 0.01,
        agv: AgvSpec = AGV,
        carrying: bool = False,
        timing: VehicleTiming | None = None,
    ) -> None:
        """`carrying`: a pallet is on the forks from the start (a restarted agent's state);
        `timing`: how it takes junction bends (`VehicleTiming.turns`)."""
        self._world = World(floorplan, start_pose, dt, agv)
        self._follower = PathFollower(agv, timing)
        self._dt = dt
        self._action_steps = 0
        self._carrying_after = carrying
        self._carrying = carrying
        self._distance_m = 0.0

    def release(self, waypoints: Iterable[tuple[float, float]], round_join: float = 0.0) -> float:
        """Append waypoints the supervisor has released; driving starts or goes on. Returns
        the length of path they add beyond the waypoint released before (`PathFollower`,
        which says what `round_join` does)."""
        return self._follower.extend(waypoints, round_join)

    def stop(self) -> None:
        """Brake now and drop whatever was released but not yet driven (a lift or drop goes on)."""
        self._follower.stop()

    def lift(self, duration_s: float) -> None:
        """Raise a pallet: the vehicle stands still for `duration_s`, then carries it.

        The duration is rounded to whole steps; refused while the vehicle moves or already
        carries a pallet.
        """
        if self._carrying:
            raise ActionRefused("cannot lift: already carrying a pallet")
        self._start_action(duration_s, carrying_after=True)

    def drop(self, duration_s: float) -> None:
        """Lower the pallet: the vehicle stands still for `duration_s`, then carries nothing."""
        if not self._carrying:
            raise ActionRefused("cannot drop: not carrying a pallet")
        self._start_action(duration_s, carrying_after=False)

    def step(self) -> None:
        """Advance one `dt`; released waypoints wait while a lift or drop is under way."""
        pose = self._world.pose
        if self._action_steps > 0:
            self._world.step(0.0, 0.0)
            self._action_steps -= 1
            if self._action_steps == 0:
                self._carrying = self._carrying_after
        else:
            left, right = self._follower.command(pose, self._world.speed, self._dt)
            self._world.step(left, right)
        x, y, _ = self._world.pose
        self._distance_m += math.hypot(x - pose[0], y - pose[1])

    def run_until_idle(self, max_s: float) -> bool:
        """Step until nothing is left to do or `max_s` simulated seconds pass; True if idle."""
        end = self.time + max_s
        while self.busy and self.time < end - self._dt / 2:
            self.step()
        return not self.busy

    @property
    def pose(self) -> tuple[float, float, float]:
        return self._world.pose

    @property
    def speed(self) -> float:
        return self._world.speed

    @property
    def time(self) -> float:
        return self._world.time

    @property
    def carrying(self) -> bool:
        return self._carrying

    @property
    def wall_contacts(self) -> int:
        return self._world.wall_contacts

    @property
    def busy(self) -> bool:
        """Moving, about to move, or lifting/dropping."""
        return self._action_steps > 0 or not self._follower.done

    @property
    def remaining_m(self) -> float:
        """Distance left along the released path."""
        return self._follower.remaining_m

    @property
    def distance_m(self) -> float:
        """Odometry: total distance the AGV's centre has moved."""
        return self._distance_m

    def _start_action(self, duration_s: float, carrying_after: bool) -> None:
        if not (math.isfinite(duration_s) and duration_s >= 0):
            raise ActionRefused(f"duration must be a non-negative number of seconds: {duration_s}")
        if self.busy:
            raise ActionRefused("cannot lift or drop while moving or in another lift/drop")
        self._action_steps = round(duration_s / self._dt)
        self._carrying_after = carrying_after
        if self._action_steps == 0:
            self._carrying = carrying_after
