"""The vehicle agent's asyncio shell: one TCP connection to the supervisor, a physics clock.

Two tasks share one `VehicleDriver`. The clock steps the simulated AGV in scaled real time
(every `tick_s` of wall time it advances `scale * tick_s` simulated seconds) and sends what the
driver reports, plus a POSE heartbeat when idle. The connection task connects, says HELLO,
waits for WELCOME, feeds received bytes to a `VehicleSide` session and hands its commands to the
driver; when the supervisor goes away it reconnects with exponential backoff. The vehicle's
physical state outlives connections: it drives on to the end of what was released and stops.

With a state file (`AgentConfig.state_path`) the agent writes its pose and load there about
twice a wall second, before every report to the supervisor (so a restarted agent is never
behind what the supervisor was told) and at exit; a restarted agent starts its body from that
file instead of the dock pose in WELCOME. With a pose log (`pose_log_path`) it appends every
physics POSE with its wall time (`agents.pose_log`), for checkers that trust no supervisor.

When a command finishes, the physics pauses until the supervisor's next command (or
`reply_wait_s`) and then catches up with the wall clock, so the round trip costs the vehicle
no simulated time: at 50x a 20 ms answer would otherwise be a second of braking.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path

from agents import state as agent_state
from agents.driver import VehicleDriver
from agents.pacing import Pacing
from agents.pose_log import PoseLog
from agents.vehicle import SimulatedVehicle
from protocol.messages import (
    BAD_TOKEN,
    BAD_VERSION,
    Bye,
    Contact,
    Done,
    Drop,
    Error,
    Fail,
    GoTo,
    Lift,
    Pose,
    Stop,
    VehicleMessage,
    Welcome,
)
from protocol.session import ProtocolViolation, VehicleSide
from warehouse.agv import Turns, VehicleTiming
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan

log = logging.getLogger("loadmaster.agent")

_FATAL_CODES = frozenset({BAD_TOKEN, BAD_VERSION})
_READ_CHUNK = 65536


@dataclass(frozen=True)
class AgentConfig:
    """Who the agent is, where its supervisor listens, and its timing (wall seconds)."""

    vehicle_id: str
    host: str
    port: int
    dock: str
    token: str | None = None
    tick_s: float = 0.02
    heartbeat_s: float = 0.5  # the protocol asks for a POSE at least every wall second idle
    backoff_min_s: float = 0.2
    backoff_max_s: float = 5.0
    connect_timeout_s: float = 5.0
    write_timeout_s: float = 5.0
    # Brake and reconnect after this much silence from the supervisor (wall seconds); the
    # supervisor PINGs every vehicle it has sent nothing to for 2 s, so only a dead or cut-off
    # supervisor is ever this quiet.
    lost_after_s: float = 5.0
    max_lag_s: float = 0.5  # wall seconds of physics the clock catches up at most
    reply_wait_s: float = 0.1  # physics pause after a DONE while the supervisor answers
    state_path: Path | None = None  # pose and load kept across a restart of the process
    state_every_s: float = 0.5  # wall seconds between state saves at rest
    pose_log_path: Path | None = None  # JSON lines, one per physics POSE
    turns: Turns = Turns.ARC  # junction bends: driven as arcs, or a stop and a spot turn


class AgentRefused(Exception):
    """The supervisor refused the vehicle for good (wrong token or protocol version)."""


class _Link:
    """One live, welcomed connection: its session and its writer."""

    def __init__(self, session: VehicleSide, writer: asyncio.StreamWriter) -> None:
        self.session = session
        self.writer = writer
        self.last_pose_at = time.monotonic()  # wall time of the last POSE, for heartbeats

    def send(self, messages: list[VehicleMessage]) -> None:
        if self.session.should_close:
            return
        for message in messages:
            self.session.send(message)
            if isinstance(message, Pose):
                self.last_pose_at = time.monotonic()
        self.flush()

    def flush(self) -> None:
        data = self.session.data_to_send()
        if data and not self.writer.is_closing():
            self.writer.write(data)


class Agent:
    """A simulated AGV that obeys a supervisor over the GoTo protocol until `stop()`."""

    def __init__(self, config: AgentConfig, floorplan: Floorplan) -> None:
        self._config = config
        self._floorplan = floorplan
        self._driver: VehicleDriver | None = None
        self._link: _Link | None = None
        self._pacing = Pacing(1.0, config.max_lag_s, config.tick_s, 0.0, time.monotonic())
        self._stopping = asyncio.Event()
        self._welcomed = asyncio.Event()
        self._commanded = asyncio.Event()  # set whenever a command arrives
        self._restored = agent_state.load(config.state_path) if config.state_path else None
        self._saved_at = -math.inf
        self._pose_log: PoseLog | None = None
        self._logged_wall = -math.inf

    @property
    def driver(self) -> VehicleDriver | None:
        """The vehicle's driver, once the first WELCOME has placed the vehicle."""
        return self._driver

    def stop(self) -> None:
        """Ask `run()` to say BYE and return."""
        self._stopping.set()

    async def run(self) -> None:
        """Connect, drive and reconnect until `stop()`; raises AgentRefused or MapError."""
        if self._config.pose_log_path is not None:
            self._pose_log = PoseLog(self._config.pose_log_path)
        clock = asyncio.create_task(self._clock())
        connection = asyncio.create_task(self._connect_forever())
        stopping = asyncio.create_task(self._wait_stopping())
        try:
            await asyncio.wait({clock, connection, stopping}, return_when=asyncio.FIRST_COMPLETED)
            for task in (clock, connection):
                if task.done():
                    task.result()
        finally:
            await self._say_bye()
            for task in (clock, connection, stopping):
                task.cancel()
            await asyncio.gather(clock, connection, stopping, return_exceptions=True)
            self._save_state()
            if self._pose_log is not None:
                self._pose_log.close()

    async def _wait_stopping(self) -> None:
        await self._stopping.wait()

    async def _say_bye(self) -> None:
        link, self._link = self._link, None
        if link is None:
            return
        try:
            link.send([Bye("shutting down")])
            async with asyncio.timeout(self._config.write_timeout_s):
                await link.writer.drain()
        except (OSError, TimeoutError, ValueError):
            pass
        finally:
            await _close(link.writer)

    async def _connect_forever(self) -> None:
        config = self._config
        backoff = config.backoff_min_s
        while True:
            try:
                welcomed = await self._connection()
            except (OSError, TimeoutError) as error:
                log.info("supervisor %s:%s unreachable: %s", config.host, config.port, error)
                welcomed = False
            if welcomed:
                backoff = config.backoff_min_s
            await asyncio.sleep(backoff)
            backoff = min(backoff * 2, config.backoff_max_s)

    async def _connection(self) -> bool:
        """One connection from connect to close; True if it got as far as WELCOME."""
        config = self._config
        async with asyncio.timeout(config.connect_timeout_s):
            reader, writer = await asyncio.open_connection(config.host, config.port)
        session = VehicleSide(
            config.vehicle_id,
            config.token,
            config.dock,
            lost_after=config.lost_after_s,
            now=time.monotonic(),
        )
        try:
            writer.write(session.hello())
            await writer.drain()
            welcomed = False
            while not session.should_close:
                # before WELCOME no clock watches the link: a supervisor that never answers
                # (or a link that went dark mid-handshake) must not hold the agent for ever
                async with asyncio.timeout(None if welcomed else config.lost_after_s):
                    data = await reader.read(_READ_CHUNK)
                for event in session.receive(data, time.monotonic()):
                    if isinstance(event, Welcome):
                        self._welcome(event, session, writer)
                        welcomed = True
                    else:
                        self._handle(event)
                if self._link is not None and self._link.session is session:
                    self._link.flush()
                elif not session.should_close:
                    writer.write(session.data_to_send())
            return welcomed
        finally:
            if self._link is not None and self._link.session is session:
                self._link = None
                log.info("connection to the supervisor closed")
            data = session.data_to_send()
            if data and not writer.is_closing():
                writer.write(data)
            await _close(writer)

    def _welcome(
        self, welcome: Welcome, session: VehicleSide, writer: asyncio.StreamWriter
    ) -> None:
        """Place the vehicle on the first WELCOME (where its state file says, if it has one);
        on later ones keep it where it is."""
        if self._driver is None:
            restored = self._restored
            pose = restored.pose if restored is not None else self._start_pose(welcome)
            load = restored.load if restored is not None else None
            vehicle = SimulatedVehicle(
                self._floorplan,
                pose,
                carrying=load is not None,
                timing=VehicleTiming(turns=self._config.turns),
            )
            self._driver = VehicleDriver(vehicle, self._floorplan.stations, load=load)
            self._record([self._driver.pose()], self._driver)
        else:
            self._driver.forget_commands()
        self._set_scale(welcome.scale)
        log.info("welcomed by the supervisor: scale %s, dock %s", welcome.scale, welcome.dock)
        self._link = _Link(session, writer)
        self._link.send([self._driver.pose(), self._driver.contact()])
        self._welcomed.set()

    def _start_pose(self, welcome: Welcome) -> tuple[float, float, float]:
        if welcome.x is not None and welcome.y is not None and welcome.theta is not None:
            return (welcome.x, welcome.y, welcome.theta)
        for station in self._floorplan.stations:
            if station.name == welcome.dock:
                return (station.x, station.y, 0.0)
        raise MapError(
            self._floorplan.source,
            f"dock {welcome.dock!r} from the supervisor's WELCOME is not a station of this map",
        )

    def _set_scale(self, scale: float) -> None:
        driver = self._driver
        sim_now = driver.vehicle.time if driver is not None else 0.0
        self._pacing.rebase(sim_now, time.monotonic(), scale)

    def _handle(self, event: object) -> None:
        match event:
            case GoTo() | Lift() | Drop() | Stop():
                if self._driver is not None:
                    log.debug("t=%.2f received %s", self._driver.vehicle.time, event)
                self._commanded.set()
                if self._driver is not None and self._link is not None:
                    self._link.send(self._driver.accept(event))
            case Error(code=code, text=text):
                log.warning("supervisor says ERROR %s %s", code, text)
                if code in _FATAL_CODES and self._link is None:
                    raise AgentRefused(f"supervisor refused {self._config.vehicle_id}: {text}")
            case Bye(reason=reason):
                log.info("supervisor said BYE %s", reason)
            case ProtocolViolation(error=error, line=line):
                log.warning("supervisor line %s broke the protocol: %s", line, error.detail)

    async def _clock(self) -> None:
        """Step the physics in scaled real time and keep the supervisor informed.

        After a tick that finished a command the physics waits (up to `reply_wait_s` of wall
        time) for the supervisor's next command and then catches up, so the supervisor's
        latency costs the vehicle no simulated time even at a large speed-up.
        """
        config = self._config
        await self._welcomed.wait()
        while True:
            if await self._tick():
                with contextlib.suppress(TimeoutError):
                    async with asyncio.timeout(config.reply_wait_s):
                        await self._commanded.wait()
            else:
                await asyncio.sleep(config.tick_s)

    async def _tick(self) -> bool:
        """Advance the physics to the wall clock and send; True if a command finished."""
        config = self._config
        driver = self._driver
        if driver is None:
            return False
        now = time.monotonic()
        target = self._pacing.target(driver.vehicle.time, now)
        computing = (time.time(), driver.vehicle.time)
        messages = driver.advance(target)
        finished = any(isinstance(m, Done | Fail) for m in messages)
        self._log(driver, messages)
        self._record(messages, driver, computing)
        link = self._link
        if link is None:
            return False
        if link.session.is_lost(now):
            log.warning("nothing heard from the supervisor: braking, reconnecting")
            driver.hold()
            link.writer.close()
            return False
        posed = any(isinstance(m, Pose) for m in messages)
        if not posed and now - link.last_pose_at >= config.heartbeat_s:
            messages.append(driver.pose())
        if finished:
            self._commanded.clear()
        await self._send(link, messages)
        return finished

    def _record(
        self,
        messages: list[VehicleMessage],
        driver: VehicleDriver,
        computing: tuple[float, float] | None = None,
    ) -> None:
        """Pose log and state file, before anything is sent.

        A POSE's `wall` is when the physics computed it: spread, by simulated time, over the
        `advance` call that began at unix time `computing[0]` with the vehicle at simulated
        time `computing[1]`. That is causal: after a pause for the supervisor's answer the
        physics catches up in one burst, and its poses are stamped after the answer came.
        `paced` is the wall time the pacing meant for them (the burst spread back over the
        pause), for checkers that want the agents' own time frame.
        """
        if self._pose_log is not None:
            now, latest = time.time(), driver.vehicle.time
            began, began_t = computing if computing is not None else (now, latest)
            span = latest - began_t
            for message in messages:
                if isinstance(message, Pose):
                    share = (message.t - began_t) / span if span > 0 else 1.0
                    wall = max(began + (now - began) * share, self._logged_wall)
                    paced = now - (latest - message.t) / self._pacing.scale
                    self._pose_log.write(wall, message, paced)
                    self._logged_wall = wall
        if messages or time.monotonic() - self._saved_at >= self._config.state_every_s:
            self._save_state()

    def _save_state(self) -> None:
        path, driver = self._config.state_path, self._driver
        if path is None or driver is None:
            return
        x, y, theta = driver.vehicle.pose
        agent_state.save(path, agent_state.AgentState(x, y, theta, driver.load))
        self._saved_at = time.monotonic()

    @staticmethod
    def _log(driver: VehicleDriver, messages: list[VehicleMessage]) -> None:
        for message in messages:
            if isinstance(message, Done | Fail):
                log.debug("t=%.2f %s", driver.vehicle.time, message)
            elif isinstance(message, Contact) and message.count:
                x, y, _ = driver.vehicle.pose
                log.warning("wall contact %d at (%.2f, %.2f)", message.count, x, y)

    async def _send(self, link: _Link, messages: list[VehicleMessage]) -> None:
        try:
            link.send(messages)
            async with asyncio.timeout(self._config.write_timeout_s):
                await link.writer.drain()
        except (OSError, TimeoutError) as error:
            log.warning("cannot write to the supervisor (%s): reconnecting", error)
            link.writer.close()


async def _close(writer: asyncio.StreamWriter) -> None:
    writer.close()
    with contextlib.suppress(OSError):
        await writer.wait_closed()


def parse_address(text: str) -> tuple[str, int]:
    """'HOST:PORT' (or '[v6]:PORT') -> (host, port); ValueError says what is wrong."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"supervisor address {text!r} is not HOST:PORT")
    return host.strip("[]"), int(port)


__all__ = ["Agent", "AgentConfig", "AgentRefused", "parse_address"]
