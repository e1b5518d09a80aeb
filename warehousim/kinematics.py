"""Exact 1-D motion along a track: accelerate, cruise, brake to a stop at a target distance.

WAREHOUSim is event-driven, so it needs closed forms instead of integration: where a vehicle is
at time t, and at what time it reaches a given distance. A `Profile` is a short list of phases
of constant acceleration starting from the vehicle's current distance and speed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

Cap = tuple[float, float, float]
"""(from, to, speed): a stretch of track driven at most at that speed."""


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
        cls,
        t0: float,
        s0: float,
        v0: float,
        target: float,
        vmax: float,
        accel: float,
        caps: Sequence[Cap] = (),
    ) -> Profile:
        """Fastest motion that stops exactly at `target` within the speed and accel limits
        (and the lower speed limits of `caps` on their stretches, such as arcs).

        If the vehicle cannot stop in time at `accel` (a target moved closer), it brakes harder:
        the scheduler never does that, but the profile must still be well defined.
        """
        distance = max(0.0, target - s0)
        if distance < 1e-9 and v0 < 1e-9:
            return cls(t0, s0, s0, ())
        inside = [c for c in caps if c[1] > s0 + 1e-9 and c[0] < s0 + distance - 1e-9]
        if inside and v0 * v0 / (2 * accel) < distance:
            return cls(
                t0, s0, s0 + distance, _capped(t0, s0, v0, s0 + distance, vmax, accel, inside)
            )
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


def _capped(
    t0: float, s0: float, v0: float, target: float, vmax: float, accel: float, caps: list[Cap]
) -> tuple[Phase, ...]:
    """Phases from (s0, v0) to rest at `target` under piecewise constant speed limits.

    The stretch is cut where a limit changes; a backward pass gives the fastest speed at each
    cut from which the rest can still be met, a forward pass what is reachable, and each piece
    is then a trapezoid between its two cut speeds (harder braking only where the start speed
    already is too high, as in `stop_at`).
    """
    cuts = sorted({s0, target, *(min(max(x, s0), target) for c in caps for x in c[:2])})
    limits = []
    for a, b in zip(cuts, cuts[1:], strict=False):
        mid = (a + b) / 2
        limits.append(min([vmax, *(v for lo, hi, v in caps if lo <= mid <= hi)]))
    n = len(limits)
    reach = [0.0] * (n + 1)  # fastest speed at each cut that still meets everything after it
    for j in range(n - 1, -1, -1):
        bound = limits[j] if j == 0 else min(limits[j], limits[j - 1])
        reach[j] = min(bound, math.sqrt(reach[j + 1] ** 2 + 2 * accel * (cuts[j + 1] - cuts[j])))
    phases: list[Phase] = []
    t, s, w = t0, s0, v0
    for j in range(n):
        length = cuts[j + 1] - cuts[j]
        if length <= 1e-12:
            continue
        if w * w - reach[j + 1] ** 2 > 2 * accel * length or w > limits[j] + 1e-9:
            out = min(reach[j + 1], w)
            decel = (w * w - out * out) / (2 * length)
            duration = 2 * length / (w + out)
            phases.append(Phase(t, s, w, -decel, duration))
            t, s, w = t + duration, cuts[j + 1], out
            continue
        out = min(reach[j + 1], math.sqrt(w * w + 2 * accel * length))
        peak = min(limits[j], math.sqrt((2 * accel * length + w * w + out * out) / 2))
        peak = max(peak, w, out)
        up = (peak * peak - w * w) / (2 * accel)
        down = (peak * peak - out * out) / (2 * accel)
        cruise = length - up - down
        if peak > w:
            phases.append(Phase(t, s, w, accel, (peak - w) / accel))
            t, s = phases[-1].t1, phases[-1].s1
        if cruise > 1e-12:
            phases.append(Phase(t, s, peak, 0.0, cruise / peak))
            t, s = phases[-1].t1, phases[-1].s1
        if peak > out:
            phases.append(Phase(t, s, peak, -accel, (peak - out) / accel))
            t = phases[-1].t1
        s, w = cuts[j + 1], out
    return tuple(phases)


def _solve(phase: Phase, s: float) -> float:
    """Time into `phase` at which it reaches `s` (the smallest non-negative root)."""
    d = s - phase.s0
    a, v = phase.accel, phase.v0
    if abs(a) < 1e-12:
        return d / v if v > 0 else 0.0
    disc = v * v + 2 * a * d
    root = (-v + math.sqrt(max(0.0, disc))) / a
    return min(max(0.0, root), phase.duration)
