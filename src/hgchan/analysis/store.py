"""The results store of sweeps: one SQLite file, safe to resume and to share.

Durability rules:

- WAL journal (readers never block the writer), ``synchronous = FULL`` and a busy timeout,
  so two sweeps (two processes) can write the same file: SQLite serialises their
  transactions; each waits for the other's lock instead of failing.
- One transaction per finished cell (``BEGIN IMMEDIATE ... COMMIT``): Ctrl-C or ``kill -9``
  loses at most the cells still being computed, never a committed one, and never leaves a
  half-written row.
- Only the main process of a sweep writes; workers return results.

Tables:

``runs``
    one row per *run key*: the hash of everything that fixes a cell's result except the
    grid (scene and protocol as JSON, base seed, decoder, tolerances, stopping rule,
    batching). Rows keep the scene and protocol as TOML and JSON, the settings, the hgchan
    version, and the grid and command line of the latest invocation.
``invocations``
    one row per ``hgchan sweep`` command that used the file (command line, grid, host, pid,
    cells computed and skipped).
``cells``
    keyed by ``(run_key, cell_key)``; the cell key is the canonical JSON of the grid values of
    the cell. Counts (symbols, errors, erasures, bit errors), the confusion matrix as JSON,
    strain-error moments, wall time. Rerunning the same command finds the finished cells
    and skips them; a grid that grows reuses the cells it shares with an earlier one.
``failures``
    cells whose computation raised (the message); they are retried on the next run.
"""

from __future__ import annotations

import json
import os
import socket
import sqlite3
import time
from pathlib import Path
from typing import Any, Iterator

from hgchan.errors import InputError

__all__ = ["BUSY_TIMEOUT_S", "SCHEMA_VERSION", "ResultStore"]

#: how long a writer waits for another writer's lock before giving up [s]
BUSY_TIMEOUT_S = 120.0
SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    run_key        TEXT PRIMARY KEY,
    created        TEXT NOT NULL,
    hgchan_version TEXT NOT NULL,
    scene_name     TEXT NOT NULL,
    protocol_name  TEXT NOT NULL,
    scene_toml     TEXT NOT NULL,
    scene_json     TEXT NOT NULL,
    protocol_toml  TEXT NOT NULL,
    protocol_json  TEXT NOT NULL,
    settings_json  TEXT NOT NULL,
    grid_json      TEXT NOT NULL,
    command        TEXT NOT NULL,
    updated        TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS invocations (
    id             INTEGER PRIMARY KEY AUTOINCREMENT,
    run_key        TEXT NOT NULL REFERENCES runs(run_key),
    started        TEXT NOT NULL,
    ended          TEXT,
    command        TEXT NOT NULL,
    grid_json      TEXT NOT NULL,
    host           TEXT NOT NULL,
    pid            INTEGER NOT NULL,
    executor       TEXT NOT NULL,
    cells_total    INTEGER NOT NULL,
    cells_skipped  INTEGER NOT NULL,
    cells_computed INTEGER,
    cells_failed   INTEGER,
    status         TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS cells (
    run_key         TEXT NOT NULL REFERENCES runs(run_key),
    cell_key        TEXT NOT NULL,
    params_json     TEXT NOT NULL,
    symbols         INTEGER NOT NULL,
    errors          INTEGER NOT NULL,
    erasures        INTEGER NOT NULL,
    bit_errors      INTEGER NOT NULL,
    bits            INTEGER NOT NULL,
    messages        INTEGER NOT NULL,
    noise_seeds     INTEGER NOT NULL,
    strain_n        INTEGER NOT NULL,
    strain_err_mean REAL,
    strain_err_std  REAL,
    mean_period     REAL,
    confusion_json  TEXT NOT NULL,
    wall_time       REAL NOT NULL,
    finished        TEXT NOT NULL,
    worker          TEXT NOT NULL,
    PRIMARY KEY (run_key, cell_key)
);
CREATE TABLE IF NOT EXISTS failures (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    run_key     TEXT NOT NULL,
    cell_key    TEXT NOT NULL,
    params_json TEXT NOT NULL,
    error       TEXT NOT NULL,
    at          TEXT NOT NULL
);
"""

_CELL_COLUMNS = ("symbols", "errors", "erasures", "bit_errors", "bits", "messages",
                 "noise_seeds", "strain_n", "strain_err_mean", "strain_err_std",
                 "mean_period")


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


class ResultStore:
    """A sweep results file (see the module docstring). Use as a context manager.

    Args:
        path: the SQLite file.
        create: create the file and tables if missing; with ``False`` a missing file or one
            without hgchan's tables is an :class:`InputError` (``export``, ``report``).
    """

    def __init__(self, path: str | Path, *, create: bool = True):
        self.path = Path(path)
        if not create and not self.path.is_file():
            raise InputError("results", str(path), "no such file")
        if create and self.path.parent and not self.path.parent.is_dir():
            raise InputError("results", str(path), "its directory does not exist")
        try:
            self._conn = sqlite3.connect(str(self.path), timeout=BUSY_TIMEOUT_S,
                                         isolation_level=None, check_same_thread=False)
            self._conn.row_factory = sqlite3.Row
            self._conn.execute(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT_S * 1000)}")
            if create:
                self._conn.execute("PRAGMA journal_mode = WAL")
            self._conn.execute("PRAGMA synchronous = FULL")
            if create:
                with self.transaction():
                    for statement in _SCHEMA.split(";"):
                        if statement.strip():
                            self._conn.execute(statement)
                    self._conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
            else:
                names = {r[0] for r in self._conn.execute(
                    "SELECT name FROM sqlite_master WHERE type = 'table'")}
                if not {"runs", "cells"} <= names:
                    raise InputError("results", str(path),
                                     "is not an hgchan results file (no runs/cells tables)")
        except sqlite3.DatabaseError as err:
            raise InputError("results", str(path), f"cannot be used as SQLite: {err}") from None

    # --- plumbing -----------------------------------------------------------------------

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def close(self) -> None:
        self._conn.close()

    class _Tx:
        def __init__(self, conn: sqlite3.Connection):
            self.conn = conn

        def __enter__(self) -> sqlite3.Connection:
            self.conn.execute("BEGIN IMMEDIATE")
            return self.conn

        def __exit__(self, exc_type: Any, *rest: Any) -> None:
            self.conn.execute("ROLLBACK" if exc_type else "COMMIT")

    def transaction(self) -> ResultStore._Tx:
        """``with store.transaction() as conn:`` one write transaction (takes the lock
        at once, so two writers queue instead of deadlocking)."""
        return ResultStore._Tx(self._conn)

    # --- writing ------------------------------------------------------------------------

    def register_run(self, run_key: str, info: dict[str, Any]) -> None:
        """Insert the run row if new; update its latest grid and command line."""
        now = _now()
        with self.transaction() as c:
            c.execute(
                "INSERT OR IGNORE INTO runs (run_key, created, hgchan_version, scene_name, "
                "protocol_name, scene_toml, scene_json, protocol_toml, protocol_json, "
                "settings_json, grid_json, command, updated) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (run_key, now, info["hgchan_version"], info["scene_name"],
                 info["protocol_name"], info["scene_toml"], json.dumps(info["scene"]),
                 info["protocol_toml"], json.dumps(info["protocol"]),
                 json.dumps(info["settings"]), json.dumps(info["grid"]), info["command"],
                 now))
            c.execute("UPDATE runs SET grid_json = ?, command = ?, updated = ? "
                      "WHERE run_key = ?",
                      (json.dumps(info["grid"]), info["command"], now, run_key))

    def start_invocation(self, run_key: str, command: str, grid: Any, executor: str,
                         total: int, skipped: int) -> int:
        with self.transaction() as c:
            cur = c.execute(
                "INSERT INTO invocations (run_key, started, command, grid_json, host, pid, "
                "executor, cells_total, cells_skipped, status) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 'running')",
                (run_key, _now(), command, json.dumps(grid), socket.gethostname(),
                 os.getpid(), executor, total, skipped))
            return int(cur.lastrowid)

    def end_invocation(self, invocation: int, computed: int, failed: int, status: str) -> None:
        with self.transaction() as c:
            c.execute("UPDATE invocations SET ended = ?, cells_computed = ?, "
                      "cells_failed = ?, status = ? WHERE id = ?",
                      (_now(), computed, failed, status, invocation))

    def write_cell(self, run_key: str, cell_key: str, params: dict[str, Any],
                   record: dict[str, Any]) -> bool:
        """Commit one finished cell; ``False`` if the cell was already there (another
        sweep on the same file finished it first: the results are identical)."""
        values = [record[k] for k in _CELL_COLUMNS]
        with self.transaction() as c:
            cur = c.execute(
                "INSERT OR IGNORE INTO cells (run_key, cell_key, params_json, "
                + ", ".join(_CELL_COLUMNS)
                + ", confusion_json, wall_time, finished, worker) VALUES ("
                + ", ".join("?" * (len(_CELL_COLUMNS) + 7)) + ")",
                (run_key, cell_key, json.dumps(params), *values,
                 json.dumps(record["confusion"]), float(record["wall_time"]), _now(),
                 str(record.get("worker", ""))))
            return cur.rowcount == 1

    def write_failure(self, run_key: str, cell_key: str, params: dict[str, Any],
                      error: str) -> None:
        with self.transaction() as c:
            c.execute("INSERT INTO failures (run_key, cell_key, params_json, error, at) "
                      "VALUES (?, ?, ?, ?, ?)",
                      (run_key, cell_key, json.dumps(params), error, _now()))

    # --- reading ------------------------------------------------------------------------

    def finished_cells(self, run_key: str) -> set[str]:
        rows = self._conn.execute("SELECT cell_key FROM cells WHERE run_key = ?", (run_key,))
        return {r[0] for r in rows}

    def runs(self) -> list[dict[str, Any]]:
        """All runs, oldest first, with their cell counts."""
        rows = self._conn.execute(
            "SELECT r.*, (SELECT COUNT(*) FROM cells c WHERE c.run_key = r.run_key) "
            "AS n_cells FROM runs r ORDER BY r.created, r.rowid").fetchall()
        out = []
        for r in rows:
            d = dict(r)
            for key in ("scene_json", "protocol_json", "settings_json", "grid_json"):
                d[key.removesuffix("_json")] = json.loads(d.pop(key))
            out.append(d)
        return out

    def run(self, run_key: str | None = None) -> dict[str, Any]:
        """One run by key (or unique key prefix); the latest updated one when ``None``."""
        runs = self.runs()
        if not runs:
            raise InputError("results", str(self.path), "holds no runs")
        if run_key is None:
            return max(runs, key=lambda r: (r["updated"], runs.index(r)))
        hits = [r for r in runs if r["run_key"].startswith(run_key)]
        if len(hits) != 1:
            known = ", ".join(r["run_key"][:12] for r in runs)
            raise InputError("run", run_key,
                             f"{'matches several runs' if hits else 'no such run'}; "
                             f"runs: {known}")
        return hits[0]

    def cells(self, run_key: str | None = None) -> list[dict[str, Any]]:
        """Cells (of one run, or all) with params and confusion decoded from JSON."""
        if run_key is None:
            rows = self._conn.execute("SELECT * FROM cells ORDER BY rowid")
        else:
            rows = self._conn.execute("SELECT * FROM cells WHERE run_key = ? ORDER BY rowid",
                                      (run_key,))
        return list(self._decode_cells(rows))

    @staticmethod
    def _decode_cells(rows: Any) -> Iterator[dict[str, Any]]:
        for r in rows:
            d = dict(r)
            d["params"] = json.loads(d.pop("params_json"))
            d["confusion"] = json.loads(d.pop("confusion_json"))
            yield d

    def failures(self, run_key: str | None = None) -> list[dict[str, Any]]:
        sql = "SELECT * FROM failures" + (" WHERE run_key = ?" if run_key else "")
        return [dict(r) for r in self._conn.execute(sql, (run_key,) if run_key else ())]

    def invocations(self, run_key: str | None = None) -> list[dict[str, Any]]:
        sql = "SELECT * FROM invocations" + (" WHERE run_key = ?" if run_key else "")
        return [dict(r) for r in self._conn.execute(sql + " ORDER BY id",
                                                    (run_key,) if run_key else ())]
