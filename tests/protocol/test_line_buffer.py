"""Specification of line framing: partial lines, CRLF, oversize lines, bad UTF-8."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from protocol import LineBuffer, ProtocolError


def _codes(items: list[str | ProtocolError]) -> list[str]:
    return [item.code if isinstance(item, ProtocolError) else item for item in items]


def test_partial_line_is_kept_until_its_lf_arrives() -> None:
    buffer = LineBuffer()
    assert buffer.feed(b"PO") == []
    assert buffer.feed(b"SE 1 2 3 4\nACK") == ["POSE 1 2 3 4"]
    assert buffer.feed(b" 1\n") == ["ACK 1"]


def test_crlf_and_lf_both_end_a_line_and_blank_lines_are_kept_as_empty() -> None:
    assert LineBuffer().feed(b"ACK 1\r\n\r\nACK 2\n") == ["ACK 1", "", "ACK 2"]


def test_cr_split_from_its_lf_across_feeds_is_still_dropped() -> None:
    buffer = LineBuffer()
    assert buffer.feed(b"ACK 1\r") == []
    assert buffer.feed(b"\n") == ["ACK 1"]


def test_oversize_line_is_reported_once_then_discarded_up_to_the_next_lf() -> None:
    buffer = LineBuffer(max_len=10)
    first = buffer.feed(b"X" * 8)
    second = buffer.feed(b"X" * 8)
    third = buffer.feed(b"X" * 100 + b"\nACK 1\n")
    assert first == []
    assert _codes(second) == ["line-too-long"]
    assert third == ["ACK 1"]


def test_line_exactly_at_the_limit_passes_and_one_byte_more_does_not() -> None:
    buffer = LineBuffer(max_len=10)
    items = buffer.feed(b"A" * 10 + b"\r\n" + b"B" * 11 + b"\nok\n")
    assert _codes(items) == ["A" * 10, "line-too-long", "ok"]


def test_bytes_that_are_not_utf8_become_an_error_for_that_line_only() -> None:
    items = LineBuffer().feed(b"ACK \xc3\x28\nACK 2\n")
    assert _codes(items) == ["bad-encoding", "ACK 2"]


def test_close_returns_a_last_line_without_lf() -> None:
    buffer = LineBuffer()
    buffer.feed(b"BYE done")
    assert buffer.close() == ["BYE done"]
    assert buffer.close() == []


@given(st.lists(st.binary(max_size=40), max_size=20), st.integers(1, 50))
def test_chunking_does_not_change_the_lines(chunks: list[bytes], max_len: int) -> None:
    whole = LineBuffer(max_len)
    pieces = LineBuffer(max_len)
    data = b"".join(chunks)
    at_once = _codes(whole.feed(data) + whole.close())
    bit_by_bit = [item for chunk in chunks for item in pieces.feed(chunk)] + pieces.close()
    assert _codes(bit_by_bit) == at_once
