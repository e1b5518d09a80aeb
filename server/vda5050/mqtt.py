"""The MQTT shell of VDA 5050 master control: one aiomqtt connection and no protocol logic.

It subscribes to every vehicle's `state`, `connection`, `factsheet` and `visualization` under
one interface name and hands each message to `on_message(topic, payload)` as it comes; a topic
that is not a VDA 5050 vehicle topic goes to `on_unreadable(topic, reason)`. `publish` stamps
an order or instant actions with the next headerId of its vehicle and topic and the wall-clock
time, and sends it to `<interface>/v2/<manufacturer>/<serial>/order|instantActions`.

QoS follows the specification's recommendation: 0 for orders and instant actions (a lost one
is covered by the next state, which shows what the vehicle has), 1 on the subscriptions so the
vehicles' retained `connection` messages arrive. When the broker goes away the link connects
again every `retry_s` seconds; `publish` raises `aiomqtt.MqttError` meanwhile. The callbacks
run on the link's task: an exception in one ends the link and is raised when it is closed.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Callable
from datetime import UTC, datetime
from types import TracebackType

import aiomqtt

from protocol.vda5050 import (
    DEFAULT_INTERFACE,
    DecodeError,
    Order,
    Outgoing,
    Topic,
    encode,
    parse_topic,
    stamped,
    subscriptions,
)
from protocol.vda5050.topics import AgvId

OnMessage = Callable[[Topic, bytes], None]
OnUnreadable = Callable[[str, str], None]


def _utc_now() -> datetime:
    return datetime.now(UTC)


class MqttLink:
    def __init__(
        self,
        host: str,
        port: int,
        on_message: OnMessage,
        *,
        interface: str = DEFAULT_INTERFACE,
        on_unreadable: OnUnreadable | None = None,
        identifier: str | None = None,
        retry_s: float = 1.0,
        clock: Callable[[], datetime] = _utc_now,
        instant_actions_alias: bool = False,
    ) -> None:
        """`instant_actions_alias`: write instant actions under both `actions` and
        `instantActions` (see `protocol.vda5050.encode`), for vda-5050-lib vehicles."""
        self.host, self.port, self.interface = host, port, interface
        self._on_message = on_message
        self._on_unreadable = on_unreadable or (lambda _topic, _reason: None)
        self._identifier = identifier
        self._retry_s = retry_s
        self._clock = clock
        self._alias = instant_actions_alias
        self._headers: dict[tuple[AgvId, str], int] = {}
        self._client: aiomqtt.Client | None = None
        self._connected = asyncio.Event()
        self._task: asyncio.Task[None] | None = None

    async def __aenter__(self) -> MqttLink:
        self._task = asyncio.create_task(self._run())
        wait = asyncio.create_task(self._connected.wait())
        await asyncio.wait((wait, self._task), return_when=asyncio.FIRST_COMPLETED)
        if not wait.done():
            wait.cancel()
            self._task.result()  # the run ended before connecting: raise why
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        assert self._task is not None
        self._task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await self._task

    @property
    def connected(self) -> bool:
        return self._connected.is_set()

    async def publish(self, message: Outgoing) -> None:
        """Send an order or instant actions to the vehicle it names."""
        client = self._client
        if client is None or not self._connected.is_set():
            raise aiomqtt.MqttError("not connected to the broker")
        agv = AgvId(message.manufacturer, message.serial_number)
        subtopic = "order" if isinstance(message, Order) else "instantActions"
        header_id = self._headers.get((agv, subtopic), -1) + 1
        self._headers[(agv, subtopic)] = header_id
        payload = encode(
            stamped(message, header_id, self._clock()), instant_actions_alias=self._alias
        )
        await client.publish(str(Topic(self.interface, agv, subtopic)), payload, qos=0)

    async def _run(self) -> None:
        first = True
        while True:
            try:
                async with aiomqtt.Client(
                    self.host, self.port, identifier=self._identifier
                ) as client:
                    for name in subscriptions(self.interface):
                        await client.subscribe(name, qos=1)
                    self._client = client
                    self._connected.set()
                    first = False
                    await self._pump(client)
            except aiomqtt.MqttError:
                if first:
                    raise
            finally:
                self._connected.clear()
                self._client = None
            await asyncio.sleep(self._retry_s)

    async def _pump(self, client: aiomqtt.Client) -> None:
        async for message in client.messages:
            name = str(message.topic)
            try:
                topic = parse_topic(name)
            except DecodeError as error:
                self._on_unreadable(name, error.reason)
                continue
            payload = message.payload
            if not isinstance(payload, bytes | bytearray):
                self._on_unreadable(name, "payload is not bytes")
                continue
            self._on_message(topic, bytes(payload))
