"""VDA 5050 master control: the core's grants as orders, vehicle states as core events.

Per vehicle, an `OrderBook` turns the core's outputs into orders and instant actions and a
`StateTracker` turns the vehicle's messages into core events; `MqttLink` carries them over
MQTT. All but `MqttLink` are pure. See protocol/VDA5050.md.
"""

from server.vda5050.layout import Layout, Waypoint
from server.vda5050.order_book import LOAD_PARAMETERS, LoadAction, Milestone, OrderBook, Route
from server.vda5050.tracker import Fault, StateTracker, Unreadable

__all__ = [
    "LOAD_PARAMETERS",
    "Fault",
    "Layout",
    "LoadAction",
    "Milestone",
    "OrderBook",
    "Route",
    "StateTracker",
    "Unreadable",
    "Waypoint",
]
