"""The mission as a service: an attached shell's answers, and what readers cost a mission.

Run: ``python benchmarks/bench_service.py [answer|readers|all] [--quick]``. Every figure is
printed beside its baseline from the same run, with the machine's load:

1. ``answer``: a mission with 10,002 facts (the two-chains mission with chains of 2,500
   tasks, ``tests/journal_support.py``) runs in its own process (``plansys run --dry-run
   --realtime --serve EP``); here a shell attaches (``plansys.shell.Session`` over a
   ``MissionClient``, as ``plansys shell --attach EP`` builds it) and ``get problem
   predicates`` is timed (median of 20), beside the same command in a local shell on the
   same problem; then the whole ``plansys shell --attach EP -c 'get problem predicates'``
   command (spawn to exit). Target: <= 100 ms for the answer.
2. ``readers``: a 1,000-action dry run (the executor benchmark's shuttle, simulated time)
   served in this process, with 5 attached readers (``plansys shell --attach EP`` processes
   reading a pipe), against the same run with nobody attached, and against no service at
   all; interleaved, median of 9 (``--quick``: 5) of the run's wall time. Target: <= 5 %.
   Beside it the same for a 5,000-action dry run (median of 5; ``--quick``: 3), where the
   readers' fixed cost (the plan's first batch, the attached sessions) is a smaller share.
"""

from __future__ import annotations

import io
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

from tests.journal_support import plansys_command, write_mission  # noqa: E402
from tests.remote_support import endpoint, free_port  # noqa: E402


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def med(xs: list[float]) -> float:
    return statistics.median(xs)


# ---------------------------------------------------------------------------------- answer
def bench_answer(quick: bool) -> None:
    from plansys.service.client import MissionClient
    from plansys.shell.commands import execute_line
    from plansys.shell.session import Session

    reps = 10 if quick else 20
    with tempfile.TemporaryDirectory() as tmp:
        d, p, plan = write_mission(Path(tmp), length=2_500, duration=5.0)
        ep = endpoint(free_port())
        proc = subprocess.Popen(
            [
                *plansys_command(),
                "run",
                str(d),
                str(p),
                "--plan",
                str(plan),
                "--dry-run",
                "--realtime",
                "--serve",
                ep,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            t0 = time.perf_counter()
            client = None
            while client is None:
                try:
                    client = MissionClient.attach(ep, timeout=2.0)
                except Exception:
                    if proc.poll() is not None or time.perf_counter() - t0 > 60:
                        raise
            attach_s = time.perf_counter() - t0
            out = io.StringIO()
            s = Session([], attached=client, out=out, err=io.StringIO())
            local = Session([str(d)], str(p), out=io.StringIO(), err=io.StringIO())
            facts = len(client.pe.state.facts)
            times, local_times = [], []
            for _ in range(reps):
                out.seek(0), out.truncate()
                t = time.perf_counter()
                assert execute_line(s, "get problem predicates")
                times.append(time.perf_counter() - t)
                t = time.perf_counter()
                execute_line(local, "get problem predicates")
                local_times.append(time.perf_counter() - t)
            lines = out.getvalue().count("\n")
            s.close()
            local.close()
            cli = []
            for _ in range(3):
                t = time.perf_counter()
                r = subprocess.run(
                    [*plansys_command(), "shell", "--attach", ep, "-c", "get problem predicates"],
                    capture_output=True,
                    text=True,
                    timeout=60,
                )
                cli.append(time.perf_counter() - t)
                assert r.returncode == 0, r.stderr
        finally:
            proc.kill()
            proc.wait()
    print(
        f"answer: `get problem predicates` attached to a running {facts:,}-fact mission ({lines:,} lines): "
        f"median {med(times) * 1e3:.1f} ms (max {max(times) * 1e3:.1f}; target <= 100 ms), a local shell on the "
        f"same problem {med(local_times) * 1e3:.1f} ms ({load()})"
    )
    print(
        f"  attaching (snapshot, the copy built) {attach_s * 1e3:.0f} ms while the mission started; the whole "
        f"`plansys shell --attach EP -c 'get problem predicates'` median {med(cli) * 1e3:.0f} ms"
    )


# ---------------------------------------------------------------------------------- readers
def _shuttle(n: int):
    from bench_executor import SIMPLE2, SIMPLE2_PROBLEM, shuttle_plan

    from plansys.domain_expert import DomainExpert
    from plansys.problem_expert import ProblemExpert

    de = DomainExpert(SIMPLE2)
    pe = ProblemExpert(de)
    pe.load_problem(SIMPLE2_PROBLEM)
    return de, pe, shuttle_plan(n)


def _run_once(n: int, mode: str, readers: list, ep: str | None) -> tuple[float, float, float]:
    """``(wall, clock thread CPU, process CPU)`` seconds of the run (its executor's
    ``run()``): ``mode`` "plain", "served" (no reader) or "readers" (the ``readers``
    processes attach first)."""
    import gc

    from plansys.execution.dryrun import dry_run_registry
    from plansys.mission import MissionSpec, build_mission

    de, pe, plan = _shuttle(n)
    spec = MissionSpec(dry_run=True, serve=ep if mode != "plain" else None)
    m = build_mission(spec, de, pe, plan, registry=dry_run_registry())
    try:
        if mode == "readers":
            procs = [
                subprocess.Popen(
                    [*plansys_command(), "shell", "--attach", ep],
                    stdin=subprocess.PIPE,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.DEVNULL,
                    text=True,
                )
                for _ in range(5)
            ]
            readers.extend(procs)
            for proc in procs:  # each answers a command: attached, its copy built, idle at its input
                proc.stdin.write("get problem goal\n")
                proc.stdin.flush()
                line = proc.stdout.readline()
                if not line.startswith("Goal"):
                    raise RuntimeError(f"a reader did not attach: {line!r}")
            if m.service.readers < 5:
                raise RuntimeError(f"only {m.service.readers} of 5 readers attached")
        ex = m.executor(plan)
        gc.collect()
        c0, p0, t = time.thread_time(), time.process_time(), time.perf_counter()
        res = ex.run()
        wall, cpu, proc_cpu = time.perf_counter() - t, time.thread_time() - c0, time.process_time() - p0
        assert res.succeeded, res.message
        return wall, cpu, proc_cpu
    finally:
        m.end(None)
        for proc in readers:
            proc.stdin.close()
        for proc in readers:
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        readers.clear()


def bench_readers(quick: bool) -> None:
    _readers(1_000, 5 if quick else 9)  # the target's figure
    _readers(5_000, 3 if quick else 5)  # beside it: a longer mission, the readers' fixed cost weighs less


def _readers(n: int, reps: int) -> None:
    runs: dict[str, list[tuple[float, float, float]]] = {"plain": [], "served": [], "readers": []}
    for _ in range(reps):
        for mode in runs:
            ep = endpoint(free_port())
            runs[mode].append(_run_once(n, mode, [], ep))
    walls = {k: [w for w, _, _ in v] for k, v in runs.items()}
    cpus = {k: med([c for _, c, _ in v]) for k, v in runs.items()}
    procs = {k: med([pc for _, _, pc in v]) for k, v in runs.items()}
    p, s, r = (med(walls[k]) for k in ("plain", "served", "readers"))
    print(
        f"readers: a {n:,}-action dry run (simulated time), wall of its run (median of {reps}, interleaved, {load()}): "
        f"no service {p * 1e3:.0f} ms, served with nobody attached {s * 1e3:.0f} ms ({(s / p - 1) * 100:+.1f} %), "
        f"5 attached shells {r * 1e3:.0f} ms ({(r / p - 1) * 100:+.1f} % against no service, "
        f"{(r / s - 1) * 100:+.1f} % against served; {'target <= 5 %' if n == 1_000 else 'the target is the 1,000-action figure'})"
    )
    print(
        "  spreads (min-max ms): "
        + ", ".join(f"{k} {min(v) * 1e3:.0f}-{max(v) * 1e3:.0f}" for k, v in walls.items())
        + "; the clock thread's CPU: "
        + ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in cpus.items())
        + "; the mission process's CPU (its service's threads too): "
        + ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in procs.items())
    )


def main() -> None:
    quick = "--quick" in sys.argv
    which = [a for a in sys.argv[1:] if not a.startswith("-")] or ["all"]
    if "all" in which:
        which = ["answer", "readers"]
    for w in which:
        {"answer": bench_answer, "readers": bench_readers}[w](quick)


if __name__ == "__main__":
    main()
