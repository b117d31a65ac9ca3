"""The mission as a service: an attached shell's answers, and what readers cost a mission.

Run: ``python benchmarks/bench_service.py [answer|readers|all] [--quick] [--base REV] [--reps N]``. Every figure is
printed beside its baseline from the same run, with the machine's load:

1. ``answer``: a mission with 10,002 facts (the two-chains mission with chains of 2,500
   tasks, ``tests/journal_support.py``) runs in its own process (``plansys run --dry-run
   --realtime --serve EP``); here a shell attaches (``plansys.shell.Session`` over a
   ``MissionClient``, as ``plansys shell --attach EP`` builds it) and ``get problem
   predicates`` is timed (median of 20), beside the same command in a local shell on the
   same problem; then the whole ``plansys shell --attach EP -c 'get problem predicates'``
   command (spawn to exit). Target: <= 100 ms for the answer.
2. ``readers``: a 1,000-action dry run (the executor benchmark's shuttle, simulated time)
   served, with 5 attached readers (``plansys shell --attach EP`` processes that attach
   before the run starts, each answers a command, then sits at its input as a person's shell
   sits at its prompt), against the same run with nobody attached, and against no service
   at all. Every arm runs in a fresh process (after an untimed warm-up run in it), the arms
   interleaved in ABBA order; median of 9 rounds (``--quick``: 5; ``--reps N``) of the run's
   wall time, the per-round spread and the load range. Target: <= 5 %. Beside it the same for
   a 5,000-action dry run (half the rounds, at least 3). ``--base REV``: the same arms for
   plansys at git revision ``REV`` (extracted with ``git archive``), in the same rounds.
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
if os.environ.get("PLANSYS_BENCH_TREE"):  # an arm of --base REV: that revision's plansys and tests
    sys.path.insert(0, os.environ["PLANSYS_BENCH_TREE"])

from bench_args import parse_args  # noqa: E402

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
                    client = MissionClient.attach(ep, timeout=2.0, follow=False)  # as the shell does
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


def _run_once(n: int, mode: str) -> tuple[float, float, float]:
    """``(wall, clock thread CPU, process CPU)`` seconds of the run (its executor's
    ``run()``): ``mode`` "plain", "served" (no reader) or "readers" (5 ``plansys shell
    --attach EP`` processes attach first, each answers a command, then sits at its input)."""
    import gc

    from plansys.execution.dryrun import dry_run_registry
    from plansys.mission import MissionSpec, build_mission

    ep = endpoint(free_port())
    de, pe, plan = _shuttle(n)
    spec = MissionSpec(dry_run=True, serve=ep if mode != "plain" else None)
    m = build_mission(spec, de, pe, plan, registry=dry_run_registry())
    readers: list = []
    try:
        if mode == "readers":
            readers += [
                subprocess.Popen(
                    [*plansys_command(), "shell", "--attach", ep],
                    stdin=subprocess.PIPE,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.DEVNULL,
                    text=True,
                )
                for _ in range(5)
            ]
            for proc in readers:  # each answers a command: attached, its copy built, idle at its input
                proc.stdin.write("get problem goal\n")
                proc.stdin.flush()
                line = proc.stdout.readline()
                if not line.startswith("Goal"):
                    raise RuntimeError(f"a reader did not attach: {line!r}")
            if m.service.readers < 5:
                raise RuntimeError(f"only {m.service.readers} of 5 readers attached")
            time.sleep(0.3)  # their start-up is over: the run is timed against idle shells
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


def _arm_main(n: int, mode: str) -> None:
    """A child process's arm (``_arm N MODE``): an untimed warm-up run, then the timed one,
    printed as ``wall cpu proc_cpu``."""
    _run_once(n, "plain")
    print(*_run_once(n, mode))


def _tree_env(rev: str | None, into: Path) -> dict:
    """The child environment that runs plansys from git revision ``rev`` (its files
    extracted into ``into``; None: this tree)."""
    env = dict(os.environ)
    if rev is None:
        return env
    into.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    env["PYTHONPATH"] = str(into) + os.pathsep + env.get("PYTHONPATH", "")
    env[_TREE] = str(into)
    return env


_TREE = "PLANSYS_BENCH_TREE"
"""In an arm's child: the plansys tree it runs (``--base``), first on its path."""


def _arm(env: dict, n: int, mode: str) -> tuple[float, float, float]:
    r = subprocess.run(
        [sys.executable, str(HERE / "bench_service.py"), "_arm", str(n), mode],
        env=env,
        cwd=env.get(_TREE) or tempfile.gettempdir(),  # not this tree: python -m puts the cwd first
        capture_output=True,
        text=True,
        timeout=600,
    )
    if r.returncode != 0:
        raise RuntimeError(f"an arm ({mode}, {n}) failed: {r.stderr[-2000:]}")
    wall, cpu, proc = map(float, r.stdout.split()[-3:])
    return wall, cpu, proc


def bench_readers(quick: bool, base: str | None = None, reps: int | None = None) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        sides = {"this tree": _tree_env(None, Path(tmp) / "this")}
        if base:
            sides[base] = _tree_env(base, Path(tmp) / "base")
        _readers(1_000, reps or (5 if quick else 9), sides)  # the target's figure
        _readers(
            5_000, max(3, (reps or (3 if quick else 5)) // 2), sides
        )  # the readers' fixed cost weighs less


def _readers(n: int, reps: int, sides: dict) -> None:
    """Every arm in a fresh process (nothing of one arm's sessions left in the next), the
    arms of every side interleaved in ABBA order, medians of ``reps`` rounds."""
    modes = ("plain", "served", "readers")
    arms = [(side, mode) for side in sides for mode in modes]
    runs: dict = {a: [] for a in arms}
    loads = [os.getloadavg()[0]]
    for k in range(reps):
        for side, mode in arms if k % 2 == 0 else arms[::-1]:
            runs[side, mode].append(_arm(sides[side], n, mode))
        loads.append(os.getloadavg()[0])
    ld = f"load {min(loads):.2f}-{max(loads):.2f}"
    for side in sides:
        walls = {m: [w for w, _, _ in runs[side, m]] for m in modes}
        cpus = {m: med([c for _, c, _ in runs[side, m]]) for m in modes}
        procs = {m: med([pc for _, _, pc in runs[side, m]]) for m in modes}
        p, s, r = (med(walls[m]) for m in modes)
        per_round = sorted((b / a - 1) * 100 for a, b in zip(walls["plain"], walls["readers"]))
        print(
            f"readers [{side}]: a {n:,}-action dry run (simulated time), wall of its run (median of {reps}, "
            f"ABBA-interleaved, each arm a fresh process, {ld}): no service {p * 1e3:.1f} ms, served with nobody "
            f"attached {s * 1e3:.1f} ms ({(s / p - 1) * 100:+.1f} %), 5 attached shells {r * 1e3:.1f} ms "
            f"({(r / p - 1) * 100:+.1f} % against no service, {(r / s - 1) * 100:+.1f} % against served; "
            f"{'target <= 5 %' if n == 1_000 else 'the target is the 1,000-action figure'}; per round "
            f"{', '.join(f'{x:+.0f}' for x in per_round)} %)"
        )
        print(
            "  spreads (min-max ms): "
            + ", ".join(f"{k} {min(v) * 1e3:.0f}-{max(v) * 1e3:.0f}" for k, v in walls.items())
            + "; the clock thread's CPU: "
            + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in cpus.items())
            + "; the mission process's CPU (its service's threads too): "
            + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in procs.items())
        )


def main() -> None:
    args = sys.argv[1:]
    if args[:1] == ["_arm"]:
        _arm_main(int(args[1]), args[2])
        return
    which, quick, base, reps = parse_args(["answer", "readers"])
    for w in which:
        if w == "readers":
            bench_readers(quick, base, reps)
        else:
            bench_answer(quick)


if __name__ == "__main__":
    main()
