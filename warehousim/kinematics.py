"""Exact 1-D motion along a track: accelerate, cruise, brake to a stop at a target distance.

WAREHOUSim is event-driven, so it needs closed forms instead of integration: where a vehicle is
at time t, and at what time it reaches a given distance. A `Profile` is a short list of phases
of constant acceleration starting from the vehicle's current distance and speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Phase:
    t0: float
    s0: float
    v0: float
    accel: float
    duration: float

    def s(self, t: float) -> float:
        dt = t - self.t0
        return self.s0 + self.v0 * dt + 0.5 * self.accel * dt * dt

    def v(self, t: float) -> float:
        return self.v0 + self.accel * (t - self.t0)

    @property
    def t1(self) -> float:
        return self.t0 + self.duration

    @property
    def s1(self) -> float:
        return self.s(self.t1)


@dataclass(frozen=True)
class Profile:
    """Motion from (t0, s0, v0) to a full stop at `target` (or standing still if phases empty)."""

    t0: float
    s0: float
    target: float
    phases: tuple[Phase, ...]

    @classmethod
    def stop_at(
        cls, t0: float, s0: float, v0: float, target: float, vmax: float, accel: float
    ) -> Profile:
        """Fastest motion that stops exactly at `target` within the speed and accel limits.

        If the vehicle cannot stop in time at `accel` (a target moved closer), it brakes harder:
        the scheduler never does that, but the profile must still be well defined.
        """
        distance = max(0.0, target - s0)
        if distance < 1e-9 and v0 < 1e-9:
            return cls(t0, s0, s0, ())
        if v0 * v0 / (2 * accel) >= distance:
            decel = v0 * v0 / (2 * distance) if distance > 1e-9 else accel
            duration = v0 / decel if decel > 0 else 0.0
            return cls(t0, s0, s0 + distance, (Phase(t0, s0, v0, -decel, duration),))
        peak = math.sqrt((2 * accel * distance + v0 * v0) / 2)
        phases: list[Phase] = []
        t, s, v = t0, s0, v0
        if peak > vmax:
            peak = vmax
        if peak > v:
            up = Phase(t, s, v, accel, (peak - v) / accel)
            phases.append(up)
            t, s, v = up.t1, up.s1, peak
        braking = v * v / (2 * accel)
        cruise = (s0 + distance) - s - braking
        if cruise > 1e-12:
            flat = Phase(t, s, v, 0.0, cruise / v)
            phases.append(flat)
            t, s = flat.t1, flat.s1
        phases.append(Phase(t, s, v, -accel, v / accel))
        return cls(t0, s0, s0 + distance, tuple(phases))

    @property
    def end_time(self) -> float:
        return self.phases[-1].t1 if self.phases else self.t0

    def _phase(self, t: float) -> Phase | None:
        for phase in self.phases:
            if t <= phase.t1:
                return phase
        return None

    def s(self, t: float) -> float:
        if t <= self.t0 or not self.phases:
            return self.s0
        phase = self._phase(t)
        return phase.s(t) if phase else self.target

    def v(self, t: float) -> float:
        if t <= self.t0 or not self.phases:
            return 0.0 if not self.phases else self.phases[0].v0
        phase = self._phase(t)
        return max(0.0, phase.v(t)) if phase else 0.0

    def time_at(self, s: float) -> float | None:
        """The first time the vehicle reaches distance `s`; None if it stops short of it."""
        if s <= self.s0 + 1e-12:
            return self.t0
        if s > self.target + 1e-9:
            return None
        for phase in self.phases:
            if s <= phase.s1 + 1e-9:
                return phase.t0 + _solve(phase, s)
        return self.end_time


def _solve(phase: Phase, s: float) -> float:
    """Time into `phase` at which it reaches `s` (the smallest non-negative root)."""
    d = s - phase.s0
    a, v = phase.accel, phase.v0
    if abs(a) < 1e-12:
        return d / v if v > 0 else 0.0
    disc = v * v + 2 * a * d
    root = (-v + math.sqrt(max(0.0, disc))) / a
    return min(max(0.0, root), phase.duration)
