"""Pause Python's cyclic garbage collector around work that allocates many long-lived
objects and makes no reference cycles. Standard library only.

Why: validating a long plan for the first time grounds every step (a ground action, its
conditions, effects and set view: ~20 tracked objects each) and keeps them in a memo. Each
700 new objects start a young collection, and as the memo grows the collector also walks
the whole heap (the knowledge base of a big problem included) again and again: 1.18 s of
the 1.47 s a 12,784-action plan of patrol at 5,000 objects took (0.31 s paused). Reference
counting still frees everything that is not a cycle while paused; a cycle made meanwhile
is collected after.
"""

from __future__ import annotations

import gc
import threading
from collections.abc import Iterator
from contextlib import contextmanager

_LOCK = threading.Lock()
_DEPTH = 0  # pauses in progress, over all threads
_RESUME = False  # was the collector on when the first of them began?


@contextmanager
def paused_gc() -> Iterator[None]:
    """Run the block with the cyclic collector off; it is turned back on when the last
    overlapping pause (of any thread) ends, and only if it was on when the first began: a
    caller who turned it off keeps it off."""
    global _DEPTH, _RESUME
    with _LOCK:
        if _DEPTH == 0:
            _RESUME = gc.isenabled()
            gc.disable()
        _DEPTH += 1
    try:
        yield
    finally:
        with _LOCK:
            _DEPTH -= 1
            if _DEPTH == 0 and _RESUME:
                gc.enable()
