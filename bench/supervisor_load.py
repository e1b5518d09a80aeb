"""Load on the live supervisor: 200 vehicle connections on loopback, POSE at 10 Hz, ~10 s.

Run `python -m bench.supervisor_load [--vehicles 200] [--seconds 10]`; prints JSON. The
supervisor runs in a child process (this script with `--serve`), so its CPU time and resident
memory are its own (read from /proc). The map is synthetic (`docked_grid`): a square grid of
intersections with two docks hung off each, so every vehicle registers with its own dock (the
real maps have far fewer docks), four loading stations and two trucks. The vehicles are
scripted: they jump to each GOTO's end and answer DONE at once, LIFT/DROP too. Latency is the
wall time from a vehicle's DONE to the next command line it receives, counted when that comes
within 1 s (DONEs that release nothing, such as a cleared node, have no reply).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from warehouse.model import Lane, Node, NodeKind, Warehouse


def docked_grid(docks: int) -> Warehouse:
    """A square grid of intersections 6 m apart (lanes of capacity 4) with up to two docks
    hung off every intersection, loading stations on the west side and trucks on the east."""
    side = max(3, math.ceil(math.sqrt(docks / 2)))
    nodes: dict[str, Node] = {}
    lanes: dict[str, Lane] = {}

    def join(a: str, b: str, capacity: int = 1) -> None:
        lane_id = f"l{len(lanes) + 1}"
        geometry = (nodes[a].position, nodes[b].position)
        lanes[lane_id] = Lane(lane_id, a, b, geometry, capacity)

    def add(node: Node, anchor: str | None = None) -> None:
        nodes[node.id] = node
        if anchor is not None:
            join(anchor, node.id)

    for c in range(side):
        for r in range(side):
            add(Node(f"n{c}_{r}", NodeKind.INTERSECTION, 6.0 * c, 6.0 * r))
    for c in range(side):
        for r in range(side):
            for neighbour in (f"n{c - 1}_{r}" if c else None, f"n{c}_{r - 1}" if r else None):
                if neighbour is not None:
                    join(neighbour, f"n{c}_{r}", 4)
    for i in range(docks):
        anchor = nodes[f"n{(i // 2) % side}_{(i // 2) // side}"]
        dx = 2.0 if i % 2 == 0 else -2.0
        dock = Node(f"Dock-{i + 1}", NodeKind.DOCK, anchor.x + dx, anchor.y + 2.0)
        add(dock, anchor.id)
    for k, pallet in enumerate("ABCD"):
        row = k * (side - 1) // 3
        add(
            Node(f"Loading-{pallet}", NodeKind.LOADING, -3.0, 6.0 * row, pallet=pallet), f"n0_{row}"
        )
    for k in (1, 2):
        row = (k - 1) * (side - 1)
        x = 6.0 * (side - 1) + 3.0
        add(Node(f"Truck-{k}", NodeKind.UNLOADING, x, 6.0 * row), f"n{side - 1}_{row}")
    return Warehouse(nodes, lanes, name=f"docked-grid-{docks}")


async def _serve(vehicles: int, db: Path) -> None:
    import uvicorn

    from server.api import create_app
    from server.core.config import SupervisorConfig
    from server.core.settings import LiveSettings
    from server.runtime import Service, ServiceSettings
    from server.store import Store

    warehouse = docked_grid(vehicles)
    settings = ServiceSettings(
        LiveSettings(speed=20.0, lost_after_s=30.0), SupervisorConfig(planner="munkres")
    )
    app = create_app(lambda: Service(warehouse, None, Store(db), settings), "127.0.0.1", 0)
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning"))
    task = asyncio.create_task(server.serve())
    while not server.started:
        await asyncio.sleep(0.02)
    http = server.servers[0].sockets[0].getsockname()[1]
    print(json.dumps({"http": http, "tcp": app.state.fleet.address[1]}), flush=True)
    await task


class Client:
    def __init__(self, index: int, latencies: list[float]) -> None:
        self.id, self.latencies = f"agv-{index}", latencies
        self.x = self.y = 0.0
        self.t, self.done_at = 0.0, None  # type: float, float | None
        self.sent = 0

    async def run(self, port: int, until: float) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        writer.write(f"HELLO {self.id} 1\n".encode())
        welcome = (await reader.readline()).decode().split()
        fields = dict(f.split("=", 1) for f in welcome if "=" in f)
        self.x, self.y = float(fields.get("x", 0)), float(fields.get("y", 0))
        poser = asyncio.create_task(self._poses(writer, until))
        try:
            while time.monotonic() < until:
                try:
                    line = await asyncio.wait_for(reader.readline(), until - time.monotonic())
                except TimeoutError:
                    break
                if not line:
                    break
                self._answer(line.decode().split(), writer)
                await writer.drain()
        finally:
            poser.cancel()
            writer.close()
            await asyncio.gather(poser, return_exceptions=True)

    def _answer(self, words: list[str], writer: asyncio.StreamWriter) -> None:
        if not words:
            return
        verb, rest = words[0], words[1:]
        if verb in ("GOTO", "LIFT", "DROP"):
            if self.done_at is not None and time.monotonic() - self.done_at < 1.0:
                self.latencies.append(time.monotonic() - self.done_at)
            if verb == "GOTO":
                self.x, self.y = (float(c) for c in [p for p in rest if "," in p][-1].split(","))
            writer.write(f"ACK {rest[0]}\nDONE {rest[0]}\n".encode())
            self.done_at = time.monotonic()
        elif verb == "PING":
            writer.write(f"PONG {rest[0]}\n".encode())

    async def _poses(self, writer: asyncio.StreamWriter, until: float) -> None:
        while time.monotonic() < until:
            self.t += 0.1
            writer.write(f"POSE {self.t:.1f} {self.x:.3f} {self.y:.3f} 0\n".encode())
            self.sent += 1
            await asyncio.sleep(0.1)


def _proc(pid: int) -> tuple[float, int]:
    """(CPU seconds, resident bytes) of a process, from /proc."""
    stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    ticks = os.sysconf("SC_CLK_TCK")
    rss_pages = int(Path(f"/proc/{pid}/statm").read_text().split()[1])
    return (int(stat[11]) + int(stat[12])) / ticks, rss_pages * os.sysconf("SC_PAGE_SIZE")


async def _drive(vehicles: int, seconds: float, pallets: int) -> dict[str, object]:
    import httpx

    with tempfile.TemporaryDirectory() as tmp:
        child = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "bench.supervisor_load",
                "--serve",
                "--vehicles",
                str(vehicles),
                "--db",
                str(Path(tmp) / "bench.db"),
            ],
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            assert child.stdout is not None
            ports = json.loads(child.stdout.readline())
            cpu0, _ = _proc(child.pid)
            latencies: list[float] = []
            clients = [Client(i + 1, latencies) for i in range(vehicles)]
            until = time.monotonic() + seconds
            runs = [asyncio.create_task(c.run(ports["tcp"], until)) for c in clients]
            await asyncio.sleep(0.5)
            order = {
                "truck": "Truck-1",
                "stops": [{"pallets": {"A": pallets // 2, "B": pallets - pallets // 2}}],
            }
            base = f"http://127.0.0.1:{ports['http']}"
            async with httpx.AsyncClient(base_url=base, timeout=30) as http:
                await http.post("/orders", json=order)
            await asyncio.gather(*runs)
            async with httpx.AsyncClient(base_url=base, timeout=30) as http:
                status = (await http.get("/status")).json()
                metrics = (await http.get("/metrics")).text
            cpu1, rss = _proc(child.pid)
        finally:
            child.terminate()
            child.wait(10)
    ordered = sorted(latencies)
    p = (
        (lambda q: round(1000 * ordered[min(len(ordered) - 1, int(q * len(ordered)))], 3))
        if ordered
        else (lambda q: None)
    )
    return {
        "vehicles": vehicles,
        "seconds": seconds,
        "poses_sent": sum(c.sent for c in clients),
        "replies_measured": len(ordered),
        "reply_note": "client-side DONE -> next command within 1 s; includes scheduler holds",
        "reply_p50_ms": p(0.50),
        "reply_p99_ms": p(0.99),
        "event_p99_ms_at_most": _histogram_quantile(metrics, "loadmaster_event_seconds", 0.99),
        "event_p50_ms_at_most": _histogram_quantile(metrics, "loadmaster_event_seconds", 0.50),
        "reply_mean_ms": round(1000 * statistics.fmean(ordered), 3) if ordered else None,
        "supervisor_cpu_s": round(cpu1 - cpu0, 3),
        "supervisor_cpu_pct": round(100 * (cpu1 - cpu0) / seconds, 1),
        "supervisor_rss_mib": round(rss / 2**20, 1),
        "pallets_delivered": status["pallets_delivered"],
        "decisions": status["decisions"],
    }


def _histogram_quantile(text: str, name: str, q: float) -> float | None:
    """Upper bucket bound (ms) holding quantile q of a Prometheus histogram's observations."""
    buckets: list[tuple[float, float]] = []
    for line in text.splitlines():
        if line.startswith(f"{name}_bucket"):
            bound = line.split('le="')[1].split('"')[0]
            buckets.append((math.inf if bound == "+Inf" else float(bound), float(line.split()[-1])))
    if not buckets or buckets[-1][1] == 0:
        return None
    total = buckets[-1][1]
    for bound, count in sorted(buckets):
        if count >= q * total:
            return round(1000 * bound, 3)
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=200)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--pallets", type=int, default=8)
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--db", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve:
        asyncio.run(_serve(args.vehicles, args.db))
        return
    print(json.dumps(asyncio.run(_drive(args.vehicles, args.seconds, args.pallets)), indent=2))


if __name__ == "__main__":
    main()
