"""Input errors are one printable line, whatever a file or a library put in the message."""

from __future__ import annotations

from warehouse.errors import MapError, OrderError, printable


def test_unprintable_characters_are_escaped_and_others_kept() -> None:
    assert printable("Dock-1 é 🚚") == "Dock-1 é 🚚"
    assert printable("a\tb\nc\x00d\u2028e\ud800") == "a\\tb\\nc\\x00d\\u2028e\\ud800"


def test_where_what_and_the_message_are_one_printable_line() -> None:
    error = MapError("plan\n.mif", "GDAL: Win\tdowsCyrillic")
    assert (error.where, error.what) == ("plan\\n.mif", "GDAL: Win\\tdowsCyrillic")
    assert str(error) == "plan\\n.mif: GDAL: Win\\tdowsCyrillic"
    assert str(OrderError("o.json", "ok")) == "o.json: ok"
