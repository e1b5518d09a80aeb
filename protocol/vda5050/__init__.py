"""VDA 5050 2.0 (MQTT + JSON) messages, codec and topic names, sans-I/O.

The translation between these messages and the supervisor core lives in `server.vda5050`;
the reference for people is VDA5050.md in `protocol/`.
"""

from protocol.vda5050.codec import MAX_PAYLOAD, decode, encode, stamped
from protocol.vda5050.errors import DecodeError
from protocol.vda5050.messages import (
    VERSION,
    Action,
    ActionParameter,
    ActionState,
    Connection,
    ControlPoint,
    Edge,
    Factsheet,
    Incoming,
    InstantActions,
    Message,
    Node,
    NodePosition,
    Order,
    Outgoing,
    State,
    Trajectory,
    Visualization,
)
from protocol.vda5050.topics import (
    DEFAULT_INTERFACE,
    FROM_VEHICLE,
    MAJOR,
    TO_VEHICLE,
    AgvId,
    Topic,
    parse_topic,
    subscriptions,
)

__all__ = [
    "DEFAULT_INTERFACE",
    "FROM_VEHICLE",
    "MAJOR",
    "MAX_PAYLOAD",
    "TO_VEHICLE",
    "VERSION",
    "Action",
    "ActionParameter",
    "ActionState",
    "AgvId",
    "Connection",
    "ControlPoint",
    "DecodeError",
    "Edge",
    "Factsheet",
    "Incoming",
    "InstantActions",
    "Message",
    "Node",
    "NodePosition",
    "Order",
    "Outgoing",
    "State",
    "Topic",
    "Trajectory",
    "Visualization",
    "decode",
    "encode",
    "parse_topic",
    "stamped",
    "subscriptions",
]
