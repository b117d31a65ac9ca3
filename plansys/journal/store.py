"""The journal's file: one SQLite database in WAL mode, one table of records in order.

Why SQLite: a real embedded database gives atomic commits (a record is in the file whole
or not at all, whatever kills the process), a reader beside the writer (``plansys journal
show`` on a live mission), and one file to copy. Why one table: a mission's history is a
sequence; every record is ``(seq, session, ex, kind, action, t, info, data)``:

====== =================================================================================
column what
====== =================================================================================
seq    the order (SQLite's rowid)
session 1 for the first process of the mission, +1 per ``plansys resume``
ex     the execution (a plan and its replans on one Executor) the record belongs to
kind   ``mission``, ``session``, ``execution``, ``plan``, ``replan``, ``state``, ``kb``,
       ``finished``, ``interrupted``, ``world``, ``end``
action the action's id in its execution (``state`` records, and ``kb`` records an action caused)
t      the mission clock's time
info   ``state``: the new state; ``kb``: the cause; ``finished``/``end``: the status
data   ``state``: the message (plain text); others: JSON
====== =================================================================================

Format 2 stores an action's usual steps packed, one row each instead of five (a fifth of
the SQLite rows and of the tuples the engine's path makes): a ``run`` row (``info``: the
``running`` message, ``data``: the ``start`` effect's JSON or NULL) stands for ``state
dispatching``, ``kb start`` (when data is not NULL) and ``state running``; a ``done`` row
(``info``: the ``succeeded`` message, ``data``: the ``end`` effect's JSON) for ``kb end``
and ``state succeeded``; all at the row's ``t``. Only records made one after the other,
with nothing between them and at the same clock time, are packed; :func:`read_records`
gives back the records one by one (their ``seq`` is their number in that order, not the
row's), so every reader sees the same history either way. Format 1 (no packed rows) is
read as it is and appended to in its own format.

Durability (:class:`Writer`): records are appended to an in-memory batch *before* the
change each describes is made, in the same order, and the batch is committed (one SQLite
transaction) only *between* two steps of the mission: after a clock callback (a step's
work is never split by a commit) and right before an executor is started. In real time
(a :class:`~plansys.execution.clock.RealClock`) every step's records are committed at its
end and before each executor start; in simulated time (nothing outside the process acts)
a batch is committed when it holds :data:`GROUP_ROWS` records or is :data:`GROUP_S` old
at the end of a step. ``sync="normal"`` is SQLite's ``synchronous=NORMAL`` in WAL mode: a
commit survives the process's death (a kill, a crash, an OOM kill) because its pages are
in the operating system's cache; after a power cut the database is intact but the last
commits since the operating system last flushed may be missing. ``sync="full"`` makes
every commit wait for the disk (``fsync``): it survives a power cut too, at about a
millisecond or more per commit.
"""

from __future__ import annotations

import os
import sqlite3
import threading
import time
from collections.abc import Iterator
from itertools import chain
from pathlib import Path
from typing import NamedTuple

from plansys.compact_json import dumps as encode
from plansys.errors import PlansysError

__all__ = [
    "JournalError",
    "refuse_existing",
    "NewJournal",
    "Writer",
    "encode",
    "Record",
    "read_records",
    "open_reader",
    "FORMAT",
    "READABLE",
    "GROUP_ROWS",
    "GROUP_S",
]

FORMAT = 2
"""The format new journals are written in (module docstring)."""
READABLE = (1, 2)
"""The formats this plansys reads (and appends to, each in its own); others are refused."""
_DISPATCH = "dispatching"
_END = "end"
GROUP_ROWS = 1024
GROUP_S = 0.05
SYNC = {"normal": "NORMAL", "full": "FULL"}

_SCHEMA = """
create table if not exists meta(key text primary key, value text not null);
create table if not exists records(
    seq integer primary key,
    session integer not null,
    ex integer not null,
    kind text not null,
    action integer,
    t real,
    info text,
    data text
);
"""
_INSERT = "insert into records(session, ex, kind, action, t, info, data) values (?, ?, ?, ?, ?, ?, ?)"
_CHUNK = 64
"""Records per statement of a commit (one statement of many rows: a fifth less of SQLite's
per-statement work than one statement per row)."""
_INSERT_CHUNK = _INSERT + ", (?, ?, ?, ?, ?, ?, ?)" * (_CHUNK - 1)


class JournalError(PlansysError):
    """A journal that cannot be written, read or trusted (the message names the file)."""


def refuse_existing(path: str | os.PathLike) -> None:
    """JournalError when a (non-empty) journal is already at ``path``: one is never overwritten."""
    p = Path(path)
    if p.exists() and (p.is_dir() or p.stat().st_size > 0):
        raise JournalError(
            f"{path}: a journal is already there (resume it with `plansys resume {path}`, or give another file)"
        )


class Record(NamedTuple):
    """One record as read back (see the module docstring); a named tuple: a 5,000-action
    journal has 25,000 of them, read at every resume."""

    seq: int
    session: int
    ex: int
    kind: str
    action: int | None
    t: float | None
    info: str | None
    data: str | None


def _connect(path: str, what: str, sync: str) -> sqlite3.Connection:
    try:
        con = sqlite3.connect(path, isolation_level=None, check_same_thread=False, timeout=5.0)
        # the sync level first: a new file is made a WAL database under it (NORMAL: one
        # disk flush fewer than SQLite's default FULL while the file is created)
        con.execute(f"pragma synchronous={SYNC[sync]}")
        con.execute("pragma journal_mode=wal")
        return con
    except sqlite3.Error as exc:
        raise JournalError(f"{path}: cannot {what} the journal: {exc}") from None


class Writer:
    """Appends records to a journal file, committing them in groups (module docstring).

    ``create``: a new journal (refused when ``path`` exists and is not empty) in ``format``
    (default :data:`FORMAT`); else an existing one is appended to in its own format.
    ``realtime``: commit at every step's end. Thread-safe (one lock); the mission's clock
    thread is its only caller in practice.

    Packing (format 2): a recorder puts the first records of a packable run of them in
    :attr:`held` instead of :attr:`rows`; whatever else is written first calls
    :meth:`release` (it appends them one by one), and every commit does.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        create: bool,
        sync: str = "normal",
        realtime: bool = False,
        format: int | None = None,
    ) -> None:
        if sync not in SYNC:
            raise JournalError(f"--journal-sync must be {' or '.join(SYNC)}, not {sync!r}")
        self.path = str(path)
        p = Path(self.path)
        if create:
            refuse_existing(p)
        if not create and not p.exists():
            raise JournalError(f"{self.path}: no such journal")
        fmt = FORMAT if format is None else format
        if fmt not in READABLE:
            raise JournalError(f"{self.path}: journal format {fmt}, this plansys writes formats 1 and 2")
        self._con = con = _connect(self.path, "open", sync)
        try:
            if create:  # the tables and the format in one transaction
                con.execute("begin")
                for statement in _SCHEMA.split(";"):
                    if statement.strip():
                        con.execute(statement)
                con.execute("insert or replace into meta values ('format', ?)", (str(fmt),))
                con.execute("commit")
            else:
                fmt = _check_format(con, self.path)
        except sqlite3.Error as exc:
            raise JournalError(f"{self.path}: cannot write the journal: {exc}") from None
        self.realtime = realtime
        self.format = fmt
        self.pack = fmt >= 2
        """Whether recorders may hold records to pack (format 2)."""
        self.rows: list[tuple] = []
        """The records not yet committed (recorders append to this list; it is emptied, not replaced)."""
        self.held: list | None = None
        """Records held to be packed: ``[what, session, ex, action, t, text]`` with ``what``
        ``"dispatching"`` (the action's ``dispatching`` record, and its ``start`` effect's
        JSON ``text`` once recorded, else None) or ``"end"`` (its ``end`` effect's record)."""
        self.commits = 0
        self.written = 0
        self._last = time.monotonic()
        self._lock = threading.Lock()
        self._closer: threading.Thread | None = None
        self.closed = False

    def add(self, row: tuple) -> None:
        """Append one record ``(session, ex, kind, action, t, info, data)`` to the batch."""
        if self.held is not None:
            self.release()
        self.rows.append(row)

    def release(self) -> None:
        """Append the :attr:`held` records to the batch one by one, unpacked."""
        held, self.held = self.held, None
        if held is None:
            return
        what, session, ex, action, t, text = held
        if what is _DISPATCH:
            self.rows.append((session, ex, "state", action, t, "dispatching", None))
            if text is not None:
                self.rows.append((session, ex, "kb", action, t, "start", text))
        else:
            self.rows.append((session, ex, "kb", action, t, "end", text))

    def checkpoint(self) -> None:
        """Between two steps: commit the batch by the policy (module docstring)."""
        rows = self.rows
        if not rows and self.held is None:
            return
        if self.realtime or len(rows) >= GROUP_ROWS or time.monotonic() - self._last >= GROUP_S:
            self.commit()

    def before_start(self) -> None:
        """An executor is about to be started: in real time, everything before it is committed."""
        if self.realtime and (self.rows or self.held is not None):
            self.commit()

    def commit(self) -> None:
        """Write the batch in one transaction (raises :class:`JournalError`)."""
        with self._lock:
            if self.held is not None:
                self.release()
            rows = self.rows  # the same batch stays: recorders append to it directly
            if not rows or self.closed:
                return
            try:
                con = self._con
                con.execute("begin")
                _insert(con, rows)
                con.execute("commit")
            except sqlite3.Error as exc:
                try:
                    self._con.execute("rollback")
                except sqlite3.Error:
                    pass
                raise JournalError(f"{self.path}: cannot write the journal: {exc}") from None
            self.commits += 1
            self.written += len(rows)
            rows.clear()
            self._last = time.monotonic()

    def close(self, wait: bool = True) -> None:
        """Commit what is left and close the file (idempotent). Closing the last connection
        makes SQLite copy the WAL into the file and flush it to disk; ``wait=False`` leaves
        that to a thread the interpreter waits for at exit (:meth:`wait_closed`): every
        record is committed when this returns, so only the file's tidying is left."""
        if self.closed:
            return
        try:
            self.commit()
        finally:
            with self._lock:
                self.closed = True
                if wait:
                    self._con.close()  # the last connection: SQLite checkpoints the WAL into the file
                else:  # sqlite3 releases the interpreter while it checkpoints: the process goes on
                    self._closer = threading.Thread(target=self._con.close, name="plansys-journal-close")
                    self._closer.start()

    def wait_closed(self) -> None:
        """Wait for a :meth:`close` with ``wait=False`` to finish (at once otherwise)."""
        if self._closer is not None:
            self._closer.join()

    def abandon(self) -> None:
        """Close without committing the batch (what a killed process leaves; for tests)."""
        with self._lock:
            self.rows.clear()
            self.held = None
            self.closed = True
            self._con.close()


class NewJournal:
    """A new journal file made in a thread while the mission is read and planned.

    Why: making a SQLite file a WAL database waits for the disk five times (a few ms each),
    before the mission's first step otherwise. Refuses at once a path where a journal is
    (:func:`refuse_existing`); :meth:`take` waits for the file (raising the
    :class:`JournalError` of its making); :meth:`discard` removes it when the mission never
    started (no mission record is in it then)."""

    def __init__(self, path: str | os.PathLike, sync: str = "normal") -> None:
        if sync not in SYNC:
            raise JournalError(f"--journal-sync must be {' or '.join(SYNC)}, not {sync!r}")
        refuse_existing(path)
        self.path = str(path)
        self._writer: Writer | None = None
        self._error: JournalError | None = None
        self._taken = False
        self._thread = threading.Thread(
            target=self._make, args=(sync,), name="plansys-journal-new", daemon=True
        )
        self._thread.start()

    def _make(self, sync: str) -> None:
        try:
            self._writer = Writer(self.path, create=True, sync=sync)
        except JournalError as exc:
            self._error = exc

    def take(self) -> Writer:
        """The file's writer, once made (:class:`JournalError` when it could not be)."""
        self._thread.join()
        if self._error is not None:
            raise self._error
        assert self._writer is not None and not self._taken, "a new journal is taken once"
        self._taken = True
        return self._writer

    def discard(self) -> None:
        """Remove the file unless :meth:`take` gave it to a mission (idempotent)."""
        if self._taken:
            return
        self._taken = True
        self._thread.join()
        if self._writer is not None:
            self._writer.abandon()
            for suffix in ("", "-wal", "-shm"):
                try:
                    os.unlink(self.path + suffix)
                except FileNotFoundError:
                    pass


def _insert(con: sqlite3.Connection, rows: list[tuple]) -> None:
    """Insert ``rows`` (records without their ``seq``) in order, :data:`_CHUNK` a statement."""
    full = len(rows) - len(rows) % _CHUNK
    if full:
        flat = list(chain.from_iterable(rows[:full]))
        step = 7 * _CHUNK
        con.executemany(_INSERT_CHUNK, [flat[i : i + step] for i in range(0, len(flat), step)])
    if full < len(rows):
        con.executemany(_INSERT, rows[full:])


def _check_format(con: sqlite3.Connection, path: str) -> int:
    """The journal's format (:class:`JournalError` when it is not one this plansys reads)."""
    try:
        row = con.execute("select value from meta where key = 'format'").fetchone()
    except sqlite3.Error as exc:
        raise JournalError(f"{path}: not a plansys journal ({exc})") from None
    if row is None:
        raise JournalError(f"{path}: not a plansys journal (no format record)")
    if row[0] not in {str(f) for f in READABLE}:
        raise JournalError(
            f"{path}: journal format {row[0]}, this plansys reads formats "
            f"{', '.join(map(str, READABLE))} (a newer plansys wrote it?)"
        )
    return int(row[0])


def open_reader(path: str | os.PathLike) -> sqlite3.Connection:
    """A read-only connection to a journal (format checked; :class:`JournalError`)."""
    p = str(path)
    if not Path(p).is_file():
        raise JournalError(f"{p}: no such journal")
    try:
        con = sqlite3.connect(f"file:{Path(p).resolve()}?mode=ro", uri=True, check_same_thread=False)
    except sqlite3.Error as exc:
        raise JournalError(f"{p}: cannot read the journal: {exc}") from None
    try:
        names = {r[0] for r in con.execute("select name from sqlite_master where type = 'table'")}
    except sqlite3.DatabaseError as exc:
        con.close()
        raise JournalError(f"{p}: not a plansys journal ({exc})") from None
    if not {"meta", "records"} <= names:
        con.close()
        raise JournalError(f"{p}: not a plansys journal (no records table)")
    _check_format(con, p)
    return con


def read_records(path: str | os.PathLike) -> Iterator[Record]:
    """Every record of the journal at ``path``, in order (:class:`JournalError`)."""
    con = open_reader(path)
    try:
        cur = con.execute("select session, ex, kind, action, t, info, data from records order by seq")
        yield from _unpacked(cur)
    except sqlite3.DatabaseError as exc:
        raise JournalError(f"{path}: the journal is damaged: {exc}") from None
    finally:
        con.close()


def _unpacked(rows: Iterator[tuple]) -> Iterator[Record]:
    """The records of ``rows`` (without seq), packed ones given back one by one, numbered
    in order from 1 (module docstring)."""
    seq = 0
    for row in rows:
        kind = row[2]
        if kind == "run":
            session, ex, _, action, t, info, data = row
            yield Record(seq + 1, session, ex, "state", action, t, "dispatching", None)
            seq += 1
            if data is not None:
                seq += 1
                yield Record(seq, session, ex, "kb", action, t, "start", data)
            seq += 1
            yield Record(seq, session, ex, "state", action, t, "running", info)
        elif kind == "done":
            session, ex, _, action, t, info, data = row
            yield Record(seq + 1, session, ex, "kb", action, t, "end", data)
            seq += 2
            yield Record(seq, session, ex, "state", action, t, "succeeded", info)
        else:
            seq += 1
            yield Record(seq, *row)
