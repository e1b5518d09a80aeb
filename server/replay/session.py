"""One replay session: a run log, its clock and the state folded up to the clock's time.

Folding is incremental (`LogFold`): moving forward applies only the records that came due since
the last call, and only a rewind refolds from the start, so polling endpoints stay cheap. The
endpoints share the session's fold; each event stream folds on its own, record time by record
time, so that it sees every state the log passes through.
"""

from __future__ import annotations

import bisect
from typing import Any

from runrecord.reader import RunLog
from runrecord.views import ReplayState
from server.replay.clock import ReplayClock
from warehouse.model import Warehouse


class LogFold:
    """A log folded up to some time; the same state is advanced until a rewind refolds it."""

    def __init__(self, log: RunLog, warehouse: Warehouse) -> None:
        self.log = log
        self.warehouse = warehouse
        self.times = [r.t for r in log.records]
        self._state = self._fresh()
        self._applied = 0

    def due(self, t: float) -> int:
        """How many records have t' <= t."""
        return bisect.bisect_right(self.times, t)

    def state_at(self, t: float) -> ReplayState:
        """The folded state at `t`; the same object is advanced and returned until a rewind."""
        target = self.due(t)
        if target < self._applied or t < self._state.now:
            self._state, self._applied = self._fresh(), 0
        for record in self.log.records[self._applied : target]:
            self._state.apply(record)
        self._applied = target
        self._state.advance(t)
        return self._state

    def _fresh(self) -> ReplayState:
        return ReplayState(self.warehouse, str(self.log.path))


class Replay(LogFold):
    """One log, one clock, and the folded state at the clock's time the endpoints report."""

    def __init__(self, log: RunLog, warehouse: Warehouse, floorplan: dict[str, Any]) -> None:
        super().__init__(log, warehouse)
        self.floorplan = floorplan
        self.clock = ReplayClock(log.end_s)
