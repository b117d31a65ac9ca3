"""The monitor's stream between the executor's process and the UI process (standard library only).

Why marshal and batches: the executor's process must spend almost nothing on the monitor,
so its sender thread turns a whole batch (everything the run did in the last 50 ms) into
plain tuples with one C-level attribute getter per event and writes it with **one**
``marshal.dumps`` (about 0.2 µs per event, ten times cheaper than pickling the events).
Both ends are the same interpreter (the UI process is started with ``sys.executable``),
so marshal's version-specific format is not a concern.

Frames: a 4-byte big-endian length, then a marshalled tuple whose first item names it:

* ``("hello", plan_rows, kb, hold)``: the planned actions ``(name, args, start, duration)``,
  the knowledge ``(objects, facts, fluents, goal)`` and whether the view stays on screen
  after the end (until ``q``);
* ``("batch", now, events, kb_diff)``: the clock's time, the events as tuples (see
  :data:`EVENT_FIELDS`), and the knowledge's net change since the last batch or ``None``
  (:class:`KbDiff` as a tuple);
* ``("end", hold)``: the run is over (or the parent closes the view).

The UI answers with text lines: ``ready`` (on screen), ``cancel`` (the user asked to cancel
the run), ``quit`` (the view closes; the run goes on), ``shown`` (the end is drawn).
"""

from __future__ import annotations

import json
import marshal
import struct
from operator import attrgetter
from typing import Any, NamedTuple

__all__ = [
    "EVENT_FIELDS",
    "KbDiff",
    "encode_events",
    "decode_events",
    "frame",
    "FrameReader",
]

EVENT_FIELDS = (
    "t",
    "event",
    "action_id",
    "name",
    "args",
    "message",
    "data",
    "state",
    "planned_start",
    "duration",
    "progress",
    "executor",
    "revision",
)
_get = attrgetter(*EVENT_FIELDS)
_HEADER = struct.Struct(">I")


class KbDiff(NamedTuple):
    """The knowledge base's net change between two samples (``None``: unchanged part)."""

    added: frozenset = frozenset()
    removed: frozenset = frozenset()
    fluents: dict = {}  # key -> new value
    fluents_gone: tuple = ()
    objects: dict | None = None  # the whole name -> type table when it changed
    goal: str | None = None


def _plain(ev: Any) -> tuple:
    """An event with a plan (``plan_accepted``, ``replan``): its plan as plain tuples."""
    plan = tuple((a.action_id, a.name, tuple(a.args), a.start, a.duration) for a in ev.plan)
    return (*_get(ev), plan)


def encode_events(events: list) -> list:
    """Events as marshal-able tuples; one C call per event, a Python step only for plans."""
    return [_get(e) if e.plan is None else _plain(e) for e in events]


def decode_events(rows: list) -> list:
    """Tuples back into :class:`~plansys.executor.events.Event` objects (the model reads them)."""
    from plansys.executor.events import Event, PlannedAction

    out = []
    for row in rows:
        if len(row) > len(EVENT_FIELDS):
            plan = tuple(PlannedAction(*p) for p in row[-1])
            out.append(Event(*row[:-1], plan=plan))
        else:
            out.append(Event(*row))
    return out


def _safe(obj: Any) -> Any:
    """A structure marshal refuses (an extra's value that is not plain data), made plain."""
    return json.loads(json.dumps(obj, default=str))


def frame(obj: tuple) -> bytes:
    """One frame: length + marshal. Non-plain extras are turned into text, never refused."""
    try:
        body = marshal.dumps(obj)
    except ValueError:
        if obj and obj[0] == "batch":
            kind, now, events, diff = obj
            events = [(*e[:6], _safe(e[6]), *e[7:]) for e in events]
            body = marshal.dumps((kind, now, events, diff))
        else:
            body = marshal.dumps(_safe(obj))
    return _HEADER.pack(len(body)) + body


class FrameReader:
    """Splits a byte stream into decoded frames (``feed(data) -> list of tuples``)."""

    def __init__(self) -> None:
        self._buf = bytearray()

    def feed(self, data: bytes) -> list:
        buf = self._buf
        buf += data
        out = []
        pos = 0
        while len(buf) - pos >= 4:
            (n,) = _HEADER.unpack_from(buf, pos)
            if len(buf) - pos - 4 < n:
                break
            out.append(marshal.loads(bytes(buf[pos + 4 : pos + 4 + n])))
            pos += 4 + n
        del buf[:pos]
        return out
