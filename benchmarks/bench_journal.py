"""The mission's journal: fault trials, overhead, size and resume time (issue 22's targets).

Run: ``python benchmarks/bench_journal.py [faults|overhead|resume|all] [--quick] [--base REV] [--reps N]``.
Every figure is printed beside its baseline from the same run, with the machine's load:

1. ``faults``: 50 trials (``--quick``: 10) of the two-chains mission (40 actions in real
   time, ``tests/journal_support.py``): ``plansys run --journal`` SIGKILLed at a seeded
   random instant of the mission, every third trial's resume killed once and every fifth's
   twice, then resumed to the end. Counted: reached the goal, ``journal check`` passed, each
   effect counter exact (no effect applied twice, none lost). Target: all 50.
2. ``overhead``: ``plansys run --dry-run --plan`` of a 5,000-action plan (the executor
   benchmark's shuttle) with and without ``--journal``, interleaved, wall and CPU of the
   whole command (median of 5; ``--quick``: 3), and the journal's bytes per action.
   Targets: <= 15 % wall, <= 1 KB per action. ``--base REV``: the same for plansys at git
   revision ``REV`` (extracted with ``git archive``), in the same interleaved rounds, printed
   beside this tree's (an A/B of a change).
3. ``resume``: that mission cut short halfway (in this process: run until 2,500 actions
   succeeded, then the journal closed as a killed process leaves it), then ``plansys resume
   --realtime`` in a fresh process: spawn -> the first dispatch of the resumed mission
   (its ``running`` record, committed before the executor starts in real time), beside
   ``python -c pass`` and ``plansys --help``. Target: <= 1 s.

The commands run with a bytecode cache (written by an untimed first run), as an installed
plansys has; this machine's ``PYTHONDONTWRITEBYTECODE`` would make each compile its modules.
"""

from __future__ import annotations

import atexit
import os
import shutil
import sqlite3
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

from bench_args import parse_args  # noqa: E402
from bench_executor import SIMPLE2, SIMPLE2_PROBLEM, shuttle_plan  # noqa: E402

from tests.journal_support import kill_and_resume, plansys_command  # noqa: E402

# The child processes get a bytecode cache, as an installed plansys has (this machine sets
# PYTHONDONTWRITEBYTECODE: without a cache each child compiled ~130 modules, 0.4-0.5 s).
_PYCACHE = tempfile.mkdtemp(prefix="plansys-bench-pycache-")
CHILD_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
CHILD_ENV["PYTHONPYCACHEPREFIX"] = _PYCACHE
atexit.register(shutil.rmtree, _PYCACHE, True)


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def med(xs: list[float]) -> float:
    return statistics.median(xs)


# ---------------------------------------------------------------------------------- faults
def bench_faults(quick: bool) -> None:
    n = 10 if quick else 50
    ok_goal = ok_check = ok_counts = 0
    failures = []
    kills: list[float] = []
    left: list[int] = []
    resume_kills = 0
    t0 = time.monotonic()
    for seed in range(1, n + 1):
        again = 2 if seed % 5 == 0 else 1 if seed % 3 == 0 else 0
        resume_kills += again
        with tempfile.TemporaryDirectory() as tmp:
            got = kill_and_resume(Path(tmp), seed, resume_kills=again)
        kills += got["kills"]
        left += got["records_left"]
        goal = got["resume_code"] == 0
        checked = got["check_code"] == 0 and "the mission ended: succeeded" in got["check"]
        exact = got["counters"] == {"starts ca": 20, "starts cb": 20, "ends ca": 20, "ends cb": 20}
        ok_goal += goal
        ok_check += checked
        ok_counts += exact
        if not (goal and checked and exact):
            failures.append((seed, got))
    print(
        f"faults: {n} trials ({resume_kills} kills while resuming, {len(kills)} kills in all) in "
        f"{time.monotonic() - t0:.0f} s ({load()}): reached the goal {ok_goal}/{n}, journal check passed "
        f"{ok_check}/{n}, every effect counted exactly once {ok_counts}/{n} (target: all)"
    )
    print(
        f"  kill instants after the process's first record: median {med(kills):.3f} s, "
        f"max {max(kills):.3f} s; records the kills left: median {med(left):.0f}, "
        f"min {min(left)}, max {max(left)}"
    )
    for seed, got in failures[:5]:
        print(f"  FAILED seed {seed}: {got}")


# ---------------------------------------------------------------------------------- overhead
def _timed(cmd: list[str], env: dict | None = None, cwd: Path | None = None) -> tuple[float, float]:
    import resource

    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(
        cmd,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=CHILD_ENV if env is None else env,
        cwd=cwd,
    )
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def _shuttle_files(d: Path, n: int) -> tuple[Path, Path, Path]:
    (d / "domain.pddl").write_text(SIMPLE2)
    (d / "problem.pddl").write_text(SIMPLE2_PROBLEM)
    (d / "plan.txt").write_text(shuttle_plan(n).to_text())
    return d / "domain.pddl", d / "problem.pddl", d / "plan.txt"


def _tree_of(rev: str, into: Path) -> dict:
    """The child environment that runs plansys from git revision ``rev`` (its files
    extracted into ``into``, first on the path, its own bytecode cache)."""
    into.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    env = dict(CHILD_ENV)
    env["PYTHONPATH"] = str(into) + os.pathsep + env.get("PYTHONPATH", "")
    env["PYTHONPYCACHEPREFIX"] = str(into / ".pycache")
    return env


def bench_overhead(quick: bool, base_rev: str | None = None, reps: int | None = None) -> None:
    """With ``base_rev`` (``--base REV``): the same rounds for that git revision, interleaved
    with this tree's, and both overheads printed side by side; ``reps`` (``--reps N``):
    rounds (default 5, ``--quick`` 3)."""
    n = 5_000
    reps = reps or (3 if quick else 5)
    base = plansys_command()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        dom, prob, plan = _shuttle_files(d, n)
        cmd = [*base, "run", str(dom), str(prob), "--plan", str(plan), "--dry-run"]
        sides = {"this tree": CHILD_ENV}
        if base_rev:
            sides[base_rev] = _tree_of(base_rev, d / "base")
        plain: dict[str, list[tuple[float, float]]] = {s: [] for s in sides}
        journaled: dict[str, list[tuple[float, float]]] = {s: [] for s in sides}
        size: dict[str, int] = {}
        mission: dict[str, int] = {}
        records: dict[str, int] = {}
        loads: list[float] = []
        for i, env in enumerate(sides.values()):  # the bytecode caches are written
            _timed([*cmd, "--journal", str(d / f"warm-{i}.journal")], env, d)
            loads.append(os.getloadavg()[0])
        runs = [(side, env, journal) for side, env in sides.items() for journal in (False, True)]
        for k in range(reps):  # interleaved, ABBA: a change of load hits every side alike
            for i, (side, env, journal) in enumerate(runs if k % 2 == 0 else runs[::-1]):
                if not journal:
                    plain[side].append(_timed(cmd, env, d))  # (not from this tree: it would come first)
                    continue
                j = d / f"run{k}-{i}.journal"
                journaled[side].append(_timed([*cmd, "--journal", str(j)], env, d))
                size[side] = j.stat().st_size
                con = sqlite3.connect(j)
                mission[side] = len(con.execute("select data from records where seq = 1").fetchone()[0])
                records[side] = con.execute("select count(*) from records").fetchone()[0]
                con.close()
            loads.append(os.getloadavg()[0])
    ld = f"load {min(loads):.2f}-{max(loads):.2f}"
    for side in sides:
        p, jr = plain[side], journaled[side]
        w0, w1 = med([w for w, _ in p]), med([w for w, _ in jr])
        c0, c1 = med([c for _, c in p]), med([c for _, c in jr])
        spread = sorted((b[0] / a[0] - 1) * 100 for a, b in zip(p, jr))
        print(
            f"overhead [{side}]: plansys run --dry-run --plan, {n:,} actions (median of {reps}, {ld}): "
            f"wall {w0 * 1e3:.0f} ms -> {w1 * 1e3:.0f} ms with --journal ({(w1 / w0 - 1) * 100:+.1f} %, target <= 15 %; "
            f"per round {', '.join(f'{x:+.0f}' for x in spread)} %); CPU {c0 * 1e3:.0f} -> {c1 * 1e3:.0f} ms "
            f"({(c1 / c0 - 1) * 100:+.1f} %); marginal {(c1 - c0) / n * 1e6:.1f} us/action CPU"
        )
        print(
            f"  journal size {size[side] / 1024:.0f} KB, {records[side]:,} rows: {(size[side] - mission[side]) / n:.0f} "
            f"bytes per action besides the mission record ({mission[side] / 1024:.1f} KB: domain and problem text) "
            f"(target <= 1,024)"
        )


# ---------------------------------------------------------------------------------- resume
def _cut_journal(d: Path, n: int, cut: int) -> Path:
    from plansys.domain_expert import DomainExpert
    from plansys.execution.dryrun import dry_run_registry
    from plansys.mission import MissionSpec, build_mission
    from plansys.problem_expert import ProblemExpert

    dom, prob, _ = _shuttle_files(d, n)
    de = DomainExpert(str(dom))
    pe = ProblemExpert(de)
    pe.load_problem(str(prob))
    plan = shuttle_plan(n)
    j = d / "cut.journal"
    m = build_mission(MissionSpec(dry_run=True, journal=str(j)), de, pe, plan, registry=dry_run_registry())
    ex = m.executor(plan)
    ex.start()
    m.clock.run_until(lambda: ex.records[cut - 1].state == "succeeded")
    m.journal.commit()
    m.journal.writer.abandon()  # what a killed process leaves
    return j


def _first_running(j: Path, session: int) -> bool:
    try:
        con = sqlite3.connect(f"file:{j}?mode=ro", uri=True, timeout=0.1)
        try:
            row = con.execute(
                "select 1 from records where session = ? and (kind = 'state' and info = 'running' or kind = 'run')"
                " limit 1",
                (session,),
            ).fetchone()
        finally:
            con.close()
        return row is not None
    except sqlite3.Error:
        return False


def _cpu_of(pid: int) -> float:
    """User + system CPU seconds of a live child process (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bench_resume(quick: bool) -> None:
    n, cut = 5_000, 2_500
    reps = 3 if quick else 5
    base = plansys_command()
    times: list[float] = []
    cpus: list[float] = []
    _timed([*base, "--help"])  # the bytecode cache (the resume's own modules: its first run)
    floors = [_timed([sys.executable, "-c", "pass"]) for _ in range(reps)]
    helps = [_timed([*base, "--help"]) for _ in range(reps)]
    floor, floor_cpu = med([w for w, _ in floors]), med([c for _, c in floors])
    helpt, help_cpu = med([w for w, _ in helps]), med([c for _, c in helps])
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        j0 = _cut_journal(d, n, cut)
        con = sqlite3.connect(j0)
        records = con.execute("select count(*) from records").fetchone()[0]
        con.close()
        for k in range(-1, reps):  # -1: writes the resume's bytecode cache, not timed
            j = d / f"resume{k}.journal"
            shutil.copy(j0, j)
            t0 = time.perf_counter()
            proc = subprocess.Popen(
                [*base, "resume", str(j), "--realtime"],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                env=CHILD_ENV,
            )
            try:
                while not _first_running(j, 2):
                    if proc.poll() is not None:
                        raise RuntimeError(f"resume exited with {proc.returncode} before dispatching")
                    time.sleep(0.002)
                if k >= 0:
                    times.append(time.perf_counter() - t0)
                    cpus.append(_cpu_of(proc.pid))
            finally:
                proc.kill()
                proc.wait()
    print(
        f"resume: a {n:,}-action journal cut after {cut:,} actions ({records:,} rows): spawn -> first dispatch "
        f"median {med(times) * 1e3:.0f} ms (min {min(times) * 1e3:.0f}, max {max(times) * 1e3:.0f}; target <= 1,000 ms; "
        f"floors: python -c pass {floor * 1e3:.0f} ms, plansys --help {helpt * 1e3:.0f} ms; {load()})"
    )
    print(
        f"  the resuming process's CPU to its first dispatch: median {med(cpus) * 1e3:.0f} ms (what its wall "
        f"time is on an idle machine; floors' CPU: python -c pass {floor_cpu * 1e3:.0f} ms, plansys --help "
        f"{help_cpu * 1e3:.0f} ms)"
    )
    _resume_split(n, cut, reps)


def _resume_split(n: int, cut: int, reps: int) -> None:
    """In-process split of a resume: reading + replay, decisions, the remainder's check."""
    from plansys.execution.clock import SimClock
    from plansys.journal.resume import Resumption
    from plansys.mission import MissionSpec

    parts: dict[str, list[float]] = {"read": [], "replay": [], "decide": [], "remainder": []}
    for _ in range(reps):
        with tempfile.TemporaryDirectory() as tmp:
            j = _cut_journal(Path(tmp), n, cut)
            t0 = time.perf_counter()
            r = Resumption.load(str(j))
            t1 = time.perf_counter()
            r.rebuild()
            t2 = time.perf_counter()
            r.begin(MissionSpec(dry_run=True, journal=str(j)), SimClock())
            t3 = time.perf_counter()
            plan, _ = r.remainder()
            t4 = time.perf_counter()
            assert plan is not None
            r.journal.close()
            for k, v in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
                parts[k].append(v)
    print("  in-process: " + ", ".join(f"{k} {med(v) * 1e3:.0f} ms" for k, v in parts.items()))


def main() -> None:
    which, quick, base_rev, reps = parse_args(["faults", "overhead", "resume"])
    for w in which:
        if w == "overhead":
            bench_overhead(quick, base_rev, reps)
        else:
            {"faults": bench_faults, "resume": bench_resume}[w](quick)


if __name__ == "__main__":
    main()
