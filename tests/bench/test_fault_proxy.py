"""The fault proxy: forwards lines, goes dark without closing, resets, duplicates, reorders."""

from __future__ import annotations

import random
import socket
from collections.abc import Iterator

import pytest

from bench.fault_proxy import FaultProxy


@pytest.fixture
def link() -> Iterator[tuple[FaultProxy, socket.socket, socket.socket]]:
    """(proxy, vehicle end, supervisor end) of one connection through a proxy."""
    listener = socket.create_server(("127.0.0.1", 0))
    proxy = FaultProxy(listener.getsockname()[:2], random.Random(1))
    port = proxy.start()
    vehicle = socket.create_connection(("127.0.0.1", port), timeout=5)
    listener.settimeout(5)
    supervisor, _ = listener.accept()
    supervisor.settimeout(5)
    vehicle.sendall(b"HELLO agv-1 1\n")  # a round trip: the proxy holds both ends now
    assert _read_lines(supervisor, 1) == [b"HELLO agv-1 1"]
    yield proxy, vehicle, supervisor
    for each in (vehicle, supervisor, listener):
        each.close()
    proxy.stop()


def _read_lines(sock: socket.socket, count: int) -> list[bytes]:
    data = b""
    while data.count(b"\n") < count:
        chunk = sock.recv(4096)
        if not chunk:
            break
        data += chunk
    return data.splitlines()


def test_proxy_forwards_lines_both_ways(
    link: tuple[FaultProxy, socket.socket, socket.socket],
) -> None:
    _, vehicle, supervisor = link
    vehicle.sendall(b"POSE 0 1 1 0\nPOSE 1 1 1 0\n")
    assert _read_lines(supervisor, 2) == [b"POSE 0 1 1 0", b"POSE 1 1 1 0"]
    supervisor.sendall(b"WELCOME agv-1 1\n")
    assert _read_lines(vehicle, 1) == [b"WELCOME agv-1 1"]


def test_dark_proxy_holds_bytes_and_closes_until_the_light_returns(
    link: tuple[FaultProxy, socket.socket, socket.socket],
) -> None:
    proxy, vehicle, supervisor = link
    proxy.go_dark()
    vehicle.sendall(b"POSE 0 1 1 0\n")
    supervisor.settimeout(0.2)
    with pytest.raises(TimeoutError):
        supervisor.recv(4096)
    vehicle.shutdown(socket.SHUT_WR)  # the FIN is held too
    with pytest.raises(TimeoutError):
        supervisor.recv(4096)
    supervisor.settimeout(5)
    proxy.go_light()
    assert _read_lines(supervisor, 2) == [b"POSE 0 1 1 0"]  # then EOF


def test_dark_proxy_that_drops_resets_the_connection(
    link: tuple[FaultProxy, socket.socket, socket.socket],
) -> None:
    proxy, vehicle, supervisor = link
    proxy.go_dark()
    vehicle.sendall(b"POSE 0 1 1 0\n")
    proxy.go_light(drop=True)
    with pytest.raises(ConnectionResetError):
        while supervisor.recv(4096):  # the held POSE is discarded, never delivered
            pytest.fail("a byte came through a dropped connection")


def test_garbled_lines_come_twice_or_swapped_and_none_is_lost(
    link: tuple[FaultProxy, socket.socket, socket.socket],
) -> None:
    proxy, vehicle, supervisor = link
    proxy.garble(duplicate_p=0.3, reorder_p=0.3)
    sent = [f"POSE {i} 1 1 0".encode() for i in range(200)]
    vehicle.sendall(b"\n".join(sent) + b"\n")
    received = _read_lines(supervisor, 200)
    while len(set(received)) < len(sent):
        received += _read_lines(supervisor, 1)
    assert set(received) == set(sent)
    assert len(received) > len(sent)  # some came twice
    assert received != sorted(received, key=sent.index)  # some were swapped
