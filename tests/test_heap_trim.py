"""trim_heap hands the C heap's free memory back where the C library can (glibc) and is a
harmless no-op elsewhere."""

from __future__ import annotations

import sys

import pytest

from plansys.semantics.heap_trim import trim_heap


def test_trim_heap_answers_whether_memory_went_back_and_can_be_called_again():
    got = [trim_heap(), trim_heap()]
    assert all(isinstance(g, bool) for g in got)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc_trim")
def test_memory_freed_below_a_live_block_goes_back_to_the_system_on_glibc():
    import ctypes

    libc = ctypes.CDLL(None)
    if not hasattr(libc, "gnu_get_libc_version"):
        pytest.skip("not glibc")
    import psutil

    libc.malloc.restype, libc.malloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    libc.memset.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_size_t]
    proc = psutil.Process()
    blocks = []
    for _ in range(60_000):  # ~60 MB in 1 KB blocks (below mmap's threshold: the heap itself)
        p = libc.malloc(1024)
        libc.memset(p, 1, 1024)
        blocks.append(p)
    pin = libc.malloc(1024)  # a live block above them: free() alone cannot shrink the heap
    for p in blocks:
        libc.free(p)
    before = proc.memory_info().rss
    assert trim_heap() is True
    after = proc.memory_info().rss
    libc.free(pin)
    assert before - after > 30 * 2**20
