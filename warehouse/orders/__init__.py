"""Truck orders: read them (XML or JSON), check them against a map, plan their missions.

One order per truck, stops in delivery order; `plan_missions` groups the pallets in the order
the truck must be loaded (last stop first). The file format is documented in orders/README.md.
"""

from warehouse.orders.files import load_order_file, read_order_file
from warehouse.orders.json_reader import parse_order_json, read_order_json
from warehouse.orders.missions import Mission, find_truck, plan_missions
from warehouse.orders.model import MAX_BYTES, MAX_PALLETS, Stop, TruckOrder
from warehouse.orders.source import OrderSource, Place, SourcedOrder
from warehouse.orders.xml_reader import parse_order_xml, read_order_xml
from warehouse.orders.xml_writer import order_to_xml

__all__ = [
    "MAX_BYTES",
    "MAX_PALLETS",
    "Mission",
    "OrderSource",
    "Place",
    "SourcedOrder",
    "Stop",
    "TruckOrder",
    "find_truck",
    "load_order_file",
    "order_to_xml",
    "parse_order_json",
    "parse_order_xml",
    "plan_missions",
    "read_order_file",
    "read_order_json",
    "read_order_xml",
]
