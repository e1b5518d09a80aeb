"""Write a TruckOrder as the XML that `xml_reader` reads, e.g. to turn a REST body into a file."""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from warehouse.orders.model import TruckOrder
from warehouse.orders.xml_reader import ROOT


def order_to_xml(order: TruckOrder) -> bytes:
    """UTF-8 XML, one element per line; parsing it back gives an equal order."""
    order_id = f" id={quoteattr(order.id)}" if order.id is not None else ""
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<{ROOT} truck={quoteattr(order.truck)}{order_id}>",
    ]
    for stop in order.stops:
        lines.append("  <stop>")
        for pallet, count in stop.pallets.items():
            lines.append(f'    <pallet type={quoteattr(pallet)} count="{count}"/>')
        lines.append("  </stop>")
    lines.append(f"</{ROOT}>")
    return ("\n".join(lines) + "\n").encode("utf-8")
