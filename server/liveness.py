"""Vehicle liveness: when each vehicle was last heard, and which have gone silent (sans-I/O).

Each vehicle adapter hears its vehicles its own way (GoTo lines, VDA 5050 state and connection
messages), but the rule is one: a vehicle silent for `lost_after_s` wall seconds is lost. The
adapters report what they hear here and ask `silent(wall)` on the service's housekeeping beat.
"""

from __future__ import annotations


class Liveness:
    def __init__(self, lost_after_s: float) -> None:
        self.lost_after_s = lost_after_s
        self.heard_at: dict[str, float] = {}  # vehicle -> wall time it was last heard

    def heard(self, vehicle: str, wall: float) -> None:
        self.heard_at[vehicle] = wall

    def forget(self, vehicle: str) -> None:
        """A vehicle that never joined the fleet: its silence means nothing."""
        self.heard_at.pop(vehicle, None)

    def silent(self, wall: float) -> list[str]:
        """The vehicles not heard for `lost_after_s` by `wall`."""
        return [v for v, at in self.heard_at.items() if wall - at >= self.lost_after_s]
