"""VDA 5050 2.0.0 messages as frozen pydantic models, field names in Python style.

Each model maps to one MQTT subtopic; the JSON names are the camelCase aliases the
specification uses. Messages we send (`Order`, `InstantActions`) hold only what we fill in;
messages we receive (`State`, `Connection`, `Visualization`, `Factsheet`) are validated
strictly (no type coercion: "3" is not an integer) but tolerate fields they do not know, so a
2.1 vehicle's extra fields do not make its state unreadable.

`header_id` and `timestamp` of an outgoing message are left at 0 and "" by whoever builds it:
the MQTT shell stamps them when it publishes (`stamped`), since the header id counts messages
per topic actually sent and the timestamp is wall-clock time.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

VERSION = "2.0.0"
"""The protocol version we speak and write into every message."""

BlockingType = Literal["NONE", "SOFT", "HARD"]
ActionStatus = Literal["WAITING", "INITIALIZING", "RUNNING", "FINISHED", "FAILED"]
ConnectionState = Literal["ONLINE", "OFFLINE", "CONNECTIONBROKEN"]
OperatingMode = Literal["AUTOMATIC", "SEMIAUTOMATIC", "MANUAL", "SERVICE", "TEACHIN"]


class _Model(BaseModel):
    model_config = ConfigDict(
        alias_generator=to_camel, populate_by_name=True, strict=True, frozen=True
    )


class _Header(_Model):
    header_id: int = Field(ge=0)
    timestamp: str
    version: str
    manufacturer: str
    serial_number: str


class _OutgoingHeader(_Header):
    """Header of what we send: stamped on the way out, so it starts blank."""

    header_id: int = Field(default=0, ge=0)
    timestamp: str = ""
    version: str = VERSION


# --- shared parts ------------------------------------------------------------------------
class ActionParameter(_Model):
    key: str
    value: bool | float | str | list[Any] | dict[str, Any]


class Action(_Model):
    action_type: str
    action_id: str
    action_description: str | None = None
    blocking_type: BlockingType
    action_parameters: tuple[ActionParameter, ...] = ()


# --- order -------------------------------------------------------------------------------
class NodePosition(_Model):
    x: float
    y: float
    theta: float | None = Field(default=None, ge=-3.14159265359, le=3.14159265359)
    allowed_deviation_xy: float | None = Field(default=None, ge=0)
    allowed_deviation_theta: float | None = None
    map_id: str
    map_description: str | None = None


class Node(_Model):
    node_id: str
    sequence_id: int = Field(ge=0)
    node_description: str | None = None
    released: bool
    node_position: NodePosition | None = None
    actions: tuple[Action, ...] = ()


class ControlPoint(_Model):
    x: float
    y: float
    weight: float = Field(default=1.0, gt=0)


class Trajectory(_Model):
    """An edge's path as a NURBS curve (VDA 5050 6.7): `knot_vector` has one value in [0, 1]
    per control point plus degree + 1; a polyline is the NURBS of degree 1."""

    degree: int = Field(ge=1)
    knot_vector: tuple[float, ...]
    control_points: tuple[ControlPoint, ...]


class Edge(_Model):
    edge_id: str
    sequence_id: int = Field(ge=0)
    edge_description: str | None = None
    released: bool
    start_node_id: str
    end_node_id: str
    max_speed: float | None = None
    length: float | None = Field(default=None, ge=0)
    trajectory: Trajectory | None = None
    actions: tuple[Action, ...] = ()


class Order(_OutgoingHeader):
    order_id: str
    order_update_id: int = Field(ge=0)
    zone_set_id: str | None = None
    nodes: tuple[Node, ...]
    edges: tuple[Edge, ...]


class InstantActions(_OutgoingHeader):
    actions: tuple[Action, ...]


# --- state -------------------------------------------------------------------------------
class StateNodePosition(_Model):
    x: float
    y: float
    theta: float | None = None
    map_id: str


class NodeState(_Model):
    node_id: str
    sequence_id: int
    node_description: str | None = None
    node_position: StateNodePosition | None = None
    released: bool


class EdgeState(_Model):
    edge_id: str
    sequence_id: int
    edge_description: str | None = None
    released: bool
    trajectory: dict[str, Any] | None = None


class AgvPosition(_Model):
    x: float
    y: float
    theta: float
    map_id: str
    map_description: str | None = None
    position_initialized: bool
    localization_score: float | None = None
    deviation_range: float | None = None


class Velocity(_Model):
    vx: float | None = None
    vy: float | None = None
    omega: float | None = None


class ActionState(_Model):
    action_id: str
    action_type: str | None = None
    action_description: str | None = None
    action_status: ActionStatus
    result_description: str | None = None


class BatteryState(_Model):
    battery_charge: float
    battery_voltage: float | None = None
    battery_health: int | None = None
    charging: bool
    reach: int | None = None


class ErrorReference(_Model):
    reference_key: str
    reference_value: str


class Error(_Model):
    error_type: str
    error_references: tuple[ErrorReference, ...] = ()
    error_description: str | None = None
    error_level: Literal["WARNING", "FATAL"]


class InfoReference(_Model):
    reference_key: str
    reference_value: str


class Info(_Model):
    info_type: str
    info_references: tuple[InfoReference, ...] = ()
    info_description: str | None = None
    info_level: Literal["INFO", "DEBUG"]


class SafetyState(_Model):
    e_stop: Literal["AUTOACK", "MANUAL", "REMOTE", "NONE"]
    field_violation: bool


class State(_Header):
    order_id: str
    order_update_id: int
    zone_set_id: str | None = None
    last_node_id: str
    last_node_sequence_id: int
    driving: bool
    paused: bool | None = None
    new_base_request: bool | None = None
    distance_since_last_node: float | None = None
    operating_mode: OperatingMode
    node_states: tuple[NodeState, ...]
    edge_states: tuple[EdgeState, ...]
    agv_position: AgvPosition | None = None
    velocity: Velocity | None = None
    loads: tuple[dict[str, Any], ...] = ()
    action_states: tuple[ActionState, ...]
    battery_state: BatteryState
    errors: tuple[Error, ...]
    information: tuple[Info, ...] = ()
    safety_state: SafetyState


class Connection(_Header):
    connection_state: ConnectionState


class Visualization(_Header):
    agv_position: AgvPosition | None = None
    velocity: Velocity | None = None


class Factsheet(_Header):
    """Only the header is read: we keep the sections as the vehicle sent them."""

    type_specification: dict[str, Any] | None = None
    physical_parameters: dict[str, Any] | None = None
    protocol_limits: dict[str, Any] | None = None
    protocol_features: dict[str, Any] | None = None
    agv_geometry: dict[str, Any] | None = None
    load_specification: dict[str, Any] | None = None
    vehicle_config: dict[str, Any] | None = None


Outgoing = Order | InstantActions
Incoming = State | Connection | Visualization | Factsheet
Message = Outgoing | Incoming
