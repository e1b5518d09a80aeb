"""The supervisor's SQLite file: what must survive a restart (WAL journal, one connection).

Accepted orders (raw body, format, id, time), vehicles and their docks, mission assignments,
pallet lifts, deliveries, and the simulation clock. Writes commit at once, so an order is on
disk before its 201 is sent. sqlite3 in the event loop is fine at this size (a write is well
under a millisecond in WAL mode with synchronous=NORMAL).
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from pathlib import Path

_SCHEMA = """
CREATE TABLE IF NOT EXISTS orders (
    id TEXT PRIMARY KEY, format TEXT NOT NULL, body BLOB NOT NULL, added_s REAL NOT NULL,
    withdrawn INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS vehicles (id TEXT PRIMARY KEY, dock TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS assignments (
    mission TEXT PRIMARY KEY, vehicle TEXT NOT NULL, assigned_s REAL NOT NULL,
    lifted_s REAL);
CREATE TABLE IF NOT EXISTS deliveries (
    mission TEXT PRIMARY KEY, order_id TEXT NOT NULL, vehicle TEXT NOT NULL,
    delivered_s REAL NOT NULL, sequence INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS clock (id INTEGER PRIMARY KEY CHECK (id = 1), sim_s REAL NOT NULL);
"""


@dataclass(frozen=True)
class StoredOrder:
    id: str
    format: str  # "xml" | "json"
    body: bytes
    added_s: float
    withdrawn: bool


class Store:
    def __init__(self, path: Path | str) -> None:
        self._db = sqlite3.connect(str(path), isolation_level=None)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.executescript(_SCHEMA)

    def close(self) -> None:
        self._db.close()

    # --- orders ----------------------------------------------------------------------------
    def add_order(self, order_id: str, fmt: str, body: bytes, added_s: float) -> None:
        self._db.execute(
            "INSERT INTO orders (id, format, body, added_s) VALUES (?, ?, ?, ?)",
            (order_id, fmt, body, added_s),
        )

    def withdraw_order(self, order_id: str) -> None:
        self._db.execute("UPDATE orders SET withdrawn = 1 WHERE id = ?", (order_id,))

    def orders(self) -> list[StoredOrder]:
        rows = self._db.execute(
            "SELECT id, format, body, added_s, withdrawn FROM orders ORDER BY added_s, rowid"
        )
        return [StoredOrder(r[0], r[1], bytes(r[2]), r[3], bool(r[4])) for r in rows]

    def has_order(self, order_id: str) -> bool:
        row = self._db.execute("SELECT 1 FROM orders WHERE id = ?", (order_id,)).fetchone()
        return row is not None

    # --- vehicles and missions -------------------------------------------------------------
    def set_dock(self, vehicle: str, dock: str) -> None:
        self._db.execute(
            "INSERT OR REPLACE INTO vehicles (id, dock) VALUES (?, ?)", (vehicle, dock)
        )

    def docks(self) -> dict[str, str]:
        return dict(self._db.execute("SELECT id, dock FROM vehicles").fetchall())

    def assign(self, mission: str, vehicle: str, now: float) -> None:
        self._db.execute(
            "INSERT OR REPLACE INTO assignments (mission, vehicle, assigned_s) VALUES (?, ?, ?)",
            (mission, vehicle, now),
        )

    def lifted(self, mission: str, now: float) -> None:
        self._db.execute("UPDATE assignments SET lifted_s = ? WHERE mission = ?", (now, mission))

    def deliver(self, mission: str, order_id: str, vehicle: str, now: float, sequence: int) -> None:
        self._db.execute(
            "INSERT OR IGNORE INTO deliveries VALUES (?, ?, ?, ?, ?)",
            (mission, order_id, vehicle, now, sequence),
        )

    def delivered(self) -> set[str]:
        return {row[0] for row in self._db.execute("SELECT mission FROM deliveries")}

    def open_missions(self) -> dict[str, str]:
        """vehicle -> the mission it was last given and has not delivered."""
        rows = self._db.execute(
            "SELECT vehicle, mission FROM assignments WHERE mission NOT IN "
            "(SELECT mission FROM deliveries) ORDER BY assigned_s, rowid"
        )
        return dict(rows.fetchall())

    # --- clock -----------------------------------------------------------------------------
    def save_clock(self, sim_s: float) -> None:
        self._db.execute("INSERT OR REPLACE INTO clock (id, sim_s) VALUES (1, ?)", (sim_s,))

    def clock(self) -> float:
        row = self._db.execute("SELECT sim_s FROM clock WHERE id = 1").fetchone()
        return float(row[0]) if row else 0.0
