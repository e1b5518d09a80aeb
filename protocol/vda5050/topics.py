"""MQTT topic names of VDA 5050: `<interface>/<major version>/<manufacturer>/<serial>/<topic>`.

A vehicle is named by its manufacturer and serial number; both become topic levels, so they
must not contain MQTT's separators or wildcards (`/`, `+`, `#`).
"""

from __future__ import annotations

from dataclasses import dataclass

from protocol.vda5050.errors import DecodeError

MAJOR = "v2"
"""The topic's version level for VDA 5050 2.x."""

DEFAULT_INTERFACE = "uagv"

TO_VEHICLE = ("order", "instantActions")
FROM_VEHICLE = ("state", "connection", "factsheet", "visualization")

_FORBIDDEN = ("/", "+", "#")


@dataclass(frozen=True)
class AgvId:
    manufacturer: str
    serial_number: str

    def __post_init__(self) -> None:
        for part in (self.manufacturer, self.serial_number):
            if not part or any(c in part for c in _FORBIDDEN):
                raise ValueError(f"{part!r} cannot be an MQTT topic level")


@dataclass(frozen=True)
class Topic:
    interface: str
    agv: AgvId
    subtopic: str

    def __str__(self) -> str:
        agv = self.agv
        return f"{self.interface}/{MAJOR}/{agv.manufacturer}/{agv.serial_number}/{self.subtopic}"


def subscriptions(interface: str = DEFAULT_INTERFACE) -> list[str]:
    """What master control subscribes to: every vehicle's messages, one filter per subtopic."""
    return [f"{interface}/{MAJOR}/+/+/{subtopic}" for subtopic in FROM_VEHICLE]


def parse_topic(name: str) -> Topic:
    """A received topic name; raises DecodeError if it is not a VDA 5050 2.x vehicle topic."""
    parts = name.split("/")
    if len(parts) != 5 or parts[1] != MAJOR:
        raise DecodeError(name, f"not a VDA 5050 {MAJOR} topic <interface>/{MAJOR}/<m>/<s>/<t>")
    interface, _, manufacturer, serial, subtopic = parts
    if subtopic not in FROM_VEHICLE + TO_VEHICLE:
        raise DecodeError(name, f"unknown subtopic {subtopic!r}")
    try:
        agv = AgvId(manufacturer, serial)
    except ValueError as error:
        raise DecodeError(name, str(error)) from None
    return Topic(interface, agv, subtopic)
