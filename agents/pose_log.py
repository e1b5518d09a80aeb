"""The agent's own record of where its body was: one JSON line per physics POSE.

Each line is `{"wall": unix seconds, "paced": unix seconds, "t": simulated seconds, "x", "y",
"theta", "load"}`: `wall` is when the physics computed the pose, `paced` when the agent's
pacing meant it to happen (they differ after a pause, when the physics catches up).
It is written by the agent process from its physics, never from anything the supervisor
believes, so a checker that reads several agents' logs (`bench.pose_log_check`) judges the
supervisor independently. Lines are written whole (line-buffered, append mode): a process
killed with SIGKILL leaves every line it wrote complete, and a restarted agent appends.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import TracebackType
from typing import TextIO

from protocol.messages import Pose


class PoseLog:
    """Appends POSEs to a file; `close()` (or a `with` block) ends it."""

    def __init__(self, path: Path) -> None:
        self._stream: TextIO = path.open("a", encoding="utf-8", buffering=1)

    def write(self, wall: float, pose: Pose, paced: float | None = None) -> None:
        """One line for `pose`, which the physics computed at unix time `wall`; `paced` is
        the unix time the agent's pacing meant it for (the physics may run late and catch
        up), when it differs."""
        record = {
            "wall": round(wall, 4),
            "paced": round(wall if paced is None else paced, 4),
            "t": round(pose.t, 3),
            "x": round(pose.x, 4),
            "y": round(pose.y, 4),
            "theta": round(pose.theta, 4),
            "load": pose.load,
        }
        self._stream.write(json.dumps(record) + "\n")

    def close(self) -> None:
        self._stream.close()

    def __enter__(self) -> PoseLog:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


__all__ = ["PoseLog"]
