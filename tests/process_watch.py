"""Watching a child process from a test: the processes it started, seen while it ran."""

from __future__ import annotations

import time

import psutil


def descendants_until_exit(proc, every: float = 0.01) -> set[int]:
    """Poll ``proc`` (a ``subprocess.Popen``) until it exits; the pids of every descendant
    seen meanwhile (a test then checks that none of them is still alive)."""
    ps = psutil.Process(proc.pid)
    seen: set[int] = set()
    while proc.poll() is None:
        try:
            seen |= {c.pid for c in ps.children(recursive=True)}
        except psutil.Error:  # it ended between the poll and the read
            pass
        time.sleep(every)
    return seen
