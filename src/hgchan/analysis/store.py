"""The results store of sweeps: one SQLite file, safe to resume and to share.

Durability rules:

- WAL journal (readers never block the writer), ``synchronous = FULL`` and a busy timeout,
  so two sweeps (two processes) can write the same file: SQLite serialises their
  transactions; each waits for the other's lock instead of failing.
- One transaction per finished cell, or per finished chunk of a chunked cell
  (``BEGIN IMMEDIATE ... COMMIT``): Ctrl-C or ``kill -9`` loses at most the cells (chunks)
  still being computed, never a committed one, and never leaves a half-written row.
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
``chunks``
    the chunks of a cell with a large symbol budget (:mod:`hgchan.analysis.sweep`: a cell
    split into seeded chunks that any worker may compute), keyed by ``(run_key, cell_key,
    chunk)``: symbols, errors and the chunk's raw sums (:meth:`SymbolTally.partial
    <hgchan.analysis.statistics.SymbolTally.partial>`) as JSON. Each chunk is committed in
    its own transaction (:meth:`ResultStore.write_chunk`); the same transaction writes the
    cell's row once the chunks stored decide it (a prefix ``0..k`` without gaps at which
    the stopping rule is met), merged in chunk order, so the row does not depend on the
    order the chunks finished in. A resumed sweep computes only the chunks not stored.
``samples`` (schema 4)
    a bounded sample of per-window records of a cell (:func:`hgchan.analysis.sweep.run_cell`,
    :attr:`~hgchan.analysis.sweep.SweepSettings.sample_windows`): the first messages of the
    cell (of chunk 0 of a chunked cell), whole, with sent and decided symbol, strain
    estimate and window period per window, and the periods between successive receiver
    events for the period eye diagram; one row per cell, written in the transaction of the
    cell (of chunk 0). ``report --plot-dir`` draws it. Opening a file of schema 3 for
    writing adds the table; reading one without it gives no samples.
    Schema 5 adds to ``cells`` the flag counts (``flag_windows`` judged, ``flagged``,
    ``unflagged_errors``, ``flagged_right``: :class:`hgchan.analysis.sweep.CellTally`) and
    ``soft_json`` (the window period per sent level on fixed cells:
    :class:`hgchan.analysis.capacity.SoftHistogram`), all NULL where unknown (the batch
    path judges no window; a cell written before). Opening an older file for writing
    adds the columns; reading one without them gives ``None``.
``failures``
    cells whose computation raised (the message); they are retried on the next run.
``claims``
    the cells (and chunks) an invocation is computing: a sweep claims a cell or a chunk (in
    a transaction) before computing it, so two sweeps on one file never compute one twice.
    The claim of a chunk is keyed ``cell_key#chunk`` (a cell key is a JSON object, so it
    never ends that way). A claim ends when the cell or chunk is written or fails, or when
    its invocation ends; the claims of an invocation whose process died (same host, pid
    gone or reused) are taken over.

Reading (``create=False``: ``export``, ``report``) opens the file read-only, and as
immutable when its directory cannot be written (no WAL index can be created there).

A process that dies without ending its invocation (``kill -9``, a crash, power loss)
leaves it ``running``: :meth:`ResultStore.reap_dead_invocations` (called by every sweep)
marks such invocations ``died`` from their host, pid and process start time.
"""

from __future__ import annotations

import json
import os
import re
import socket
import sqlite3
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterator
from urllib.parse import quote

from hgchan.errors import InputError

__all__ = ["BUSY_TIMEOUT_S", "SCHEMA_VERSION", "ResultStore"]

#: how long a writer waits for another writer's lock before giving up [s]
BUSY_TIMEOUT_S = 120.0
SCHEMA_VERSION = 5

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
    status         TEXT NOT NULL,
    proc_start     TEXT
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
    flag_windows    INTEGER,
    flagged         INTEGER,
    unflagged_errors INTEGER,
    flagged_right   INTEGER,
    soft_json       TEXT,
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
CREATE TABLE IF NOT EXISTS chunks (
    run_key      TEXT NOT NULL,
    cell_key     TEXT NOT NULL,
    chunk        INTEGER NOT NULL,
    symbols      INTEGER NOT NULL,
    errors       INTEGER NOT NULL,
    partial_json TEXT NOT NULL,
    wall_time    REAL NOT NULL,
    finished     TEXT NOT NULL,
    worker       TEXT NOT NULL,
    PRIMARY KEY (run_key, cell_key, chunk)
);
CREATE TABLE IF NOT EXISTS samples (
    run_key      TEXT NOT NULL,
    cell_key     TEXT NOT NULL,
    windows      INTEGER NOT NULL,
    sample_json  TEXT NOT NULL,
    PRIMARY KEY (run_key, cell_key)
);
CREATE TABLE IF NOT EXISTS claims (
    run_key     TEXT NOT NULL,
    cell_key    TEXT NOT NULL,
    invocation  INTEGER NOT NULL,
    claimed     TEXT NOT NULL,
    PRIMARY KEY (run_key, cell_key)
);
"""

#: columns added after schema 1, with their types (added to older files on opening)
_ADDED_COLUMNS = {"invocations": {"proc_start": "TEXT"},
                  "cells": {"flag_windows": "INTEGER", "flagged": "INTEGER",
                            "unflagged_errors": "INTEGER", "flagged_right": "INTEGER",
                            "soft_json": "TEXT"}}


def _schema_columns() -> dict[str, list[str]]:
    """Table -> column names, read from ``_SCHEMA``."""
    tables = {}
    for name, body in re.findall(r"CREATE TABLE IF NOT EXISTS (\w+) \((.*?)\n\);", _SCHEMA,
                                 re.S):
        tables[name] = [line.split()[0] for line in body.strip().splitlines()
                        if not line.split()[0].isupper()]
    return tables


_CELL_COLUMNS = ("symbols", "errors", "erasures", "bit_errors", "bits", "messages",
                 "noise_seeds", "strain_n", "strain_err_mean", "strain_err_std",
                 "mean_period")
#: cell columns of schema 5, NULL where unknown (a record without them, a file before)
_CELL_OPTIONAL = ("flag_windows", "flagged", "unflagged_errors", "flagged_right")


def claim_key(cell_key: str, chunk: int | None = None) -> str:
    """The key of a claim: the cell key, or ``cell_key#chunk`` for one chunk of it.

    >>> claim_key('{"Q":40.0}', 3)
    '{"Q":40.0}#3'
    """
    return cell_key if chunk is None else f"{cell_key}#{int(chunk)}"


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def process_start(pid: int) -> str | None:
    """A token of when process ``pid`` started (``None`` if unknown), so a reused pid is
    told apart: the start time in clock ticks from ``/proc`` on Linux, else psutil's."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as fh:
            return fh.read().rpartition(")")[2].split()[19]
    except (OSError, IndexError):
        pass
    try:
        import psutil

        return repr(psutil.Process(pid).create_time())
    except Exception:  # noqa: BLE001 - psutil missing or the process gone: unknown
        return None


def process_alive(pid: int, start: str | None = None) -> bool:
    """Whether process ``pid`` (started at ``start``, see :func:`process_start`) still runs
    on this host; ``True`` when it cannot be told (the safe answer: nothing is taken over)."""
    if sys.platform == "win32":  # os.kill would terminate it
        try:
            import psutil
        except ImportError:
            return True
        return bool(psutil.pid_exists(pid))
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # exists, another user's
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as fh:
            if fh.read().rpartition(")")[2].split()[0] == "Z":
                return False  # a zombie: dead, not yet reaped by its parent
    except (OSError, IndexError):
        pass
    now = process_start(pid)
    return not (start is not None and now is not None and now != start)


class ResultStore:
    """A sweep results file (see the module docstring). Use as a context manager.

    Args:
        path: the SQLite file.
        create: create the file and tables if missing; with ``False`` a missing file or one
            without hgchan's tables is an :class:`InputError` (``export``, ``report``).
    """

    def __init__(self, path: str | Path, *, create: bool = True):
        self.path = Path(path)
        self.read_only = not create
        if not create and not self.path.is_file():
            raise InputError("results", str(path), "no such file")
        if create and self.path.parent and not self.path.parent.is_dir():
            raise InputError("results", str(path), "its directory does not exist")
        if create and self.path.is_dir():
            raise InputError("results", str(path), "is a directory")
        try:
            self._conn = self._connect()
            self._check_integrity()
            self._check_tables()
            if create:
                self._use_wal()
                with self.transaction():
                    for statement in _SCHEMA.split(";"):
                        if statement.strip():
                            self._conn.execute(statement)
                    self._add_columns()
                    self._conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
        except sqlite3.DatabaseError as err:
            raise InputError("results", str(path), f"cannot be used as SQLite: {err}") from None
        except InputError:
            self._conn.close()
            raise

    def _use_wal(self) -> None:
        """Switch to WAL; the switch needs the file alone, and SQLite answers "locked"
        at once instead of waiting when another process opens it at the same moment."""
        deadline = time.monotonic() + BUSY_TIMEOUT_S
        while True:
            try:
                self._conn.execute("PRAGMA journal_mode = WAL")
                return
            except sqlite3.OperationalError as err:
                if "locked" not in str(err) or time.monotonic() > deadline:
                    raise
                time.sleep(0.01)

    def _connect(self) -> sqlite3.Connection:
        if self.read_only:
            # read-only; immutable when no WAL index (-shm) can be made beside the file
            # and there is no WAL to read (a cleanly closed file has none)
            folder = self.path.resolve().parent
            wal = self.path.with_name(self.path.name + "-wal")
            immutable = not os.access(folder, os.W_OK) and not (
                wal.exists() and wal.stat().st_size > 0)
            uri = (f"file:{quote(str(self.path.resolve()))}?mode=ro"
                   + ("&immutable=1" if immutable else ""))
            conn = sqlite3.connect(uri, uri=True, timeout=BUSY_TIMEOUT_S,
                                   isolation_level=None, check_same_thread=False)
        else:
            conn = sqlite3.connect(str(self.path), timeout=BUSY_TIMEOUT_S,
                                   isolation_level=None, check_same_thread=False)
        conn.row_factory = sqlite3.Row
        conn.execute(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT_S * 1000)}")
        if not self.read_only:
            conn.execute("PRAGMA synchronous = FULL")
        return conn

    def _check_integrity(self) -> None:
        """A damaged file is an :class:`InputError` before anything reads or writes it
        (SQLite's own ``PRAGMA quick_check``: every page and index entry, in time linear in
        the file's size; a sweep never writes into a damaged file)."""
        if not self.path.is_file() or self.path.stat().st_size == 0:
            return
        try:
            rows = [r[0] for r in self._conn.execute("PRAGMA quick_check(5)")]
        except sqlite3.DatabaseError as err:
            rows = [str(err)]
        if rows != ["ok"]:
            found = " ".join(rows[0].replace("*** in database main ***", "").split())
            rows = [found if len(found) <= 120 else found[:117] + "..."]
            raise InputError(
                "results", str(self.path),
                f"is damaged (SQLite quick_check: {rows[0]}); recover what is readable "
                f"with: sqlite3 {self.path} .recover | sqlite3 recovered.sqlite, then use "
                "the recovered file (or give a new file: the sweep recomputes)")

    def _columns(self) -> dict[str, set[str]]:
        names = [r[0] for r in self._conn.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")]
        return {n: {r[1] for r in self._conn.execute(f'PRAGMA table_info("{n}")')}
                for n in names}

    def _check_tables(self) -> None:
        """A file whose tables are not hgchan's is an :class:`InputError` (before any
        write: a foreign file is left as it was)."""
        have = self._columns()
        if self.read_only and not {"runs", "cells"} <= set(have):
            raise InputError("results", str(self.path),
                             "is not an hgchan results file (no runs/cells tables)")
        if have and "runs" not in have:
            raise InputError("results", str(self.path),
                             "is the database of another program (tables: "
                             f"{', '.join(sorted(have))}); give a new file")
        for table, columns in _schema_columns().items():
            if table not in have:
                continue
            missing = [c for c in columns
                       if c not in have[table] and c not in _ADDED_COLUMNS.get(table, {})]
            if missing:
                raise InputError("results", str(self.path),
                                 f"is not an hgchan results file (its table {table!r} "
                                 f"lacks the columns {', '.join(missing)})")

    def _add_columns(self) -> None:
        have = self._columns()
        for table, columns in _ADDED_COLUMNS.items():
            for column, kind in columns.items():
                if column not in have[table]:
                    self._conn.execute(f"ALTER TABLE {table} ADD COLUMN {column} {kind}")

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
        """Record a sweep command as ``running`` with this host, pid and process start."""
        with self.transaction() as c:
            cur = c.execute(
                "INSERT INTO invocations (run_key, started, command, grid_json, host, pid, "
                "executor, cells_total, cells_skipped, status, proc_start) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 'running', ?)",
                (run_key, _now(), command, json.dumps(grid), socket.gethostname(),
                 os.getpid(), executor, total, skipped, process_start(os.getpid())))
            return int(cur.lastrowid)

    def end_invocation(self, invocation: int, computed: int, failed: int, status: str) -> None:
        """Record how an invocation ended; its remaining claims are released."""
        with self.transaction() as c:
            c.execute("UPDATE invocations SET ended = ?, cells_computed = ?, "
                      "cells_failed = ?, status = ? WHERE id = ?",
                      (_now(), computed, failed, status, invocation))
            c.execute("DELETE FROM claims WHERE invocation = ?", (invocation,))

    def _holder_dead(self, c: sqlite3.Connection, row: sqlite3.Row) -> bool:
        """Whether a ``running`` invocation row's process is gone (marks it ``died``)."""
        if row["host"] != socket.gethostname() or process_alive(row["pid"],
                                                                row["proc_start"]):
            return False
        c.execute("UPDATE invocations SET status = 'died', ended = ? WHERE id = ?",
                  (_now(), row["id"]))
        c.execute("DELETE FROM claims WHERE invocation = ?", (row["id"],))
        return True

    def reap_dead_invocations(self) -> list[dict[str, Any]]:
        """Mark ``died`` every ``running`` invocation of this host whose process is gone
        (killed, crashed) and release its claims; the rows of those invocations."""
        with self.transaction() as c:
            rows = c.execute("SELECT * FROM invocations WHERE status = 'running' "
                             "ORDER BY id").fetchall()
            return [dict(r) for r in rows if self._holder_dead(c, r)]

    def claim_cell(self, run_key: str, cell_key: str, invocation: int,
                   chunk: int | None = None) -> str:
        """Claim a cell (or one ``chunk`` of it) for ``invocation`` before computing it,
        in one transaction.

        Returns:
            ``"claimed"`` (compute it), ``"finished"`` (the cell is in the store already),
            ``"stored"`` (this chunk is, the cell not yet) or ``"busy"`` (another running
            invocation is computing it). A claim of an invocation that ended, or whose
            process died, is taken over.
        """
        claim = claim_key(cell_key, chunk)
        with self.transaction() as c:
            if c.execute("SELECT 1 FROM cells WHERE run_key = ? AND cell_key = ?",
                         (run_key, cell_key)).fetchone():
                return "finished"
            if chunk is not None and c.execute(
                    "SELECT 1 FROM chunks WHERE run_key = ? AND cell_key = ? AND chunk = ?",
                    (run_key, cell_key, chunk)).fetchone():
                return "stored"
            holder = c.execute(
                "SELECT i.* FROM claims k LEFT JOIN invocations i ON i.id = k.invocation "
                "WHERE k.run_key = ? AND k.cell_key = ?", (run_key, claim)).fetchone()
            if (holder is not None and holder["id"] not in (None, invocation)
                    and holder["status"] == "running" and not self._holder_dead(c, holder)):
                return "busy"
            c.execute("INSERT OR REPLACE INTO claims (run_key, cell_key, invocation, claimed) "
                      "VALUES (?, ?, ?, ?)", (run_key, claim, invocation, _now()))
            return "claimed"

    def release_claim(self, run_key: str, cell_key: str, chunk: int | None = None) -> None:
        """End a claim without writing anything (the cell was decided meanwhile)."""
        with self.transaction() as c:
            c.execute("DELETE FROM claims WHERE run_key = ? AND cell_key = ?",
                      (run_key, claim_key(cell_key, chunk)))

    def write_cell(self, run_key: str, cell_key: str, params: dict[str, Any],
                   record: dict[str, Any]) -> bool:
        """Commit one finished cell; ``False`` if the cell was already there (another
        sweep on the same file finished it first: the results are identical)."""
        with self.transaction() as c:
            return self._insert_cell(c, run_key, cell_key, params, record)

    @staticmethod
    def _insert_sample(c: sqlite3.Connection, run_key: str, cell_key: str,
                       record: dict[str, Any]) -> None:
        sample = record.get("sample")
        if sample:
            c.execute("INSERT OR IGNORE INTO samples (run_key, cell_key, windows, "
                      "sample_json) VALUES (?, ?, ?, ?)",
                      (run_key, cell_key, int(sample["windows"]), json.dumps(sample)))

    @staticmethod
    def _insert_cell(c: sqlite3.Connection, run_key: str, cell_key: str,
                     params: dict[str, Any], record: dict[str, Any]) -> bool:
        ResultStore._insert_sample(c, run_key, cell_key, record)
        values = [record[k] for k in _CELL_COLUMNS]
        optional = [record.get(k) for k in _CELL_OPTIONAL]
        soft = record.get("soft")
        cur = c.execute(
            "INSERT OR IGNORE INTO cells (run_key, cell_key, params_json, "
            + ", ".join(_CELL_COLUMNS + _CELL_OPTIONAL)
            + ", soft_json, confusion_json, wall_time, finished, worker) VALUES ("
            + ", ".join("?" * (len(_CELL_COLUMNS) + len(_CELL_OPTIONAL) + 8)) + ")",
            (run_key, cell_key, json.dumps(params), *values, *optional,
             None if soft is None else json.dumps(soft),
             json.dumps(record["confusion"]), float(record["wall_time"]), _now(),
             str(record.get("worker", ""))))
        c.execute("DELETE FROM claims WHERE run_key = ? AND cell_key = ?",
                  (run_key, cell_key))
        return cur.rowcount == 1

    def write_chunk(self, run_key: str, cell_key: str, chunk: int, params: dict[str, Any],
                    record: dict[str, Any],
                    decide: Callable[[list[tuple[int, int]]], int | None],
                    merge: Callable[[list[dict[str, Any]]], dict[str, Any]],
                    ) -> tuple[str, dict[str, Any] | None]:
        """Commit one finished chunk of a cell, and the cell if the stored chunks decide it.

        In one transaction: the chunk's row (``record``: ``symbols``, ``errors``,
        ``partial``, ``wall_time``, ``worker``, optionally ``sample``: the cell's sample,
        from chunk 0); then, unless the cell is stored already,
        ``decide`` gets the ``(chunk, errors)`` of every stored chunk of the cell in chunk
        order and returns the last chunk of the decided prefix (or ``None``: not decided
        yet); ``merge`` gets the records of chunks ``0..k`` in order and returns the cell's
        record, which is inserted as :meth:`write_cell` does.

        Returns:
            ``("merged", record)``: this call wrote the cell; ``("exists", None)``: the cell
            was there already; ``("open", None)``: not decided yet.
        """
        with self.transaction() as c:
            c.execute(
                "INSERT OR IGNORE INTO chunks (run_key, cell_key, chunk, symbols, errors, "
                "partial_json, wall_time, finished, worker) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (run_key, cell_key, int(chunk), int(record["symbols"]), int(record["errors"]),
                 json.dumps(record["partial"]), float(record["wall_time"]), _now(),
                 str(record.get("worker", ""))))
            self._insert_sample(c, run_key, cell_key, record)
            c.execute("DELETE FROM claims WHERE run_key = ? AND cell_key = ?",
                      (run_key, claim_key(cell_key, chunk)))
            return self._merge_chunks(c, run_key, cell_key, params, decide, merge)

    def merge_chunks(self, run_key: str, cell_key: str, params: dict[str, Any],
                     decide: Callable[[list[tuple[int, int]]], int | None],
                     merge: Callable[[list[dict[str, Any]]], dict[str, Any]],
                     ) -> tuple[str, dict[str, Any] | None]:
        """The second half of :meth:`write_chunk` alone: write the cell if its stored
        chunks decide it."""
        with self.transaction() as c:
            return self._merge_chunks(c, run_key, cell_key, params, decide, merge)

    def _merge_chunks(self, c: sqlite3.Connection, run_key: str, cell_key: str,
                      params: dict[str, Any], decide: Any, merge: Any,
                      ) -> tuple[str, dict[str, Any] | None]:
        if c.execute("SELECT 1 FROM cells WHERE run_key = ? AND cell_key = ?",
                     (run_key, cell_key)).fetchone():
            return "exists", None
        rows = c.execute("SELECT chunk, errors FROM chunks WHERE run_key = ? AND "
                         "cell_key = ? ORDER BY chunk", (run_key, cell_key)).fetchall()
        last = decide([(int(r[0]), int(r[1])) for r in rows])
        if last is None:
            return "open", None
        cell = merge(self._chunk_rows(c, run_key, cell_key, last))
        self._insert_cell(c, run_key, cell_key, params, cell)
        return "merged", cell

    @staticmethod
    def _chunk_rows(c: sqlite3.Connection, run_key: str, cell_key: str,
                    last: int | None = None) -> list[dict[str, Any]]:
        sql = "SELECT * FROM chunks WHERE run_key = ? AND cell_key = ?"
        args: tuple[Any, ...] = (run_key, cell_key)
        if last is not None:
            sql, args = sql + " AND chunk <= ?", (*args, int(last))
        out = []
        for r in c.execute(sql + " ORDER BY chunk", args):
            d = dict(r)
            d["partial"] = json.loads(d.pop("partial_json"))
            out.append(d)
        return out

    def write_failure(self, run_key: str, cell_key: str, params: dict[str, Any],
                      error: str, chunk: int | None = None) -> None:
        """Record that a cell (or one ``chunk`` of it) raised ``error``; its claim ends."""
        with self.transaction() as c:
            c.execute("INSERT INTO failures (run_key, cell_key, params_json, error, at) "
                      "VALUES (?, ?, ?, ?, ?)",
                      (run_key, cell_key, json.dumps(params), error, _now()))
            c.execute("DELETE FROM claims WHERE run_key = ? AND cell_key = ?",
                      (run_key, claim_key(cell_key, chunk)))

    # --- reading ------------------------------------------------------------------------

    def finished_cells(self, run_key: str) -> set[str]:
        rows = self._conn.execute("SELECT cell_key FROM cells WHERE run_key = ?", (run_key,))
        return {r[0] for r in rows}

    def chunks(self, run_key: str, cell_key: str) -> list[dict[str, Any]]:
        """The stored chunks of a cell, in chunk order (``partial`` decoded from JSON);
        none for a file written before chunks existed."""
        if "chunks" not in self._columns():
            return []
        return self._chunk_rows(self._conn, run_key, cell_key)

    def samples(self, run_key: str) -> dict[str, dict[str, Any]]:
        """Cell key -> the stored sample of that cell (module docstring: ``samples``);
        empty for a file written before samples existed, or a sweep with
        ``sample_windows = 0``."""
        if "samples" not in self._columns():
            return {}
        rows = self._conn.execute("SELECT cell_key, sample_json FROM samples "
                                  "WHERE run_key = ? ORDER BY rowid", (run_key,))
        return {r[0]: json.loads(r[1]) for r in rows}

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
            soft = d.pop("soft_json", None)  # absent before schema 5
            d["soft"] = None if soft is None else json.loads(soft)
            for k in _CELL_OPTIONAL:
                d.setdefault(k, None)
            yield d

    def failures(self, run_key: str | None = None) -> list[dict[str, Any]]:
        sql = "SELECT * FROM failures" + (" WHERE run_key = ?" if run_key else "")
        return [dict(r) for r in self._conn.execute(sql, (run_key,) if run_key else ())]

    def invocations(self, run_key: str | None = None) -> list[dict[str, Any]]:
        sql = "SELECT * FROM invocations" + (" WHERE run_key = ?" if run_key else "")
        return [dict(r) for r in self._conn.execute(sql + " ORDER BY id",
                                                    (run_key,) if run_key else ())]
