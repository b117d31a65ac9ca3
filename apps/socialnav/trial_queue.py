"""One pool of trial workers for every part of a run, fed ahead of the part that needs them.

Why: the parts of ``plansys experiment all`` run one after another; with a pool per part,
the last trials of a part left a worker idle, and so did the parent while it summarised,
plotted and wrote a part. Here the run submits every part's trials up front (in the order
the parts will ask for them) and the workers keep going while the parent handles a part;
a part asking for its rows moves its own trials to the front of the queue, so the parts
still finish in their order. A trial is a pure function of its task (the workers are
forked from the same parent, as before), and rows are handed back by task, so neither the
worker a trial ran on nor the order trials finished in reaches a row or a summary.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Any


class TrialQueue:
    """Trials on ``jobs`` forked worker processes, by priority: what a part asks for
    (:meth:`rows`) first, then what was submitted ahead (:meth:`submit`), in submission order.

    Entries are keyed by :meth:`Task.key` plus the task's labels (the row a trial returns
    carries its labels); a key submitted twice runs once. Use as a context manager: leaving
    it stops the workers (queued trials nobody asked for are dropped)."""

    def __init__(self, jobs: int, run: Any) -> None:
        import multiprocessing as mp

        from plansys.apps.socialnav import scenarios

        scenarios.warm_up()  # once here, inherited by every forked worker
        self.jobs = max(1, int(jobs))
        self._run = run
        self._pool = mp.get_context("fork").Pool(self.jobs, maxtasksperchild=None)
        self._cond = threading.Condition()
        self._waiting: deque[str] = deque()  # keys not handed to a worker yet, in order
        self._tasks: dict[str, Any] = {}  # key -> task, for every key submitted and not taken
        self._done: dict[str, tuple[bool, Any]] = {}  # key -> (ok, row or exception)
        self._running = 0

    @staticmethod
    def entry(task: Any) -> str:
        return task.key() + repr(task.labels)

    def submit(self, tasks: list) -> None:
        """Queue ``tasks`` behind what is already queued (keys already known: skipped)."""
        with self._cond:
            for t in tasks:
                k = self.entry(t)
                if k not in self._tasks:
                    self._tasks[k] = t
                    self._waiting.append(k)
            self._feed()

    def rows(self, tasks: list, on_row: Any = None) -> list[dict]:
        """The rows of ``tasks`` in their order (run now if not submitted before); their
        trials that have not started go first. ``on_row()`` is called as each arrives."""
        keys = [self.entry(t) for t in tasks]
        with self._cond:
            missing = [k for k in dict.fromkeys(keys) if k not in self._tasks]
            for k, t in zip(keys, tasks):
                if k in missing:
                    self._tasks[k] = t
            mine = set(keys)
            rest = [k for k in self._waiting if k not in mine]
            front = [k for k in dict.fromkeys(keys) if k in self._waiting or k in missing]
            self._waiting = deque(front + rest)
            self._feed()
        out: dict[str, dict] = {}
        for k in dict.fromkeys(keys):
            with self._cond:
                while k not in self._done:
                    self._cond.wait()
                ok, value = self._done.pop(k)
                del self._tasks[k]
            if not ok:
                raise value
            out[k] = value
            if on_row is not None:
                on_row()
        return [out[k] for k in keys]

    def _feed(self) -> None:
        # one trial per worker in flight, plus one queued, so a worker never waits for the parent
        while self._waiting and self._running < self.jobs + 1:
            k = self._waiting.popleft()
            self._running += 1
            self._pool.apply_async(
                self._run,
                (self._tasks[k],),
                callback=lambda row, k=k: self._finish(k, True, row),
                error_callback=lambda exc, k=k: self._finish(k, False, exc),
            )

    def _finish(self, key: str, ok: bool, value: Any) -> None:
        with self._cond:
            self._running -= 1
            self._done[key] = (ok, value)
            self._feed()
            self._cond.notify_all()

    def close(self) -> None:
        with self._cond:
            self._waiting.clear()
        self._pool.terminate()
        self._pool.join()

    def __enter__(self) -> TrialQueue:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
