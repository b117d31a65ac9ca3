"""A UP worker that hits its memory limit answers ``memout`` with a message, not ``error``.

The limit is the worker's RLIMIT_AS (``Planner(memory_limit_mb=...)``, ``--memory``). It
shows in three ways: Python raises MemoryError inside the engine, a native engine dies
(glibc "cannot allocate memory", C++ ``bad_alloc``, Rust "memory allocation of N bytes
failed"), or the worker cannot even import unified-planning under it. Each is a
``memout`` naming the limit.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import psutil

from plansys.pddl import parse_domain, parse_problem
from plansys.planner import Planner
from plansys.planner.worker import Worker, out_of_memory_sign

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from gen_scaled import FAMILIES, problem_text  # noqa: E402


def _factory(size: int):
    d = parse_domain(FAMILIES["factory"].domain())
    return d, parse_problem(problem_text("factory", size), domain=d)


def test_the_signs_of_memory_running_out_are_recognised():
    assert out_of_memory_sign("x\ncannot allocate memory for thread-local data: ABORT") is not None
    assert out_of_memory_sign("memory allocation of 4096 bytes failed") is not None
    assert out_of_memory_sign("terminate called after throwing an instance of 'std::bad_alloc'") is not None
    assert out_of_memory_sign("Traceback ...\nMemoryError") is not None
    assert out_of_memory_sign("ImportError: libfoo.so: failed to map segment from shared object") is not None
    assert out_of_memory_sign("ValueError: unknown object k1") is None


def test_a_worker_that_cannot_start_under_a_tiny_limit_reports_memout():
    d, p = _factory(10)
    with Planner("pyperplan", workers=1, timeout=20.0, memory_limit_mb=64) as planner:
        res = planner.solve(d, p)
    assert res.status == "memout", res.message
    assert "64 MB" in res.message and "memory" in res.message


def test_an_engine_that_allocates_past_the_limit_reports_memout():
    probe = Worker()  # the limit sits just above what a warm worker needs
    try:
        probe.wait_ready(time.monotonic() + 60)
        warm_mb = psutil.Process(probe.pid).memory_info().vms // 2**20
    finally:
        probe.close()
    limit = warm_mb + 40
    d, p = _factory(1000)  # pyperplan's grounding needs hundreds of MB more
    with Planner("pyperplan", workers=1, timeout=30.0, memory_limit_mb=limit) as planner:
        res = planner.solve(d, p)
        alive = [pid for pid in planner.worker_pids() if psutil.pid_exists(pid)]
    assert res.status == "memout", res.message
    assert f"{limit} MB" in res.message
    assert res.plan is None and alive  # the planner still has a live worker to serve the next solve
