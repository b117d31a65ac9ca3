"""The mission's side of its change stream: sampled, never per event, and one for all readers.

Why the monitor's samplers: a subscriber to the engine's events costs the mission for every
event (the monitor measured +17 % CPU on a 1,000-action dry run), and one per reader would
grow with the readers. So the mission keeps what the terminal monitor keeps in its process:
a sampler of the executor's records (:class:`~plansys.monitor.records.RecordSampler`) and of
the knowledge base (:class:`~plansys.monitor.feed.KbSampler`), sampled at most
:data:`~plansys.monitor.feed.MAX_HZ` times a second *while someone is attached*, and nothing
otherwise. The samples are taken on the mission's clock thread, between two of its callbacks
(the clock's checkpoint): every change is made there, and a sampler thread of its own would
compete with the engine for the interpreter (a thread preempted while it holds the GIL
stalls the engine for a whole scheduling delay when the cores are busy). A thread only
covers the clock's idle time (a real clock waiting for the next event). A batch is what
changed since the previous one, numbered (``seq``); the clock thread only appends it to an
outbox, and the feed's thread encodes it (JSON, zlib for a long one) and publishes it, once
whatever the number of readers (Zenoh fans it out), in order (:meth:`ServiceFeed.flush`):
encoding a plan's first batch (1,000 actions: 55 kB of JSON) costs many times what
sampling it does (3.7 ms against 0.24 ms at load 11), and zlib and Zenoh's put release the
interpreter. Whatever says a batch is in the stream (a snapshot, a
command's answer, the service's end) flushes the outbox first. The feed also keeps the whole state as
of its last batch, so a reader that attaches gets a snapshot consistent with the batches
that follow it (a sample is taken, the snapshot is the sampler's own state then).

Several executions (a mission that goes on after its goal, a shell's runs) are one stream:
their records are numbered on (index, id and plan revision offset by the earlier ones).
"""

from __future__ import annotations

import threading
import time
from typing import Any

from plansys.monitor.feed import MAX_HZ, KbSampler
from plansys.monitor.records import RecordSampler

__all__ = ["ServiceFeed"]


def _keys(keys: Any) -> list:
    return [list(k) for k in keys]


class ServiceFeed:
    """Samples a mission (its knowledge base ``pe`` and the executors :meth:`watch` gives)
    into numbered batches, encoded by ``encode(batch) -> bytes`` and handed to
    ``send(bytes)`` where they are sampled (module docstring); ``send`` must not raise."""

    def __init__(self, pe: Any, send: Any, encode: Any, hz: float = MAX_HZ) -> None:
        self.pe = pe
        self.send = send
        self.encode = encode
        self.period = 1.0 / min(float(hz), MAX_HZ)
        self.kb = KbSampler(pe)
        self._initial = self.kb.initial()
        self._objects = dict(self._initial[0])
        self._goal = self._initial[3]
        self._metric_value = self._initial[5]
        self.seq = 0
        self._lock = threading.Lock()  # one sample at a time (sender thread, snapshots, commands)
        self._sampler: RecordSampler | None = None
        self._executor: Any = None
        self._offset = 0  # records of the earlier executions
        self._id_offset = 0
        self._rev_offset = 0
        self._cols: list[list] = [[] for _ in range(7)]  # index, id, name, args, start, duration, revision
        self._rows: dict[int, list] = {}  # index -> the last row sent
        self._plan_started: float | None = None
        self._end: list | None = None
        self._now: float | None = None
        self.readers = 0
        self._last = 0.0  # time.monotonic() of the last sample
        self._clock: Any = None
        self._unhook: Any = None
        self.views: Any = None  # a ViewSampler (plansys.service.views): the graph and the world
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._outbox: list[dict] = []  # batches sampled, not sent yet (oldest first)
        self._send_lock = threading.Lock()  # one sender at a time: batches leave in order

    # ------------------------------------------------------------------ executions
    def watch(self, executor: Any) -> None:
        """Follow ``executor`` from now on (the earlier one's last changes are sampled first)."""
        with self._lock:
            if self._sampler is not None:
                self._sample_locked(publish=True)
                old = self._executor
                self._offset += len(old.records)
                self._id_offset += max((r.id for r in old.records), default=-1) + 1
                self._rev_offset += max((r.plan_revision for r in old.records), default=0)
                self._end = None
            self._executor = executor
            self._sampler = RecordSampler(executor)
        self.follow_clock(executor.clock)

    def follow_clock(self, clock: Any) -> None:
        """Sample between the callbacks of ``clock`` (the mission's), not between another's."""
        if clock is self._clock:
            return
        if self._unhook is not None:
            self._unhook()
        self._clock = clock
        self._unhook = clock.add_checkpoint(self._checkpoint)

    def _checkpoint(self) -> None:
        """On the clock thread, after a callback: a sample when one is due (cheap otherwise)."""
        if self.readers and time.monotonic() - self._last >= self.period:
            self.sample(on_clock=True)

    # ------------------------------------------------------------------ sampling
    def sample(self, publish: bool = True, on_clock: bool = False) -> int:
        """Take a sample now (publish the batch when something changed); the batch number
        the state is at afterwards. ``on_clock``: on the mission's clock thread (a world
        frame may be taken only there)."""
        with self._lock:
            return self._sample_locked(publish, on_clock)

    def sample_recent(self) -> int:
        """The batch number of a sample at most one period old (taken now when the last one
        is older): what a reader's ``sync`` gets, so however many readers ask, the mission
        samples at most :data:`~plansys.monitor.feed.MAX_HZ` times a second for them."""
        with self._lock:
            if time.monotonic() - self._last < self.period:
                return self.seq
            return self._sample_locked(publish=True)

    def _sample_locked(self, publish: bool, on_clock: bool = False) -> int:
        self._last = time.monotonic()
        new = rows = end = None
        if self._sampler is not None:
            n, r, e = self._sampler.sample()
            new, rows, end = self._shift(n, r, e)
        diff = self.kb.diff()
        ex = self._executor
        now = None if ex is None else float(ex.clock.now())
        views = None
        if self.views is not None:
            views = self.views.sample(ex, self._id_offset, self._rev_offset, on_clock)
        if not new and not rows and end is None and diff is None and not views:
            self._now = now
            return self.seq
        self.seq += 1
        batch: dict[str, Any] = {"seq": self.seq, "now": now}
        if views:
            batch.update(views)
        if new:
            started = float(ex.plan_started)
            batch["started"] = self._plan_started = started
            batch["new"] = new
        if rows:
            batch["rows"] = rows
        if end is not None:
            batch["end"] = self._end = end
        if diff is not None:
            batch["kb"] = self._kb(diff)
        self._now = now
        if publish:  # encoded and sent by the sender thread (or whoever flushes first), in order
            self._outbox.append(batch)
            self._wake.set()
        return self.seq

    def flush(self) -> None:
        """Encode and send every batch sampled and not sent yet, in order (any thread: the
        sender thread does it right after each sample; an answer to a reader and the
        service's end do it first, so what they say is in the stream is sent before them)."""
        with self._send_lock:
            out = self._outbox
            while out:
                self.send(self.encode(out.pop(0)))

    def _shift(self, new: Any, rows: list, end: Any) -> tuple:
        """The sampler's tuples numbered on across executions (a fast path for the first)."""
        off, ioff, roff = self._offset, self._id_offset, self._rev_offset
        out_new = None
        if new:
            first, ids, names, argss, starts, durations, revs = new
            if off or ioff or roff:
                ids = [i + ioff for i in ids]
                revs = [r + roff for r in revs]
            first += off
            out_new = [first, ids, names, argss, starts, durations, revs]
            for col, values in zip(self._cols, (range(first, first + len(ids)), *out_new[1:])):
                col.extend(values)
        if off:
            rows = [(row[0] + off, *row[1:]) for row in rows]
        self._rows.update((row[0], row) for row in rows)
        return out_new, rows, (None if end is None else list(end))

    def _kb(self, diff: Any) -> dict:
        added, removed, fluents, gone, objects, goal, metric = diff
        d: dict[str, Any] = {}
        if added:
            d["+"] = _keys(added)
        if removed:
            d["-"] = _keys(removed)
        if fluents:
            d["f"] = [[list(k), v] for k, v in fluents.items()]
        if gone:
            d["f-"] = _keys(gone)
        if objects is not None:
            d["objects"] = self._objects = {
                n: t if isinstance(t, str) else list(t) for n, t in objects.items()
            }
        if goal is not None:
            d["goal"] = self._goal = goal
        if metric is not None:
            d["metric"] = self._metric_value = metric
        return d

    def snapshot(self) -> dict:
        """The whole state as of batch :attr:`seq` (a sample is taken first)."""
        with self._lock:
            self._sample_locked(publish=True)
            kb = self.kb
            return {
                "seq": self.seq,
                "now": self._now,
                "started": self._plan_started,
                "kb": {
                    "objects": self._objects,
                    "facts": _keys(kb._facts),
                    "fluents": [[list(k), v] for k, v in kb._fluents.items()],
                    "goal": self._goal,
                    "metric": self._initial[4],
                    "metric_value": self._metric_value,
                },
                "records": [list(col) for col in self._cols] if self._cols[0] else [],
                "rows": list(self._rows.values()),
                "end": self._end,
                **(self.views.snapshot() if self.views is not None else {}),
            }

    # ------------------------------------------------------------------ the sender thread
    def start(self) -> None:
        self._thread = threading.Thread(target=self._loop, name="plansys-service-feed", daemon=True)
        self._thread.start()

    def set_readers(self, n: int) -> None:
        """How many attached readers follow the stream (it is sampled only while there are
        some; a reader that does not follow asks for a sample when it needs one)."""
        self.readers = n
        if n:
            self._wake.set()

    def _loop(self) -> None:
        """Send what was sampled (woken by each sample); in the clock's idle time, sample
        when the clock thread has not for two periods (while the clock runs, it finds it
        has sampled)."""
        while not self._stop.is_set():
            self._wake.wait(self.period if self.readers else 1.0)
            self._wake.clear()
            if self._stop.is_set():
                break
            try:
                if self.readers and not self._outbox and time.monotonic() - self._last >= 2 * self.period:
                    self.sample()
                self.flush()
            except Exception:  # a sample must never kill the sampler (the mission goes on)
                import logging

                logging.getLogger("plansys.service").exception("sampling the mission failed")

    def close(self) -> None:
        """Stop sampling; what was sampled is sent first."""
        if self._unhook is not None:
            self._unhook()
            self._unhook = None
        self._stop.set()
        self._wake.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        self.flush()
