"""Read a truck order XML file safely, keeping the line of every element for error messages.

The format (documented in orders/README.md, schema orders/truck-order.xsd):
`<truck-order truck="Truck-2" id="S2-T2"><stop><pallet type="A" count="2"/></stop></truck-order>`.
Parsing goes through defusedxml's expat SAX driver with DTDs refused, so entity expansion
(billion laughs) and external entities (file:///etc/passwd) never happen: the document is
rejected at its DOCTYPE. The SAX locator gives each element's line, which ElementTree drops.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass, field
from xml.sax import SAXParseException
from xml.sax.handler import ContentHandler
from xml.sax.xmlreader import AttributesNSImpl, Locator

from defusedxml import DefusedXmlException
from defusedxml.expatreader import DefusedExpatParser

from warehouse.errors import OrderError
from warehouse.orders.model import MAX_BYTES, MAX_PALLETS, TruckOrder, count_problem, name_problem
from warehouse.orders.source import OrderSource, Place, SourcedOrder
from warehouse.orders.validation import order_from_data

ROOT = "truck-order"
XSI = "http://www.w3.org/2001/XMLSchema-instance"
_CHILD = {ROOT: "stop", "stop": "pallet"}
_ATTRIBUTES = {ROOT: ({"truck"}, {"id"}), "stop": (set(), set()), "pallet": ({"type"}, {"count"})}
_DIGITS = re.compile(r"[0-9]+")


@dataclass
class _Stop:
    line: int
    pallets: dict[str, int] = field(default_factory=dict)
    lines: dict[str, int] = field(default_factory=dict)


class _OrderHandler(ContentHandler):
    """Builds the order from SAX events, raising OrderError at the first problem."""

    def __init__(self, source: str) -> None:
        super().__init__()
        self.source = source
        self.locator: Locator | None = None
        self.open: list[str] = []
        self.root: dict[str, str] = {}
        self.root_line = 0
        self.stops: list[_Stop] = []
        self.total = 0

    # --- helpers ---------------------------------------------------------------------------
    @property
    def line(self) -> int:
        line = self.locator.getLineNumber() if self.locator is not None else None
        return line or 0

    def where(self, line: int | None = None) -> str:
        line = self.line if line is None else line
        return f"{self.source}:{line}" if line > 0 else self.source

    def error(self, what: str, line: int | None = None) -> OrderError:
        return OrderError(self.where(line), what)

    # --- SAX events ------------------------------------------------------------------------
    def setDocumentLocator(self, locator: Locator) -> None:  # noqa: N802 (SAX API name)
        self.locator = locator

    def startElementNS(  # noqa: N802 (SAX API name)
        self, name: tuple[str | None, str], qname: str | None, attrs: AttributesNSImpl
    ) -> None:
        uri, local = name
        parent = self.open[-1] if self.open else None
        if uri is not None:
            raise self.error(f"unknown element <{qname or local}>: truck orders use no namespace")
        if parent is None and local != ROOT:
            raise self.error(f"root element is <{local}>, expected <{ROOT}>")
        if parent is not None and local != _CHILD.get(parent):
            expected = f"expected <{_CHILD[parent]}>" if parent in _CHILD else "it has no children"
            raise self.error(f"unknown element <{local}> in <{parent}>, {expected}")
        values = self._attributes(local, attrs)
        if local == ROOT:
            self.root, self.root_line = values, self.line
        elif local == "stop":
            self.stops.append(_Stop(self.line))
        else:
            self._add_pallet(values)
        self.open.append(local)

    def endElementNS(  # noqa: N802 (SAX API name)
        self, name: tuple[str | None, str], qname: str | None
    ) -> None:
        local = self.open.pop()
        if local == "stop" and not self.stops[-1].pallets:
            raise self.error("a stop needs at least one <pallet>", self.stops[-1].line)
        if local == ROOT and not self.stops:
            raise self.error("an order needs at least one <stop>", self.root_line)

    def characters(self, content: str) -> None:
        text = content.strip()
        if text and self.open:
            raise self.error(f"unexpected text {text[:20]!r} in <{self.open[-1]}>")

    # --- element contents ------------------------------------------------------------------
    def _attributes(self, element: str, attrs: AttributesNSImpl) -> dict[str, str]:
        required, optional = _ATTRIBUTES[element]
        values: dict[str, str] = {}
        for (uri, local), value in attrs.items():
            if uri == XSI:
                continue
            if uri is not None or local not in required | optional:
                qname = attrs.getQNameByName((uri, local))
                raise self.error(f"unknown attribute {qname!r} on <{element}>")
            values[local] = value
        for missing in sorted(required - values.keys()):
            raise self.error(f"<{element}> needs a {missing!r} attribute")
        for key in ("truck", "id", "type"):
            if key in values:
                problem = name_problem(values[key], allow_slash=key == "truck")
                if problem is not None:
                    raise self.error(f"attribute {key!r} {problem}")
        return values

    def _add_pallet(self, values: dict[str, str]) -> None:
        stop = self.stops[-1]
        pallet = values["type"]
        count = self._count(values.get("count", "1"))
        for seen in stop.pallets:
            if seen.casefold() == pallet.casefold():
                raise self.error(
                    f"pallet type {pallet!r} is listed twice in this stop "
                    f"(first on line {stop.lines[seen]})"
                )
        self.total += count
        if self.total > MAX_PALLETS:
            raise self.error(f"the order asks for more than {MAX_PALLETS} pallets")
        stop.pallets[pallet] = count
        stop.lines[pallet] = self.line

    def _count(self, value: str) -> int:
        """The count attribute; its digits are bounded before int(), which refuses more than
        4300 of them (leading zeros included) with a bare ValueError."""
        text = value.strip()
        shown = repr(text[:20]) + ("..." if len(text) > 20 else "")
        if not _DIGITS.fullmatch(text):
            raise self.error(f"count {shown}: count must be a positive integer")
        digits = text.lstrip("0")
        if len(digits) > len(str(MAX_PALLETS)):
            raise self.error(f"count {shown}: count must be at most {MAX_PALLETS}")
        count = int(digits or "0")
        problem = count_problem(count)
        if problem is not None:
            raise self.error(f"count {shown}: {problem}")
        return count

    # --- result ----------------------------------------------------------------------------
    def result(self) -> SourcedOrder:
        data = {
            "id": self.root.get("id"),
            "truck": self.root["truck"],
            "stops": [{"pallets": stop.pallets} for stop in self.stops],
        }
        order: TruckOrder = order_from_data(data, self.where(self.root_line))
        pallets = {
            (i, pallet): Place(self.where(line), f"stop {i + 1}")
            for i, stop in enumerate(self.stops)
            for pallet, line in stop.lines.items()
        }
        return SourcedOrder(order, OrderSource(Place(self.where(self.root_line)), pallets))


def read_order_xml(data: bytes, source: str) -> SourcedOrder:
    """Parse one truck order and remember the line of each part, for map checks later."""
    if len(data) > MAX_BYTES:
        raise OrderError(source, f"the file has {len(data)} bytes, at most {MAX_BYTES} allowed")
    handler = _OrderHandler(source)
    parser = DefusedExpatParser(namespaceHandling=1, forbid_dtd=True)
    parser.setContentHandler(handler)
    try:
        parser.parse(io.BytesIO(data))
    except SAXParseException as error:
        where = f"{source}:{error.getLineNumber() or 1}"
        column = (error.getColumnNumber() or 0) + 1
        what = f"not well-formed XML (column {column}): {error.getMessage()}"
        raise OrderError(where, what) from None
    except DefusedXmlException:
        raise handler.error(
            "DTDs and entity declarations are refused (they allow entity expansion attacks "
            "and reading local files); remove the <!DOCTYPE ...>"
        ) from None
    except (LookupError, ValueError) as error:
        # pyexpat hands an encoding it lacks to Python's codecs, which fail this way for an
        # unknown name, a multi-byte or non-text codec (utf-7, shift_jis, rot13, idna, ...).
        raise OrderError(source, f"unsupported character encoding: {error}") from None
    return handler.result()


def parse_order_xml(data: bytes, source: str) -> TruckOrder:
    """Parse one truck order XML document; `source` names it in error messages."""
    return read_order_xml(data, source).order
