"""Hostile XML: entity expansion and external entities are refused at the DOCTYPE."""

from __future__ import annotations

import pytest

from warehouse.errors import OrderError
from warehouse.orders import parse_order_xml

BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE truck-order [
  <!ENTITY lol "lol">
  <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
  <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
  <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
  <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
  <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
  <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
  <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
  <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
  <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<truck-order truck="&lol9;"><stop><pallet type="A"/></stop></truck-order>
"""

EXTERNAL_ENTITY = b"""<?xml version="1.0"?>
<!DOCTYPE truck-order [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<truck-order truck="T"><stop><pallet type="&xxe;"/></stop></truck-order>
"""

EXTERNAL_DTD = b"""<?xml version="1.0"?>
<!DOCTYPE truck-order SYSTEM "file:///etc/passwd">
<truck-order truck="T"><stop><pallet type="A"/></stop></truck-order>
"""

PARAMETER_ENTITY = b"""<?xml version="1.0"?>
<!DOCTYPE truck-order [<!ENTITY % p SYSTEM "http://127.0.0.1:9/x.dtd"> %p;]>
<truck-order truck="T"><stop><pallet type="A"/></stop></truck-order>
"""


@pytest.mark.parametrize(
    "data",
    [BILLION_LAUGHS, EXTERNAL_ENTITY, EXTERNAL_DTD, PARAMETER_ENTITY],
    ids=["billion-laughs", "external-entity", "external-dtd", "parameter-entity"],
)
def test_documents_with_a_doctype_are_refused_with_a_clear_error(data: bytes) -> None:
    with pytest.raises(OrderError) as caught:
        parse_order_xml(data, "evil.xml")
    assert caught.value.where == "evil.xml:2"
    assert "DTDs and entity declarations are refused" in caught.value.what
    assert "root:" not in str(caught.value)


def test_undeclared_entity_reference_is_not_well_formed() -> None:
    data = b'<truck-order truck="&xxe;"><stop><pallet type="A"/></stop></truck-order>'
    with pytest.raises(OrderError, match="undefined entity"):
        parse_order_xml(data, "evil.xml")
