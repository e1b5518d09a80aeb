"""What the live service decides and sees, told once to every observer that keeps a record.

The service reports each core event, each core output and each fact its shells observe (poses,
alarms, safety encounters, halts) to one `Recorder`; observers pick what they need: the run log
writes JSON lines in WAREHOUSim's shapes, the event hub streams them, the view feed streams the
vehicle views they changed (what the web page shows), telemetry counts for /metrics. None of
them decides anything, and the service knows none of them.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Protocol, TextIO

from runrecord.schema import Family
from runrecord.writer import RecordWriter
from server.core import commands as cmd
from server.core import events as ev
from server.core.records import event_record, fields_of, output_record
from server.hub import GONE, VIEW, EventHub, SentViews
from server.telemetry import Telemetry


class Note(StrEnum):
    """Facts a shell observed, as opposed to what the core decided."""

    POSE = "pose"  # one vehicle's latest pose, for the live page (droppable)
    POSES = "poses"  # every vehicle's pose, a few times a second, for the run log
    ALARM = "alarm"  # a vehicle misplaced, lost in recovery, or two footprints too close
    ENCOUNTER = "safety"  # the safety monitor's finding: an overlap or a near miss
    LANE = "lane"  # reported poses break a lane's capacity or direction
    FAIL = "fail"  # a vehicle could not do a command
    PROTOCOL_ERROR = "protocol_error"
    HALTED = "halted"
    RESUMED = "resumed"


class Observer(Protocol):
    def event(self, event: ev.Event, record: dict[str, Any]) -> None: ...

    def output(self, output: cmd.Output, record: dict[str, Any]) -> None: ...

    def note(self, note: Note, record: dict[str, Any]) -> None: ...


@dataclass
class Recorder:
    observers: list[Observer] = field(default_factory=list)

    def event(self, event: ev.Event) -> None:
        record = event_record(event.time, event)
        for observer in self.observers:
            observer.event(event, record)

    def output(self, t: float, output: cmd.Output) -> None:
        record = output_record(t, output)
        for observer in self.observers:
            observer.output(output, record)

    def note(self, note: Note, t: float, **fields: Any) -> None:
        record = {"t": round(t, 3), **fields}
        for observer in self.observers:
            observer.note(note, record)


class RunLogWriter:
    """The --log file: core events and outputs, poses and safety findings, written by the run
    record's writer (`runrecord.writer`), as WAREHOUSim writes its log."""

    def __init__(self, stream: TextIO) -> None:
        self._writer = RecordWriter(stream)

    def event(self, event: ev.Event, record: dict[str, Any]) -> None:
        self._writer.record(record)

    def output(self, output: cmd.Output, record: dict[str, Any]) -> None:
        self._writer.record(record)

    def note(self, note: Note, record: dict[str, Any]) -> None:
        if note is Note.POSES:
            self._writer.record(record)
        elif note in (Note.ENCOUNTER, Note.LANE, Note.ALARM, Note.HALTED, Note.RESUMED):
            self._writer.record({**record, Family.NOTE: str(note)})


@dataclass
class HubFeed:
    """The event stream's records: core events and outputs, poses and notes, as they happen
    (the page draws the poses; what it shows of each vehicle comes from `ViewFeed`)."""

    hub: EventHub
    _QUIET = (ev.Tick, ev.OrderAdded)

    def event(self, event: ev.Event, record: dict[str, Any]) -> None:
        if not isinstance(event, self._QUIET):
            self.hub.publish({"type": record["event"], **record})

    def output(self, output: cmd.Output, record: dict[str, Any]) -> None:
        self.hub.publish({"type": type(output).__name__, "t": record["t"], **fields_of(output)})

    def note(self, note: Note, record: dict[str, Any]) -> None:
        if note is Note.POSES:
            return
        self.hub.publish({"type": str(note), **record}, droppable=note is Note.POSE)


@dataclass
class ViewFeed:
    """The live page's vehicle views: after the core's events and outputs (and what the service
    did about them) each vehicle whose view changed, so the page folds nothing itself.

    `views` builds every known vehicle's view now (`server.status.vehicle_views`), `now` is
    the service's time to stamp them with. They are compared when the current step is over (on
    the loop's next turn: a step's grants are executed after its outputs are recorded), so a
    burst of events costs one comparison and the stream carries each state a reader of
    `/vehicles` could have seen after a core step (a link that opens or closes without one
    shows with the vehicle's next step).
    """

    hub: EventHub
    views: Callable[[], list[dict[str, Any]]]
    now: Callable[[], float]
    _sent: SentViews = field(default_factory=SentViews)
    _due: bool = False

    def event(self, event: ev.Event, record: dict[str, Any]) -> None:
        self._schedule()

    def output(self, output: cmd.Output, record: dict[str, Any]) -> None:
        self._schedule()

    def note(self, note: Note, record: dict[str, Any]) -> None:
        pass

    def _schedule(self) -> None:
        if not self._due and self.hub.clients:
            self._due = True
            asyncio.get_running_loop().call_soon(self.publish)

    def publish(self) -> list[dict[str, Any]]:
        """Send each view that changed since it was last sent (and the vehicles gone); return
        every view, the snapshot a new client starts from."""
        self._due = False
        views = self.views()
        t = round(self.now(), 3)
        fresh, gone = self._sent.changed(views)
        for view in fresh:
            self.hub.publish({"type": VIEW, "t": t, VIEW: view})
        for vehicle in gone:
            self.hub.publish({"type": GONE, "t": t, GONE: vehicle})
        return views


@dataclass
class TelemetryFeed:
    """Counters for /metrics."""

    telemetry: Telemetry

    def event(self, event: ev.Event, record: dict[str, Any]) -> None:
        pass

    def output(self, output: cmd.Output, record: dict[str, Any]) -> None:
        if isinstance(output, cmd.Delivered):
            self.telemetry.pallets_delivered.inc()
        elif isinstance(output, cmd.Hold):
            self.telemetry.holds.inc()

    def note(self, note: Note, record: dict[str, Any]) -> None:
        t = self.telemetry
        if note is Note.ALARM:
            t.alarms.inc()
        elif note is Note.PROTOCOL_ERROR:
            t.protocol_errors.inc()
        elif note is Note.ENCOUNTER:
            (t.overlaps if record["severity"] == "overlap" else t.near_misses).inc()
        elif note is Note.LANE:
            t.lane_violations.inc()
