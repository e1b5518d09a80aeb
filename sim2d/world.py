"""One AGV in a pymunk world of static walls, advanced in fixed time steps.

Each agent owns one World: the floorplan's walls plus its own AGV and nothing else (keeping
AGVs apart is the supervisor's job). For a fixed `dt` and the same floorplan and start pose two
Worlds evolve bitwise identically: one thread, fixed insertion order, the default solver mode.
"""

from __future__ import annotations

import math

import pymunk
from shapely.geometry import Point

from sim2d.body import AgvBody
from sim2d.walls import WALL_FRICTION, wall_shapes
from warehouse.agv import AGV, AgvSpec
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan

WALL_TYPE = 1
AGV_TYPE = 2
COLLISION_SLOP_M = 0.002  # pymunk's default (0.1) is tuned for pixels, not metres


class World:
    """The physics of one AGV: wheel speeds in, pose and speed out; time only moves in `step`."""

    def __init__(
        self,
        floorplan: Floorplan,
        start: tuple[float, float, float],
        dt: float = 0.01,
        agv: AgvSpec = AGV,
    ) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"time step must be a positive number of seconds, got {dt!r}")
        _check_start(floorplan, start)
        self._dt = dt
        self._agv = agv
        self._steps = 0
        self._wall_contacts = 0

        self._space = pymunk.Space()
        self._space.gravity = (0.0, 0.0)
        self._space.collision_slop = COLLISION_SLOP_M
        walls = wall_shapes(floorplan.floor, self._space.static_body)
        walls += wall_shapes(floorplan.obstacles, self._space.static_body)
        for wall in walls:
            wall.friction = WALL_FRICTION
            wall.elasticity = 0.0
            wall.collision_type = WALL_TYPE
        self._space.add(*walls)
        self._agv_body = AgvBody(self._space, agv, start, AGV_TYPE)
        self._space.on_collision(AGV_TYPE, WALL_TYPE, begin=self._count_wall_contact)

    def step(self, left_wheel_rad_s: float, right_wheel_rad_s: float) -> None:
        """Advance one `dt` with these wheel speeds, each clipped to +-max_wheel_speed."""
        limit = self._agv.max_wheel_speed_rad_s
        left = _clip(left_wheel_rad_s, limit)
        right = _clip(right_wheel_rad_s, limit)
        self._agv_body.drive(left, right)
        self._space.step(self._dt)
        self._steps += 1

    @property
    def pose(self) -> tuple[float, float, float]:
        """(x, y, theta): metres, and radians in (-pi, pi], counter-clockwise from +x."""
        body = self._agv_body.body
        theta = math.atan2(math.sin(body.angle), math.cos(body.angle))
        return (body.position.x, body.position.y, theta)

    @property
    def speed(self) -> float:
        """Forward speed in m/s (negative when rolling backwards)."""
        body = self._agv_body.body
        return float(body.velocity.dot(body.rotation_vector))

    @property
    def time(self) -> float:
        """Simulated seconds since the start (steps x dt, so no rounding drift)."""
        return self._steps * self._dt

    @property
    def wall_contacts(self) -> int:
        """How many times the AGV started touching a wall segment (pymunk `begin` events).

        Sliding along a wall drawn as several segments counts each segment it reaches.
        """
        return self._wall_contacts

    def _count_wall_contact(
        self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object
    ) -> None:
        self._wall_contacts += 1


def _clip(wheel_rad_s: float, limit: float) -> float:
    if not math.isfinite(wheel_rad_s):
        raise ValueError(f"wheel speed must be a finite number of rad/s, got {wheel_rad_s!r}")
    return max(-limit, min(limit, wheel_rad_s))


def _check_start(floorplan: Floorplan, start: tuple[float, float, float]) -> None:
    """The AGV's centre must be on the floor and outside every obstacle."""
    x, y, theta = start
    where = floorplan.source
    if not all(math.isfinite(v) for v in start):
        raise MapError(where, f"start pose {start!r} is not three finite numbers")
    centre = Point(x, y)
    if not floorplan.floor.is_empty and not floorplan.floor.covers(centre):
        raise MapError(where, f"start pose ({x:.3f}, {y:.3f}) is outside the floor")
    if floorplan.obstacles.covers(centre):
        raise MapError(where, f"start pose ({x:.3f}, {y:.3f}) is inside an obstacle")
