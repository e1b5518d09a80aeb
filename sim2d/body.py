"""The AGV as a pymunk rigid body, driven like pymunk's top-down `tank.py` example.

A dynamic box (the AGV) is tied to a kinematic control body by a pivot joint and a gear joint
with no position correction (`max_bias = 0`) and limited force. Each step the control body gets
the velocity the wheels ask for; the joints pull the AGV towards it with at most the force floor
friction could give. So the AGV accelerates, turns and stops like a wheeled vehicle, and a wall
stops it (the joints slip) instead of being driven through, as overwriting the AGV's velocity
directly would do.
"""

from __future__ import annotations

import pymunk

from warehouse.agv import AgvSpec

GRAVITY_M_S2 = 9.81
FLOOR_FRICTION = 0.8  # rubber wheels on concrete; only caps the joint forces
SHELL_FRICTION = 0.3  # AGV body sliding along a wall


class AgvBody:
    """One AGV body and its control body; `drive()` sets the wheel-commanded motion.

    The differential-drive kinematics use `agv.track_width_m`, which the paper does not give
    (0.5 m is the project's assumption, see warehouse/agv.py).
    """

    def __init__(
        self,
        space: pymunk.Space,
        agv: AgvSpec,
        pose: tuple[float, float, float],
        collision_type: int,
    ) -> None:
        x, y, theta = pose
        size = (agv.length_m, agv.width_m)
        self.body = pymunk.Body(agv.mass_kg, pymunk.moment_for_box(agv.mass_kg, size))
        self.body.position = (x, y)
        self.body.angle = theta
        shape = pymunk.Poly.create_box(self.body, size)
        shape.friction = SHELL_FRICTION
        shape.elasticity = 0.0
        shape.collision_type = collision_type

        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = (x, y)
        self.control.angle = theta

        traction_n = FLOOR_FRICTION * agv.mass_kg * GRAVITY_M_S2
        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias = 0
        pivot.max_force = traction_n
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.max_bias = 0
        gear.max_force = traction_n * agv.track_width_m / 2  # a torque, N m
        space.add(self.body, shape, self.control, pivot, gear)
        self._agv = agv

    def drive(self, left_rad_s: float, right_rad_s: float) -> None:
        """Ask for the motion the two wheel speeds give (already clipped by the caller)."""
        r = self._agv.wheel_radius_m
        v = r * (left_rad_s + right_rad_s) / 2
        omega = r * (right_rad_s - left_rad_s) / self._agv.track_width_m
        self.control.velocity = self.body.rotation_vector * v
        self.control.angular_velocity = omega
