"""Hand the C heap's free memory back to the system between the phases of a big solve.
Standard library only.

Why: glibc's malloc keeps memory a process freed for reuse, so a phase that frees much (a
goal agenda's subproblems, the validator's walk of a long plan) leaves the resident size
where that phase peaked, and the next phase (Kairos's parse and validation of the merged
plan) adds its own on top: patrol at 1,000 objects, RSS 106 -> 36 MB after a search.
"""

from __future__ import annotations

import sys

_TRIM = None  # malloc_trim, or False where there is none (not glibc)


def trim_heap() -> bool:
    """``malloc_trim(0)`` where the C library has it (glibc); returns whether memory was
    handed back. A no-op elsewhere."""
    global _TRIM
    if _TRIM is None:
        _TRIM = False
        if sys.platform.startswith("linux"):
            import ctypes

            try:  # (the process's own symbols: the C library it runs on)
                fn = ctypes.CDLL(None).malloc_trim
                fn.argtypes, fn.restype = [ctypes.c_size_t], ctypes.c_int
                _TRIM = fn
            except (OSError, AttributeError):  # musl and others: no malloc_trim
                pass
    return bool(_TRIM(0)) if _TRIM else False
