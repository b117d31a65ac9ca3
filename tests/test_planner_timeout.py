"""Real timeouts: an engine that ignores timeout= is killed with its whole process group,
the result is 'timeout' within the limit + 1 s, and no child process of ours survives."""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

from plansys.planner import Planner

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from factory_problems import factory  # noqa: E402


def _simple():
    from plansys.pddl import read_domain, read_problem

    data = Path(__file__).parent / "data" / "planner"
    d = read_domain(data / "simple_domain.pddl")
    return d, read_problem(data / "simple_problem.pddl", d)


def _watch(planner: Planner, seen: dict, stop: threading.Event) -> None:
    """Record every descendant of every worker while the solve runs."""
    while not stop.is_set():
        for pid in planner.worker_pids():
            try:
                children = psutil.Process(pid).children(recursive=True)
            except psutil.Error:
                continue
            for c in children:  # one child vanishing or not yet exec'd must not hide the others
                try:
                    created, cmd = c.create_time(), " ".join(c.cmdline()[:3])
                except psutil.Error:
                    continue
                before = seen.get(c.pid, (created, ""))[1]
                # keep every command line a pid had (fork, then exec of the aries server)
                seen[c.pid] = (created, cmd if cmd in before else f"{before} {cmd}".strip())
        time.sleep(0.02)


def _alive(pid: int, created: float) -> bool:
    try:
        p = psutil.Process(pid)
        return p.create_time() == created and p.status() != psutil.STATUS_ZOMBIE
    except psutil.Error:
        return False


@pytest.fixture(scope="module")
def planner():
    with Planner(workers=1, prestart=True) as p:
        yield p


@pytest.mark.parametrize("engine", ["tamer", "aries"])
def test_engine_that_cannot_finish_is_killed_at_the_deadline(planner, engine):
    d, p = factory(cars=3, robots=3)
    warm = planner.solve(*_simple(), timeout=30, planner=engine)  # a warm worker first
    assert warm.solved
    old = planner.worker_pids()
    seen: dict = {}
    stop = threading.Event()
    th = threading.Thread(target=_watch, args=(planner, seen, stop), daemon=True)
    th.start()
    t0 = time.monotonic()
    res = planner.solve(d, p, timeout=2.0, planner=engine)
    elapsed = time.monotonic() - t0
    stop.set()
    th.join()
    assert res.status == "timeout", res
    assert elapsed <= 3.0
    assert all(
        not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE for pid in old
    )
    if engine == "aries":
        # the gRPC child existed (caught after its exec, or, when the deadline came right after
        # the worker forked it, as the worker's only child with no command line yet)...
        assert any("aries" in cmd for _, cmd in seen.values()) or len(seen) == 1, seen
    time.sleep(0.2)
    survivors = [(pid, cmd) for pid, (ct, cmd) in seen.items() if _alive(pid, ct)]
    assert survivors == []  # ...and is gone with its worker
    assert planner.worker_pids() and planner.worker_pids() != old  # a fresh worker replaces it
    assert planner.warm_up(timeout=60)  # ...and it becomes usable


def test_workers_run_under_the_memory_limit(planner):
    import resource

    assert planner.warm_up(timeout=60)  # a worker sets its limit before it says it is ready
    pids = planner.worker_pids()
    assert pids
    soft, hard = psutil.Process(pids[0]).rlimit(resource.RLIMIT_AS)
    assert soft == hard == planner.memory_limit_mb * 1024 * 1024


def test_close_leaves_no_process_behind(planner):
    pids = planner.worker_pids()
    assert pids
    planner.close()
    time.sleep(0.1)
    assert [
        pid for pid in pids if psutil.pid_exists(pid) and psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    ] == []
    ours = [c for c in psutil.Process().children(recursive=True) if c.status() != psutil.STATUS_ZOMBIE]
    assert [c.cmdline() for c in ours if "plansys.planner.worker" in " ".join(c.cmdline())] == []


def test_auto_returns_within_half_a_second_of_the_limit_on_a_problem_too_big_to_ground():
    d, p = factory(cars=40, robots=3)
    with Planner() as fresh:
        t0 = time.monotonic()
        res = fresh.solve(d, p, timeout=1.0)
        elapsed = time.monotonic() - t0
        assert res.status in ("timeout", "memout"), res
        assert elapsed <= 1.5
        assert fresh.worker_pids() == []  # Kairos answered (no plan in time): no UP worker started
