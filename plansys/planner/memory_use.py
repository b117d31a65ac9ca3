"""How much memory this process uses now, cheaply enough to read on every solve: its resident
size, and what the C heap has handed out (Kairos's grounding lives there).

Why: the Kairos strategy decides from the growth of the heap since a search started whether
a second search (the LAMA partner) can ground the task beside it within issue 26's memory
bound; Kairos reports its own peak only once a search has ended, and the resident size alone
misleads in a warm process (a grounding that reuses the free memory of an earlier solve does
not grow it: patrol at 1,000 objects, a second search 113 -> 133 MB resident while it held
110 MB of heap).
"""

from __future__ import annotations

import os
import sys

_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096
_MALLINFO2 = None  # glibc's mallinfo2, or False where there is none
# struct mallinfo2's fields, in order (all size_t)
_FIELDS = (
    "arena",
    "ordblks",
    "smblks",
    "hblks",
    "hblkhd",
    "usmblks",
    "fsmblks",
    "uordblks",
    "fordblks",
    "keepcost",
)


def resident_mb() -> float | None:
    """The resident set size of this process in MB (2**20 bytes), or None when it cannot be
    read. Linux: ``/proc/self/statm`` (~12 µs); elsewhere psutil (a core dependency)."""
    try:
        with open("/proc/self/statm", "rb") as f:
            return int(f.read().split()[1]) * _PAGE / 2**20
    except (OSError, ValueError, IndexError):
        pass
    try:
        import psutil

        return psutil.Process().memory_info().rss / 2**20
    except Exception:  # noqa: BLE001 - no measure: the caller decides without one
        return None


def heap_in_use_mb() -> float | None:
    """The bytes the C heap has handed out and not taken back, in MB: glibc's ``mallinfo2``
    (chunks in use in every arena plus mmapped blocks; < 1 µs), or None where there is no
    glibc >= 2.33. Python's small objects (its own arenas) are not in it."""
    global _MALLINFO2
    if _MALLINFO2 is None:
        _MALLINFO2 = False
        if sys.platform.startswith("linux"):
            import ctypes

            class Mallinfo2(ctypes.Structure):
                _fields_ = [(name, ctypes.c_size_t) for name in _FIELDS]

            try:
                fn = ctypes.CDLL(None).mallinfo2
                fn.argtypes, fn.restype = [], Mallinfo2
                _MALLINFO2 = fn
            except (OSError, AttributeError):  # musl, an older glibc
                pass
    if not _MALLINFO2:
        return None
    info = _MALLINFO2()
    return (info.uordblks + info.hblkhd) / 2**20


def in_use_mb() -> float | None:
    """What a search's growth is measured in: :func:`heap_in_use_mb`, else
    :func:`resident_mb` (None when neither can be read)."""
    heap = heap_in_use_mb()
    return heap if heap is not None else resident_mb()
