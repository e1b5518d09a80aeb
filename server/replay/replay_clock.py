"""The replay clock: play, pause, speed and seek over a run log's time span.

Time is computed from the wall clock when asked rather than ticked, so every request and every
event stream sees the same moment without a background task.
"""

from __future__ import annotations

import time
from typing import Any


class ReplayClock:
    """Replay time from the wall clock: t = t0 + (wall - wall0) * speed while playing."""

    def __init__(self, end_s: float, speed: float = 1.0) -> None:
        self.end_s = end_s
        self.speed = speed
        self.playing = True
        self.seeks = 0  # bumped on every jump, so streams know to resend a snapshot
        self._t0 = 0.0
        self._wall0 = time.monotonic()

    def now(self) -> float:
        t = self._t0 + (time.monotonic() - self._wall0) * self.speed if self.playing else self._t0
        return min(max(t, 0.0), self.end_s)

    def set(self, playing: bool | None, speed: float | None, t: float | None) -> None:
        """Change what is given (None keeps it); any jump in time bumps `seeks`."""
        current = self.now()
        if t is not None:
            current = min(max(t, 0.0), self.end_s)
            self.seeks += 1
        if playing is not None:
            self.playing = playing
        if speed is not None:
            self.speed = speed
        if self.playing and current >= self.end_s and t is None and playing:
            current = 0.0  # play pressed at the end starts over
            self.seeks += 1
        self._t0, self._wall0 = current, time.monotonic()

    def as_json(self) -> dict[str, Any]:
        return {
            "mode": "replay",
            "t": round(self.now(), 3),
            "end_s": self.end_s,
            "playing": self.playing,
            "speed": self.speed,
        }
