"""The supervisor's SQLite file: what must survive a restart (WAL journal, one connection).

Accepted orders (raw body, format, id, time), vehicles and their docks, deliveries, the core's
safety state (`server.core.recovery`) and an append-only history of assignments, lifts and
drops, and the simulation clock. Writes commit at once, so an order is on disk before its 201
is sent; what one core event changed (state, history, deliveries) commits as one transaction,
before any command it produced goes out. sqlite3 in the event loop is fine at this size (a
write is well under a millisecond in WAL mode with synchronous=NORMAL).
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

_SCHEMA = """
CREATE TABLE IF NOT EXISTS orders (
    id TEXT PRIMARY KEY, format TEXT NOT NULL, body BLOB NOT NULL, added_s REAL NOT NULL,
    withdrawn INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS vehicles (id TEXT PRIMARY KEY, dock TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS history (
    seq INTEGER PRIMARY KEY AUTOINCREMENT, t REAL NOT NULL, kind TEXT NOT NULL,
    vehicle TEXT NOT NULL, mission TEXT);
CREATE TABLE IF NOT EXISTS core_state (id INTEGER PRIMARY KEY CHECK (id = 1), state TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS deliveries (
    mission TEXT PRIMARY KEY, order_id TEXT NOT NULL, vehicle TEXT NOT NULL,
    delivered_s REAL NOT NULL, sequence INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS clock (id INTEGER PRIMARY KEY CHECK (id = 1), sim_s REAL NOT NULL);
"""


HistoryKind = Literal["assigned", "lifted", "delivered"]


@dataclass(frozen=True)
class HistoryEntry:
    """One change of a mission's hands."""

    t: float
    kind: HistoryKind
    vehicle: str
    mission: str | None


@dataclass(frozen=True)
class Delivery:
    mission: str
    order_id: str
    vehicle: str
    t: float
    sequence: int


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

    def release_dock(self, vehicle: str) -> None:
        self._db.execute("DELETE FROM vehicles WHERE id = ?", (vehicle,))

    def docks(self) -> dict[str, str]:
        return dict(self._db.execute("SELECT id, dock FROM vehicles").fetchall())

    def commit_change(
        self,
        state: dict[str, Any] | None,
        history: Iterable[HistoryEntry] = (),
        deliveries: Iterable[Delivery] = (),
    ) -> None:
        """What one core event changed, in one transaction; `state` None leaves it as it was."""
        db = self._db
        db.execute("BEGIN")
        try:
            db.executemany(
                "INSERT INTO history (t, kind, vehicle, mission) VALUES (?, ?, ?, ?)",
                [(h.t, h.kind, h.vehicle, h.mission) for h in history],
            )
            db.executemany(
                "INSERT OR IGNORE INTO deliveries VALUES (?, ?, ?, ?, ?)",
                [(d.mission, d.order_id, d.vehicle, d.t, d.sequence) for d in deliveries],
            )
            if state is not None:
                db.execute(
                    "INSERT OR REPLACE INTO core_state (id, state) VALUES (1, ?)",
                    (json.dumps(state, separators=(",", ":")),),
                )
        except BaseException:
            db.execute("ROLLBACK")
            raise
        db.execute("COMMIT")

    def core_state(self) -> dict[str, Any] | None:
        row = self._db.execute("SELECT state FROM core_state WHERE id = 1").fetchone()
        return None if row is None else dict(json.loads(row[0]))

    def history(self) -> list[HistoryEntry]:
        rows = self._db.execute("SELECT t, kind, vehicle, mission FROM history ORDER BY seq")
        return [HistoryEntry(*row) for row in rows]

    def deliveries(self) -> list[Delivery]:
        rows = self._db.execute("SELECT * FROM deliveries ORDER BY delivered_s, sequence")
        return [Delivery(*row) for row in rows]

    def delivered(self) -> set[str]:
        return {row[0] for row in self._db.execute("SELECT mission FROM deliveries")}

    # --- clock -----------------------------------------------------------------------------
    def save_clock(self, sim_s: float) -> None:
        self._db.execute("INSERT OR REPLACE INTO clock (id, sim_s) VALUES (1, ?)", (sim_s,))

    def clock(self) -> float:
        row = self._db.execute("SELECT sim_s FROM clock WHERE id = 1").fetchone()
        return float(row[0]) if row else 0.0
