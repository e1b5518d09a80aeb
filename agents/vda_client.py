"""The VDA 5050 agent's asyncio shell: one MQTT connection (aiomqtt), a physics clock.

The vehicle logic is `agents.vda_vehicle.VdaVehicle` (sans-I/O); this module only moves
bytes and time. On connecting it leaves the broker a last will (`connection`
CONNECTIONBROKEN, retained), publishes `connection` ONLINE and its `factsheet` (both
retained, for a master control that subscribes later), and subscribes to its `order` and
`instantActions`. Every message received is handed to the vehicle and answered with a
`state`; the clock steps the physics in scaled real time
(`scale` simulated seconds per wall second: VDA 5050 has no WELCOME to carry the
supervisor's speed-up, so the agent is told it) and publishes a `state` on every event and at
least every `state_every_s` (wall) while driving, `idle_state_every_s` at rest. A clean stop
publishes OFFLINE before it disconnects. When the broker goes away the vehicle drives on to
the end of its base and the link connects again with exponential backoff.

As in the GoTo client, the physics pauses after an event for master control's answer (up to
`reply_wait_s` of wall time) and then catches up, so the round trip costs no simulated time.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from dataclasses import dataclass
from datetime import UTC, datetime

import aiomqtt

from agents.driver import VehicleDriver
from agents.pacing import Pacing
from agents.vda_factsheet import factsheet
from agents.vda_vehicle import VdaVehicle
from agents.vehicle import SimulatedVehicle
from protocol.vda5050 import DEFAULT_INTERFACE, AgvId, Connection, Message, Topic, encode, stamped
from warehouse.agv import Turns, VehicleTiming
from warehouse.floorplan import Floorplan

log = logging.getLogger("loadmaster.agent")


@dataclass(frozen=True)
class VdaAgentConfig:
    """Who the vehicle is, where the broker listens, where it starts, and its timing."""

    agv: AgvId
    host: str
    port: int
    start_node: str  # the node it stands at (its dock)
    start_pose: tuple[float, float, float]
    map_id: str
    interface: str = DEFAULT_INTERFACE
    scale: float = 1.0  # simulated seconds per wall second, as the supervisor's --speed
    tick_s: float = 0.02
    state_every_s: float = 0.2  # wall seconds between states while driving
    idle_state_every_s: float = 1.0  # at rest (the supervisor calls 5 s of silence lost)
    reply_wait_s: float = 0.1
    max_lag_s: float = 0.5
    backoff_min_s: float = 0.2
    backoff_max_s: float = 5.0
    turns: Turns = Turns.ARC  # junction bends: driven as arcs, or a stop and a spot turn


class VdaAgent:
    """A simulated AGV taking VDA 5050 orders over MQTT until `stop()`."""

    def __init__(self, config: VdaAgentConfig, floorplan: Floorplan) -> None:
        self._config = config
        vehicle = SimulatedVehicle(
            floorplan, config.start_pose, timing=VehicleTiming(turns=config.turns)
        )
        driver = VehicleDriver(vehicle, floorplan.stations)
        self.vehicle = VdaVehicle(config.agv, driver, config.map_id, config.start_node)
        self._client: aiomqtt.Client | None = None
        self._headers: dict[str, int] = {}
        self._stopping = asyncio.Event()
        self._received = asyncio.Event()
        self._pacing = Pacing(config.scale, config.max_lag_s, config.tick_s, 0.0, time.monotonic())
        self._state_at = -1e9

    def stop(self) -> None:
        """Ask `run()` to say OFFLINE and return."""
        self._stopping.set()

    async def run(self) -> None:
        """Connect, drive and reconnect until `stop()`."""
        clock = asyncio.create_task(self._clock())
        link = asyncio.create_task(self._connect_forever())
        stopping = asyncio.create_task(self._wait_stopping())
        try:
            await asyncio.wait({clock, link, stopping}, return_when=asyncio.FIRST_COMPLETED)
            for task in (clock, link):
                if task.done():
                    task.result()
            await self._say_offline()
            log.info(
                "physics fell behind the wall clock by %.1f simulated s", self._pacing.dropped_s
            )
        finally:
            for task in (clock, link, stopping):
                task.cancel()
            await asyncio.gather(clock, link, stopping, return_exceptions=True)

    async def _wait_stopping(self) -> None:
        await self._stopping.wait()

    # --- the link --------------------------------------------------------------------------
    def _topic(self, subtopic: str) -> str:
        return str(Topic(self._config.interface, self._config.agv, subtopic))

    def _stamp(self, subtopic: str, message: Message) -> bytes:
        header = self._headers.get(subtopic, -1) + 1
        self._headers[subtopic] = header
        return encode(stamped(message, header, datetime.now(UTC)))

    def _connection(self, state: str) -> bytes:
        agv = self._config.agv
        message = Connection.model_validate(
            {
                "headerId": 0,
                "timestamp": "",
                "version": "2.0.0",
                "manufacturer": agv.manufacturer,
                "serialNumber": agv.serial_number,
                "connectionState": state,
            }
        )
        return self._stamp("connection", message)

    async def _connect_forever(self) -> None:
        config = self._config
        backoff = config.backoff_min_s
        while True:
            try:
                await self._session()
            except aiomqtt.MqttError as error:
                log.info("broker %s:%s: %s", config.host, config.port, error)
            else:
                backoff = config.backoff_min_s
            await asyncio.sleep(backoff)
            backoff = min(backoff * 2, config.backoff_max_s)

    async def _session(self) -> None:
        config = self._config
        will = aiomqtt.Will(
            self._topic("connection"), self._connection("CONNECTIONBROKEN"), qos=1, retain=True
        )
        agv = config.agv
        async with aiomqtt.Client(
            config.host,
            config.port,
            identifier=f"{config.interface}-{agv.manufacturer}-{agv.serial_number}",
            will=will,
            keepalive=10,
        ) as client:
            for subtopic in ("order", "instantActions"):
                await client.subscribe(self._topic(subtopic), qos=0)
            await client.publish(
                self._topic("connection"), self._connection("ONLINE"), qos=1, retain=True
            )
            self._client = client
            try:
                await self._publish_factsheet()
                await self._publish_state()
                log.info("connected to the broker %s:%s", config.host, config.port)
                async for message in client.messages:
                    subtopic = str(message.topic).rsplit("/", 1)[-1]
                    payload = message.payload
                    data = bytes(payload) if isinstance(payload, bytes | bytearray) else b""
                    self.vehicle.receive(subtopic, data)
                    for error in self.vehicle.errors[-1:]:
                        log.debug("state error: %s", error.error_description)
                    self._received.set()
                    await self._publish_state()
                    if self.vehicle.factsheet_requested:
                        self.vehicle.factsheet_requested = False
                        await self._publish_factsheet()
            finally:
                self._client = None

    async def _say_offline(self) -> None:
        client = self._client
        if client is None:
            return
        with contextlib.suppress(aiomqtt.MqttError):
            await client.publish(
                self._topic("connection"), self._connection("OFFLINE"), qos=1, retain=True
            )

    async def _publish_state(self) -> None:
        client = self._client
        if client is None:
            return
        self._state_at = time.monotonic()
        with contextlib.suppress(aiomqtt.MqttError):
            await client.publish(
                self._topic("state"), self._stamp("state", self.vehicle.state()), qos=0
            )

    async def _publish_factsheet(self) -> None:
        client = self._client
        if client is not None:
            message = factsheet(self._config.agv)
            payload = self._stamp("factsheet", message)
            await client.publish(self._topic("factsheet"), payload, qos=1, retain=True)

    # --- the clock -------------------------------------------------------------------------
    async def _clock(self) -> None:
        """Step the physics in scaled real time; after an event wait briefly for an answer.

        Only once until the physics has caught up again: many events are never answered (a
        node without meaning to master control, driving stopped), and pauses one after the
        other would leave the physics further behind than `max_lag_s`, which drops time."""
        config = self._config
        catching_up = False
        while True:
            self._received.clear()
            events, behind = await self._tick()
            if events and not catching_up:
                catching_up = True
                with contextlib.suppress(TimeoutError):
                    async with asyncio.timeout(config.reply_wait_s):
                        await self._received.wait()
            elif not behind:
                catching_up = False
                await asyncio.sleep(config.tick_s)

    async def _tick(self) -> tuple[bool, bool]:
        """Advance the physics towards the wall clock: did something happen, and is the
        physics still behind (it stops at each event)?"""
        config = self._config
        vehicle = self.vehicle.driver.vehicle
        now = time.monotonic()
        target = self._pacing.target(vehicle.time, now)
        events = self.vehicle.advance(target)
        every = config.state_every_s if self.vehicle.driving else config.idle_state_every_s
        if events or now - self._state_at >= every:
            await self._publish_state()
        return events, vehicle.time < target - 1e-9


__all__ = ["VdaAgent", "VdaAgentConfig"]
