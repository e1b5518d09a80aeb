"""`loadmaster replay RUN.jsonl`: the live page, fed from a run log instead of a fleet.

The log is the one WAREHOUSim (or the live service) writes: a header line, then records
`{"t", "event"|"output"|"poses", ...}` and possibly a closing `{"t", "result"}`. A replay clock
(play, pause, speed, seek) picks the time; `ReplayState` folds every record up to that time
into what the live service's endpoints report (vehicles, orders, Table III status), and
`/events` streams the vehicle views the records change as they come due, with the records, as
the live service does. On connect and after a seek the stream first sends a `snapshot` record
so the page can start over from the folded state.

The run record reads the log (`runrecord.reader`) and folds it (`runrecord.views`); here
`maps` loads the map its header names, `clock` keeps replay time, `session` ties the three
together, `stream` and `app` serve them, and `command` is the CLI entry point
(`loadmaster.cli` calls `run`).
"""

from server.replay.app import ReplayControl, build_app
from server.replay.clock import ReplayClock
from server.replay.command import run
from server.replay.maps import load_replay_map
from server.replay.session import Replay

__all__ = [
    "Replay",
    "ReplayClock",
    "ReplayControl",
    "build_app",
    "load_replay_map",
    "run",
]
