"""plansys vs Kairos alone, side by side in one run, on the IPC-style and the scaled sets.

Why: issue 9 sets targets against Kairos (coverage, IPC quality score, time to first plan,
timeouts, memory). This script measures all of them in one run so the ratios are taken on
the same machine under the same load.

Solvers (each problem and solver in its own child process, new session; the parent samples
the child tree's RSS every 20 ms, kills the whole process group at limit + 1 s, or when the
tree passes ``--memory``, and counts any process of the group that survives; a run's peak RSS
is the larger of those samples and the child's own high-water mark, ``VmHWM``, at its result:
a small problem's peak often falls between two samples; plansys is compiled to bytecode
first, as an installed package is, unless ``--source-imports``):

* ``plansys-auto``: ``Planner(planner="auto", timeout=limit, memory_limit_mb=memory).solve(domain, problem)``
  (each search gets ``--memory``, as Kairos alone does);
* ``plansys-anytime``: the same with ``anytime=True, quality_budget=budget`` (issue 9's
  contract; reported as ``missing`` while ``Planner.solve`` lacks those parameters);
* ``kairos-first``: ``kairos.Planner().solve(problem, timeout=limit, anytime=False)``;
* ``kairos-anytime``: ``kairos.Planner().start(..., timeout=limit, anytime=True, threads=cores up to 4)``
  stopped at the budget (plansys's anytime also runs Kairos on the cores, up to 4);
* ``plansys-kairos`` (not by default): ``planner="kairos"``, Kairos through plansys.

``--base REV``: every plansys solver also runs from git revision REV's ``plansys`` package
(``git archive``, first on the child's ``PYTHONPATH``) as ``<solver>@base``, each problem's
solvers in alternating order; the per-problem peak-RSS table then sets both beside Kairos
alone (issue 26's memory bound: plansys at most 1.2 x the engine's peak), with the load.

Times: ``read`` is reading the files into the solver's own model (plansys's reader; Kairos's
``parse_domain``/``parse_problem``), outside the solve; ``first`` is from the solve call to
the first plan, after a warm-up solve of a one-action problem in the same process (a warm
library call, as issue 9's target says). Coverage at 100 ms / 1 s / limit counts valid plans
by ``first``. Every plan is checked by plansys's validator and by ``kairos.validate`` (in a
separate child); a plan either rejects is invalid and scores 0. Quality is the IPC score on
makespan: per problem, the best valid makespan of any solver divided by the solver's own.

Usage::

    python benchmarks/bench_planning_suite.py --quick          # < 2 min: p01 of each family, sizes 10 and 50, 2 s limit
    python benchmarks/bench_planning_suite.py                  # ipc + scaled, 20 s limit, 10 s budget
    python benchmarks/bench_planning_suite.py --sets scaled --sizes 10,1000,20000 --limit 20
    python benchmarks/bench_planning_suite.py --sets scale --limit 60 --threads 2 --memory 8192 \
        --solvers plansys-auto,kairos-first       # issue 26's targets: PlanSys2 domains at scale
    python benchmarks/bench_planning_suite.py --sets scale --limit 60 --threads 2 --memory 8192 \
        --solvers plansys-kairos,kairos-first --sizes 448,1000,1054 --base main   # memory, A/B
    ... --solvers plansys-auto,kairos-first --json out.json --details
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

DEFAULT_SOLVERS = ("plansys-auto", "plansys-anytime", "kairos-first", "kairos-anytime")
ALL_SOLVERS = DEFAULT_SOLVERS + ("plansys-kairos",)
SCALED_SIZES = (10, 50, 200, 1000, 5000, 20000)
QUICK_SCALED_SIZES = (10, 50)
SOLVED = "solved"

WARM_DOMAIN = """(define (domain warm) (:requirements :typing :durative-actions)
  (:types thing) (:predicates (done ?t - thing))
  (:durative-action finish :parameters (?t - thing) :duration (= ?duration 1)
    :condition (and) :effect (at end (done ?t))))"""
WARM_PROBLEM = """(define (problem warm) (:domain warm) (:objects a - thing) (:init) (:goal (done a)))"""


# --------------------------------------------------------------------------- problems


@dataclass
class Case:
    """One problem of the suite, with the marks the tables group by."""

    set: str  # "ipc", "ipc-quirk" or "scaled"
    family: str
    size: int  # scaled: number of objects; ipc: instance level (1 = p01, the smallest)
    domain: str
    problem: str
    quirk: str | None = None
    required_concurrency: bool = False

    @property
    def name(self) -> str:
        return f"{self.family}/{Path(self.problem).stem}"


def ipc_cases(quick: bool) -> list[Case]:
    from gen_ipc_style import instances

    out = []
    for fam, dom, prob in instances():
        index = int(prob.stem[1:]) - 1
        if quick and index > 0:
            continue
        out.append(
            Case(
                "ipc-quirk" if fam.quirk else "ipc",
                fam.name,
                index + 1,
                str(dom),
                str(prob),
                fam.quirk,
                fam.required_concurrency,
            )
        )
    return out


def scale_cases(folder: Path) -> list[Case]:
    """The scale suite (``gen_scaled.SCALE_CASES``: PlanSys2's domains at 448-25,000 objects)."""
    from gen_scaled import write_scale_suite

    return [Case("scale", p.family, p.size, str(p.domain), str(p.problem)) for p in write_scale_suite(folder)]


def scaled_cases(folder: Path, sizes: tuple[int, ...], seeds: tuple[int, ...]) -> list[Case]:
    from gen_scaled import write_suite

    return [
        Case("scaled", p.family, p.size, str(p.domain), str(p.problem))
        for p in write_suite(folder, sizes=sizes, seeds=seeds)
    ]


# --------------------------------------------------------------------------- child side


def _own_peak_mb() -> float | None:
    """This process's resident high-water mark (Linux ``VmHWM``) in MB, or None."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _emit(tag: str, payload: dict) -> None:
    if tag == "RESULT":  # (the parent's 20 ms samples miss the peak of a problem solved between two)
        payload = {**payload, "peak_mb": _own_peak_mb()}
    sys.stdout.write(f"{tag} {json.dumps(payload)}\n")
    sys.stdout.flush()


def _plansys_feature_gap(solver: str) -> str | None:
    """Why plansys cannot run ``solver`` yet (the issue 9 contract), or None."""
    import inspect

    from plansys.planner import Planner

    params = inspect.signature(Planner.solve).parameters
    if solver == "plansys-anytime":
        missing = [p for p in ("anytime", "quality_budget", "on_plan") if p not in params]
        if missing:
            return "Planner.solve has no " + ", ".join(missing)
    if solver == "plansys-kairos":
        from plansys.planner.engines import available_engines

        try:
            Planner._check_name("kairos")
        except Exception as err:  # noqa: BLE001 - any refusal means the engine is missing
            return f"no 'kairos' engine ({err}); engines: {', '.join(available_engines())}"
    return None


def _plan_items_plansys(plan) -> list[list]:
    return [[i.start, i.name, list(i.args), i.duration] for i in plan.items]


def _plan_items_kairos(plan) -> list[list]:
    return [[s.time, s.name.lower(), [a.lower() for a in s.args], s.duration] for s in plan.steps]


def _makespan(items: list[list]) -> float:
    return max((s + d for s, _, _, d in items), default=0.0)


def child_plansys(
    solver: str,
    domain: str,
    problem: str,
    limit: float,
    budget: float,
    threads: int = 1,
    memory_mb: int | None = None,
) -> None:
    from plansys.errors import PlansysError
    from plansys.pddl.reader import parse_domain, parse_problem, read_domain, read_problem
    from plansys.planner import Planner

    gap = _plansys_feature_gap(solver)
    if gap:
        _emit("RESULT", {"status": "missing", "message": gap})
        return
    t = time.perf_counter()
    try:
        d = read_domain(domain)
        p = read_problem(problem, d)
    except PlansysError as err:
        _emit("RESULT", {"status": "rejected", "message": str(err).splitlines()[0][:300]})
        return
    read_s = time.perf_counter() - t
    # each search's memory limit as Kairos alone gets it (``--memory``; Planner's default is 2 GB)
    planner = Planner(
        planner="kairos" if solver == "plansys-kairos" else "auto",
        timeout=limit,
        threads=threads,
        memory_limit_mb=memory_mb,
    )
    wd = parse_domain(WARM_DOMAIN, file="warm.pddl")
    planner.solve(wd, parse_problem(WARM_PROBLEM, file="warm_problem.pddl", domain=wd), timeout=5.0)
    _emit("READY", {"read_s": read_s})
    plans: list[tuple[float, float]] = []
    t0 = time.perf_counter()
    if solver == "plansys-anytime":

        def on_plan(result, *_args) -> None:
            plan = getattr(result, "plan", result)  # a PlanResult (the contract) or a Plan
            items = getattr(plan, "items", None)
            plans.append((time.perf_counter() - t0, _makespan(_plan_items_plansys(plan)) if items else -1.0))

        res = planner.solve(d, p, timeout=limit, anytime=True, quality_budget=budget, on_plan=on_plan)
    else:
        res = planner.solve(d, p, timeout=limit)
    wall = time.perf_counter() - t0
    out = {
        "status": res.status,
        "message": (res.message or "")[:300],
        "wall_s": wall,
        "read_s": read_s,
        "engine": getattr(res, "engine", None) or getattr(res, "planner", None),
    }
    # the LAMA partner of a slow Kairos search (of the files' text; of the canonical text's)
    said = [
        f"{label}{a.stats[key]}"
        for a in getattr(res, "attempts", None) or []
        for key, label in (("partner", ""), ("canonical_partner", "canonical "))
        if key in a.stats
    ]
    out["partner"] = ", ".join(said) or None
    if res.plan is not None and res.status == SOLVED:
        out["plan"] = _plan_items_plansys(res.plan)
        out["first_s"] = plans[0][0] if plans else wall
        out["improvements"] = plans
    planner.close()
    _emit_result(out, domain, problem)


def child_kairos(
    solver: str, domain: str, problem: str, limit: float, budget: float, memory_mb: int, threads: int = 1
) -> None:
    import kairos

    t = time.perf_counter()
    try:
        kd = kairos.parse_domain(Path(domain).read_text(), domain)
        kp = kairos.parse_problem(Path(problem).read_text(), kd, problem)
    except kairos.PddlError as err:
        _emit("RESULT", {"status": "rejected", "message": str(err).splitlines()[0][:300]})
        return
    read_s = time.perf_counter() - t
    planner = kairos.Planner()
    warm_d = kairos.parse_domain(WARM_DOMAIN, "warm.pddl")
    planner.solve(kairos.parse_problem(WARM_PROBLEM, warm_d, "warm_problem.pddl"), timeout=5.0, anytime=False)
    _emit("READY", {"read_s": read_s})
    plans: list[tuple[float, float]] = []
    t0 = time.perf_counter()
    if solver == "kairos-anytime":

        def on_plan(plan, index, elapsed, optimal) -> None:
            plans.append((time.perf_counter() - t0, plan.makespan()))

        # the same contract as plansys's anytime call: the best plan by the budget, or the
        # first plan if it comes later (but within the limit)
        # threads as the kairos command's default (the cores, up to 4) and as plansys's anytime
        threads = min(4, os.cpu_count() or 1)
        search = planner.start(
            kp, timeout=limit, anytime=True, memory_limit_mb=memory_mb, on_plan=on_plan, threads=threads
        )
        if search.wait_first(limit) is not None:
            while search.running() and time.perf_counter() - t0 < budget:
                time.sleep(0.01)
        search.stop()
        res = search.wait()
        best = res.plan or search.best()
    else:
        res = planner.solve(kp, timeout=limit, anytime=False, memory_limit_mb=memory_mb, threads=threads)
        best = res.plan
    wall = time.perf_counter() - t0
    if best is not None:  # stopped at the budget with a plan: solved (the status may say cancelled)
        status = SOLVED
    else:
        status = {
            "SOLVED": SOLVED,
            "UNSOLVABLE": "unsolvable",
            "TIMEOUT": "timeout",
            "UNSUPPORTED": "unsupported",
            "OUT_OF_MEMORY": "memout",
            "GROUNDING_TOO_LARGE": "memout",
            "NO_PLAN_FOUND": "no-plan",
            "CANCELLED": "timeout",
        }.get(res.status.name, "error")
    out = {"status": status, "message": res.status.name, "wall_s": wall, "read_s": read_s, "engine": "kairos"}
    if best is not None:
        out["plan"] = _plan_items_kairos(best)
        out["first_s"] = plans[0][0] if plans else wall
        out["improvements"] = plans
    _emit_result(out, domain, problem)


def validate_items(domain: str, problem: str, items: list[list]) -> dict:
    """Both validators' verdicts on a plan (None: that validator cannot read the files)."""
    text = "\n".join(f"{s!r}: ({' '.join([n, *a])}) [{d!r}]" for s, n, a, d in items)
    out: dict = {}
    try:
        from plansys.errors import PlansysError
        from plansys.pddl.reader import read_domain, read_problem
        from plansys.planner.plan import Plan, PlanItem
        from plansys.semantics.validate import validate_plan

        try:
            d = read_domain(domain)
            p = read_problem(problem, d)
        except PlansysError:
            out["plansys"] = None  # the reader rejects the files: no verdict
        else:
            plan = Plan(items=[PlanItem(start=s, name=n, args=a, duration=dd) for s, n, a, dd in items])
            rep = validate_plan(d, p, plan)
            out["plansys"] = bool(rep.ok)
            out["plansys_msg"] = "" if rep.ok else str(rep.message)[:200]
    except Exception as err:  # noqa: BLE001 - report, do not crash the benchmark
        out["plansys"] = False
        out["plansys_msg"] = f"validator error: {type(err).__name__}: {err}"[:200]
    try:
        import kairos

        kd = kairos.parse_domain(Path(domain).read_text(), domain)
        kp = kairos.parse_problem(Path(problem).read_text(), kd, problem)
        rep = kairos.validate(kp, kairos.parse_plan(text))
        out["kairos"] = bool(rep.valid)
        out["kairos_msg"] = "" if rep.valid else "; ".join(str(x) for x in rep.diagnostics)[:200]
    except Exception as err:  # noqa: BLE001
        out["kairos"] = False
        out["kairos_msg"] = f"validator error: {type(err).__name__}: {err}"[:200]
    return out


def _emit_result(out: dict, domain: str, problem: str) -> None:
    """The result first (the parent stops the clock and the RSS sampling), then the verdicts."""
    _emit("RESULT", out)
    if out.get("plan") is not None:
        _emit("VALID", validate_items(domain, problem, out["plan"]))


def child_main(argv: list[str]) -> int:
    solver, domain, problem, limit, budget, memory_mb = argv[0], argv[1], argv[2], *argv[3:6]
    threads = int(argv[6]) if len(argv) > 6 else 1
    try:
        if solver.startswith("plansys"):
            child_plansys(solver, domain, problem, float(limit), float(budget), threads, int(memory_mb))
        else:
            child_kairos(solver, domain, problem, float(limit), float(budget), int(memory_mb), threads)
    except Exception as err:  # noqa: BLE001 - one line, the parent prints it
        _emit("RESULT", {"status": "error", "message": f"{type(err).__name__}: {err}"[:300]})
    return 0


# --------------------------------------------------------------------------- parent side


@dataclass
class Run:
    case: Case
    solver: str
    status: str = "error"
    message: str = ""
    read_s: float | None = None
    first_s: float | None = None
    wall_s: float | None = None  # the solve call, READY -> RESULT (or -> kill)
    makespan: float | None = None
    peak_rss_mb: float = 0.0
    killed: bool = False
    survivors: int = 0
    valid: bool | None = None
    validators: dict = field(default_factory=dict)
    improvements: list = field(default_factory=list)
    plan: list | None = None
    load: float | None = None  # 1-min load average when the run started
    partner: str | None = None  # plansys: its Kairos searches' LAMA partners ("lama", "refused")

    @property
    def ok(self) -> bool:
        return self.status == SOLVED and self.valid is True


def _tree_rss(proc) -> tuple[float, set[int]]:
    import psutil

    try:
        procs = [proc] + proc.children(recursive=True)
    except psutil.NoSuchProcess:
        return 0.0, set()
    total, pids = 0, set()
    for p in procs:
        try:
            total += p.memory_info().rss
            pids.add(p.pid)
        except psutil.NoSuchProcess:
            pass
    return total / 2**20, pids


def _session_members(sid: int) -> list[int]:
    import psutil

    out = []
    for p in psutil.process_iter(["pid"]):
        try:
            if os.getsid(p.pid) == sid:
                out.append(p.pid)
        except (ProcessLookupError, PermissionError, OSError):
            pass
    return out


def run_child(
    case: Case,
    solver: str,
    limit: float,
    budget: float,
    memory_mb: int,
    threads: int = 1,
    base_path: str | None = None,
) -> Run:
    """One solver on one problem in a child process. ``solver`` ending in ``@base``: that
    plansys solver from ``base_path`` (a revision's package, first on ``PYTHONPATH``)."""
    import psutil

    run = Run(case, solver, load=os.getloadavg()[0])
    name, _, at = solver.partition("@")
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if at:
        env["PYTHONPATH"] = str(base_path)
    cmd = [sys.executable, __file__, "--child", name, case.domain, case.problem, str(limit), str(budget)]
    cmd += [str(memory_mb), str(threads)]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True, env=env
    )
    lines: list[str] = []
    got = threading.Event()

    def reader() -> None:
        for line in proc.stdout:
            lines.append(line)
            got.set()

    threading.Thread(target=reader, daemon=True).start()
    ps = psutil.Process(proc.pid)
    seen: set[int] = set()
    start = time.monotonic()
    ready_at = None
    load_limit = limit + 30.0  # imports, reading, the warm-up solve: generous, but bounded
    while True:
        rss, pids = _tree_rss(ps)
        seen |= pids
        run.peak_rss_mb = max(run.peak_rss_mb, rss)
        if ready_at is None and any(x.startswith("READY ") for x in lines):
            ready_at = time.monotonic()
        if any(x.startswith("RESULT ") for x in lines) or proc.poll() is not None:
            break
        now = time.monotonic()
        deadline = (ready_at + limit + 1.0) if ready_at is not None else (start + load_limit)
        if now > deadline or rss > memory_mb:
            run.killed = True
            run.status = "memout" if rss > memory_mb else ("timeout" if ready_at else "load-timeout")
            run.message = f"killed at {now - (ready_at or start):.2f} s, tree RSS {rss:.0f} MB"
            run.wall_s = now - ready_at if ready_at else None
            break
        got.wait(0.02)
        got.clear()
    end = time.monotonic()
    if not run.killed and any(x.startswith("RESULT ") for x in lines):
        _wait_validation(proc, lines, max(60.0, 3 * limit))
    if run.killed:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    try:
        proc.wait(timeout=10.0 if not run.killed else 2.0)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(timeout=5.0)
    time.sleep(0.05)
    left = set(_session_members(proc.pid)) | {p for p in seen if psutil.pid_exists(p) and p != proc.pid}
    left = {p for p in left if _alive(p)}
    run.survivors = len(left)
    for pid in left:  # ours: started by this run; clean up so the next run is not disturbed
        try:
            os.kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    for line in lines:
        tag, _, body = line.partition(" ")
        if tag == "READY":
            run.read_s = json.loads(body).get("read_s")
        elif tag == "RESULT":
            res = json.loads(body)
            run.status = res.get("status", "error")
            run.message = res.get("message", "")
            run.read_s = res.get("read_s", run.read_s)
            run.wall_s = res.get("wall_s")
            run.first_s = res.get("first_s")
            run.improvements = res.get("improvements") or []
            run.plan = res.get("plan")
            run.partner = res.get("partner")
            run.peak_rss_mb = max(run.peak_rss_mb, res.get("peak_mb") or 0.0)
        elif tag == "VALID":
            _judge(run, json.loads(body))
    if not run.killed and not any(x.startswith("RESULT ") for x in lines):
        run.status = "crashed"
        run.message = f"exit code {proc.returncode} after {end - start:.2f} s, no result"
    if run.plan is not None:
        run.makespan = _makespan(run.plan)
        if not run.validators:
            _judge(run, {"plansys": None, "kairos": None, "error": "no verdict (validation did not finish)"})
    return run


def _wait_validation(proc, lines: list[str], timeout: float) -> None:
    res = json.loads(next(x for x in lines if x.startswith("RESULT "))[7:])
    if res.get("plan") is None:
        return
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None and not any(x.startswith("VALID ") for x in lines):
        time.sleep(0.02)


def _judge(run: Run, verdict: dict) -> None:
    """A plan counts only if every validator that reads the files accepts it."""
    run.validators = verdict
    votes = [v for v in (verdict.get("plansys"), verdict.get("kairos")) if v is not None]
    run.valid = bool(votes) and all(votes)
    if not run.valid and run.status == SOLVED:
        run.status = "invalid"


def _alive(pid: int) -> bool:
    import psutil

    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


# --------------------------------------------------------------------------- tables


def _fmt(x: float | None, unit: str = "", digits: int = 3) -> str:
    return "-" if x is None else f"{x:.{digits}f}{unit}"


def _median(xs: list[float]) -> float | None:
    return statistics.median(xs) if xs else None


def _table(header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    line = lambda r: "| " + " | ".join(str(c).ljust(w) for c, w in zip(r, widths)) + " |"  # noqa: E731
    return "\n".join(
        [line(header), "|" + "|".join("-" * (w + 2) for w in widths) + "|"] + [line(r) for r in rows]
    )


def report(runs: list[Run], solvers: list[str], limit: float, budget: float, details: bool) -> str:
    out = []
    sets = [s for s in ("ipc", "ipc-quirk", "scaled", "scale") if any(r.case.set == s for r in runs)]
    by = {(r.case.name, r.case.set, r.case.size, r.solver): r for r in runs}
    cases = []
    for r in runs:
        key = (r.case.name, r.case.set, r.case.size)
        if key not in cases:
            cases.append(key)
    best: dict = {}
    for key in cases:
        spans = [by[(*key, s)].makespan for s in solvers if (*key, s) in by and by[(*key, s)].ok]
        best[key] = min(spans) if spans else None

    out.append(
        f"\n## Coverage (valid plans; time from the solve call to the first plan; limit {limit:g} s)\n"
    )
    rows = []
    for st in sets:
        n = len([c for c in cases if c[1] == st])
        for s in solvers:
            rs = [r for r in runs if r.case.set == st and r.solver == s]
            ok = [r for r in rs if r.ok]
            t = [r.first_s for r in ok if r.first_s is not None]
            other = {}
            for r in rs:
                if not r.ok and r.status not in (SOLVED,):
                    other[r.status] = other.get(r.status, 0) + 1
            rows.append(
                [
                    st,
                    s,
                    str(n),
                    str(sum(1 for x in t if x <= 0.1)),
                    str(sum(1 for x in t if x <= 1.0)),
                    str(sum(1 for x in t if x <= limit)),
                    str(sum(1 for r in rs if r.status == "invalid")),
                    ", ".join(f"{k} {v}" for k, v in sorted(other.items()) if k != "invalid") or "-",
                ]
            )
    out.append(_table(["set", "solver", "problems", "100 ms", "1 s", "limit", "invalid", "not solved"], rows))

    out.append(f"\n## Quality: IPC score on makespan (best valid / own; anytime budget {budget:g} s)\n")
    rows = []
    for st in sets:
        keys = [c for c in cases if c[1] == st]
        row = [st, str(len(keys))]
        for s in solvers:
            score = sum(
                best[k] / by[(*k, s)].makespan
                for k in keys
                if (*k, s) in by and by[(*k, s)].ok and by[(*k, s)].makespan and best[k] is not None
            )
            row.append(f"{score:.2f}")
        rows.append(row)
    out.append(_table(["set", "problems", *solvers], rows))

    out.append("\n## Time to first plan (median over each solver's valid plans, s) and read time\n")
    rows = []
    for st in sets:
        for s in solvers:
            rs = [r for r in runs if r.case.set == st and r.solver == s]
            f = [r.first_s for r in rs if r.ok and r.first_s is not None]
            rd = [r.read_s for r in rs if r.read_s is not None]
            rows.append(
                [st, s, str(len(f)), _fmt(_median(f)), _fmt(max(f) if f else None), _fmt(_median(rd))]
            )
    out.append(_table(["set", "solver", "valid", "median first", "max first", "median read"], rows))

    pairs = [
        ("plansys-auto", "kairos-first"),
        ("plansys-anytime", "kairos-anytime"),
        ("plansys-kairos", "kairos-first"),
    ]
    for a, b in pairs:
        if a not in solvers or b not in solvers:
            continue
        ratios = []
        for key in cases:
            ra, rb = by.get((*key, a)), by.get((*key, b))
            if ra and rb and ra.ok and rb.ok and ra.first_s and rb.first_s:
                ratios.append(
                    (ra.first_s / rb.first_s, ra.first_s <= 1.2 * rb.first_s + 0.002, key[0], ra, rb)
                )
        if not ratios:
            out.append(f"\n{a} / {b}: no problem solved by both")
            continue
        rs_ = sorted(x[0] for x in ratios)
        within = sum(1 for x in ratios if x[1])
        out.append(
            f"\n{a} / {b}, first plan, {len(ratios)} problems both solve: median ratio "
            f"{statistics.median(rs_):.2f}, max {rs_[-1]:.2f}; within 1.2 x + 2 ms: {within}/{len(ratios)}"
        )
        worst = sorted(ratios, key=lambda x: -x[0])[:5]
        out.append(
            "  worst: "
            + "; ".join(f"{k} {ra.first_s:.3f}s vs {rb.first_s:.3f}s ({r:.1f}x)" for r, _, k, ra, rb in worst)
        )

    out.append("\n## Peak RSS of the child tree (MB; median over the problems of each size)\n")
    sizes = sorted({(r.case.set, r.case.size) for r in runs})
    rows = []
    for st, size in sizes:
        row = [st, str(size)]
        for s in solvers:
            rs = [r.peak_rss_mb for r in runs if r.case.set == st and r.case.size == size and r.solver == s]
            rs = [x for x in rs if x > 0]
            row.append(f"{_median(rs):.0f} (max {max(rs):.0f})" if rs else "-")
        rows.append(row)
    out.append(_table(["set", "size", *solvers], rows))

    out.append(memory_report(runs, solvers, cases, by))

    out.append(f"\n## Timeouts (solve call wall time minus the {limit:g} s limit) and survivors\n")
    rows = []
    for s in solvers:
        rs = [r for r in runs if r.solver == s]
        tos = [r for r in rs if r.status in ("timeout", "load-timeout") or r.killed]
        over = [r.wall_s - limit for r in tos if r.wall_s is not None]
        rows.append(
            [
                s,
                str(len(tos)),
                _fmt(_median(over), " s", 2),
                _fmt(max(over) if over else None, " s", 2),
                str(sum(1 for r in rs if r.killed)),
                str(sum(1 for r in rs if r.status == "memout")),
                str(sum(r.survivors for r in rs)),
            ]
        )
    out.append(
        _table(
            ["solver", "timeouts", "median overshoot", "max overshoot", "killed", "memout", "survivors"], rows
        )
    )

    dis = [
        r
        for r in runs
        if r.validators and None not in (r.validators.get("plansys"), r.validators.get("kairos"))
    ]
    dis = [r for r in dis if r.validators["plansys"] != r.validators["kairos"]]
    out.append(f"\nvalidator disagreements (plansys vs kairos.validate): {len(dis)}")
    for r in dis[:10]:
        out.append(
            f"  {r.case.name} [{r.solver}]: plansys {r.validators['plansys']}, kairos {r.validators['kairos']}"
        )
        out.append(f"    {r.validators.get('plansys_msg') or r.validators.get('kairos_msg')}")
    quirky = sorted({(r.case.family, r.case.quirk) for r in runs if r.case.quirk})
    if quirky:
        out.append("\nreader quirk families (reported in set ipc-quirk): ")
        for fam, q in quirky:
            rej = [
                r
                for r in runs
                if r.case.family == fam and r.status == "rejected" and r.solver.startswith("plansys")
            ]
            out.append(
                f"  {fam} ({q}): plansys reader rejected {len(rej)} runs"
                + (f": {rej[0].message}" if rej else "")
            )
    missing = sorted({(r.solver, r.message) for r in runs if r.status == "missing"})
    for s, m in missing:
        out.append(f"\nmissing feature, {s}: {m}")

    if "scale" in sets:
        out.append(scale_report(runs, solvers, limit))
    if details:
        out.append("\n## Per problem (status, first plan s, makespan)\n")
        rows = []
        for key in cases:
            row = [key[0] if key[1] != "scaled" else f"{key[0]}", key[1]]
            for s in solvers:
                r = by.get((*key, s))
                if r is None:
                    row.append("")
                elif r.ok:
                    row.append(f"{_fmt(r.first_s, '', 3)} / {r.makespan:.1f}")
                else:
                    row.append(r.status)
            rows.append(row)
        out.append(_table(["problem", "set", *solvers], rows))
        errs = [r for r in runs if r.status in ("error", "crashed", "invalid")]
        for r in errs[:30]:
            msg = r.validators.get("plansys_msg") or r.validators.get("kairos_msg") or r.message or ""
            out.append(f"  {r.case.name} [{r.solver}] {r.status}: {msg}")
    return "\n".join(out)


MEMORY_BOUND = 1.2  # issue 26: plansys's model, knowledge base and validator add at most 20 %


def memory_report(runs: list[Run], solvers: list[str], cases: list, by: dict) -> str:
    """Per problem: each plansys solver's peak RSS against Kairos alone's (``kairos-first``),
    with the status, the LAMA partner's decision and the load at each run. Printed for the
    scale set and with ``--base``; empty without ``kairos-first``."""
    ref = "kairos-first"
    mine = [s for s in solvers if s.startswith("plansys")]
    if ref not in solvers or not mine:
        return ""
    keys = [k for k in cases if k[1] == "scale" or any("@" in s for s in mine)]
    if not keys:
        return ""
    out = [
        f"\n## Peak RSS per problem against {ref} (MB; plansys / {ref}, bound {MEMORY_BOUND:g} x; "
        "status, partner, load at the run)\n"
    ]
    rows, over = [], []
    for key in keys:
        rk = by.get((*key, ref))
        if rk is None:
            continue
        row = [key[0], f"{rk.peak_rss_mb:.0f} ({rk.status}, load {rk.load or 0:.1f})"]
        for s in mine:
            r = by.get((*key, s))
            if r is None:
                row.append("")
                continue
            ratio = r.peak_rss_mb / rk.peak_rss_mb if rk.peak_rss_mb else float("nan")
            if ratio > MEMORY_BOUND:
                over.append(f"{key[0]} [{s}] {ratio:.2f} x")
            row.append(
                f"{r.peak_rss_mb:.0f} = {ratio:.2f} x ({r.status}, partner {r.partner or '-'}, load {r.load or 0:.1f})"
            )
        rows.append(row)
    out.append(_table(["problem", ref, *mine], rows))
    out.append(f"\nabove {MEMORY_BOUND:g} x {ref}'s peak: {', '.join(over) or 'none'}")
    return "\n".join(out)


def scale_report(runs: list[Run], solvers: list[str], limit: float) -> str:
    """Issue 26's targets on the scale set, plansys-auto against kairos-first, per problem."""
    a, b = "plansys-auto", "kairos-first"
    if a not in solvers or b not in solvers:
        return ""
    by = {(r.case.name, r.solver): r for r in runs if r.case.set == "scale"}
    names = list(dict.fromkeys(r.case.name for r in runs if r.case.set == "scale"))
    out = [f"\n## Scale set: {a} / {b} (limit {limit:g} s; status, first plan s, makespan, peak RSS MB)\n"]
    rows = []
    for n in names:
        ra, rb = by.get((n, a)), by.get((n, b))
        if ra is None or rb is None:
            continue

        def cell(r: Run) -> str:
            got = f"{r.first_s:.1f} s / {r.makespan:.1f}" if r.ok else r.status
            return f"{got} / {r.peak_rss_mb:.0f} MB"

        rows.append([n, str(ra.case.size), cell(ra), cell(rb)])
    out.append(_table(["problem", "objects", a, b], rows))
    big = [n for n in names if (n, a) in by and by[(n, a)].case.size >= 1000]
    solved_a = [n for n in big if by[(n, a)].ok]
    solved_b = [n for n in big if (n, b) in by and by[(n, b)].ok]
    fams = sorted({by[(n, a)].case.family for n in big})
    fams_a = sorted({by[(n, a)].case.family for n in solved_a})
    out.append(
        f"\n1,000-25,000 objects: {a} solves {len(solved_a)} of {len(big)} (half: {len(big) / 2:g}), {b} "
        f"{len(solved_b)} (twice: {2 * len(solved_b)}); families solved {', '.join(fams_a) or '-'} of {', '.join(fams)}"
    )
    worse_mem = [
        f"{n} ({by[(n, a)].peak_rss_mb:.0f} vs {by[(n, b)].peak_rss_mb:.0f} MB)"
        for n in names
        if (n, b) in by and by[(n, a)].peak_rss_mb > by[(n, b)].peak_rss_mb
    ]
    out.append(f"peak RSS above {b}'s: {', '.join(worse_mem) or 'none'}")
    regress = []
    for n in names:
        ra, rb = by.get((n, a)), by.get((n, b))
        if ra and rb and rb.ok:
            if not ra.ok:
                regress.append(f"{n} (not solved)")
            elif ra.makespan > 1.05 * rb.makespan:
                regress.append(f"{n} ({ra.makespan:.1f} vs {rb.makespan:.1f})")
    out.append(
        f"first-plan makespan over 1.05 x {b}'s on problems {b} solves: {', '.join(regress) or 'none'}"
    )
    return "\n".join(out)


def _compile_packages(base_path: Path | None) -> str:
    """Compile plansys (this tree's and ``base_path``'s) and these scripts to bytecode beside
    their sources (``__pycache__``, ignored by git), for the children to import as an installed
    package is imported; returns the header's line. Why: with ``PYTHONDONTWRITEBYTECODE`` set
    (this machine sets it) every child compiled plansys from source, ~2 MB more at its peak
    (PlanSys2's ``simple``: 29.2 against 27.3 MB), which a pip-installed plansys never pays."""
    dirs = [HERE.parent / "plansys", HERE]
    if base_path is not None:
        dirs.append(Path(base_path) / "plansys")
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", *map(str, dirs)], check=True, stdout=subprocess.DEVNULL
    )
    return "imports: plansys compiled to bytecode beforehand, as an installed package is"


def _floors() -> str:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    bare = time.perf_counter() - t
    t = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", "import kairos, plansys.pddl.reader, plansys.planner.portfolio"], check=True
    )
    imports = time.perf_counter() - t
    return f"floors: python -c pass {bare * 1000:.0f} ms; child imports (kairos, plansys reader, portfolio) {imports * 1000:.0f} ms"


def _ints(text: str) -> tuple[int, ...]:
    return tuple(int(x) for x in text.split(",") if x.strip())


def _rev(rev: str) -> str:
    got = subprocess.run(
        ["git", "-C", str(HERE), "rev-parse", "--short", rev], capture_output=True, text=True
    )
    return got.stdout.strip() or "?"


def _extract_base(rev: str, folder: Path) -> Path:
    """``rev``'s ``plansys`` package extracted into ``folder`` (for the child's PYTHONPATH)."""
    folder.mkdir(parents=True)
    archive = subprocess.run(
        ["git", "-C", str(HERE.parent), "archive", rev, "plansys"], capture_output=True, check=True
    )
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive.stdout, check=True)
    return folder


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--child":
        return child_main(argv[1:])
    ap = argparse.ArgumentParser(description="plansys vs Kairos alone on the IPC-style and scaled sets")
    ap.add_argument("--sets", default="ipc,scaled", help="ipc, scaled, scale (comma separated)")
    ap.add_argument(
        "--sizes",
        type=_ints,
        default=None,
        help=f"scaled sizes (default {SCALED_SIZES}); with --sets scale: only the problems of these sizes",
    )
    ap.add_argument("--seeds", type=_ints, default=(1,), help="scaled seeds (default 1)")
    ap.add_argument("--limit", type=float, default=None, help="seconds per problem and solver (default 20)")
    ap.add_argument("--budget", type=float, default=None, help="anytime quality budget (default 10 s)")
    ap.add_argument("--memory", type=int, default=3072, help="MB for a child tree before it is killed")
    ap.add_argument("--solvers", default=",".join(DEFAULT_SOLVERS), help=f"of {', '.join(ALL_SOLVERS)}")
    ap.add_argument("--families", default="", help="only these families (comma separated)")
    ap.add_argument("--threads", type=int, default=1, help="Kairos's threads (first plan), both solvers")
    ap.add_argument(
        "--quick",
        action="store_true",
        help="first IPC instance per family, sizes 10 and 50, 2 s limit, 0.5 s budget",
    )
    ap.add_argument("--details", action="store_true", help="a line per problem")
    ap.add_argument("--json", type=Path, help="write every run here")
    ap.add_argument("--base", help="also run every plansys solver from this git revision (<solver>@base)")
    ap.add_argument(
        "--source-imports",
        action="store_true",
        help="children compile their imports from source (no bytecode beforehand; with PYTHONDONTWRITEBYTECODE)",
    )
    args = ap.parse_args(argv)
    limit = args.limit or (2.0 if args.quick else 20.0)
    budget = args.budget or (0.5 if args.quick else 10.0)
    sizes = args.sizes or (QUICK_SCALED_SIZES if args.quick else SCALED_SIZES)
    solvers = [s for s in args.solvers.split(",") if s]
    unknown = [s for s in solvers if s not in ALL_SOLVERS]
    if unknown:
        ap.error(f"unknown solver(s) {', '.join(unknown)}; choose from {', '.join(ALL_SOLVERS)}")
    sets = [s for s in args.sets.split(",") if s]
    tmp = tempfile.TemporaryDirectory(prefix="plansys-bench-")
    base_path = None
    if args.base:
        base_path = _extract_base(args.base, Path(tmp.name) / "base")
        solvers = [x for s in solvers for x in ((f"{s}@base", s) if s.startswith("plansys") else (s,))]
    cases: list[Case] = []
    if "ipc" in sets:
        cases += ipc_cases(args.quick)
    if "scaled" in sets:
        cases += scaled_cases(Path(tmp.name) / "scaled", sizes, args.seeds)
    if "scale" in sets:
        scale = scale_cases(Path(tmp.name) / "scale")
        cases += [c for c in scale if args.sizes is None or c.size in args.sizes]  # (--sizes: these only)
    if args.families:
        keep = set(args.families.split(","))
        cases = [c for c in cases if c.family in keep]

    import kairos

    imports = (
        "imports: compiled from source where no bytecode is cached"
        if args.source_imports
        else _compile_packages(base_path)
    )
    rev = subprocess.run(
        ["git", "-C", str(HERE), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    )
    print(
        f"# plansys vs Kairos: {len(cases)} problems x {len(solvers)} solvers, limit {limit:g} s, "
        f"budget {budget:g} s, memory {args.memory} MB\n"
        f"kairos {kairos.version()} (first plan: {args.threads} thread(s); anytime: the cores, up to 4), plansys {rev.stdout.strip() or '?'}, "
        f"python {platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}\n"
        + (
            f"base: {args.base} ({_rev(args.base)}), its plansys package first on PYTHONPATH (<solver>@base)\n"
            if args.base
            else ""
        )
        + f"load at start: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f} "
        f"({os.cpu_count()} cores)\n{_floors()}\n{imports}",
        flush=True,
    )
    gaps = {}
    for s in solvers:
        if s.startswith("plansys"):
            gaps[s] = _plansys_feature_gap(s.partition("@")[0])
    runs: list[Run] = []
    t_all = time.monotonic()
    for i, case in enumerate(cases, 1):
        line = []
        order = solvers[::-1] if args.base and i % 2 == 0 else solvers  # (A/B: alternate)
        for s in order:
            if gaps.get(s):
                run = Run(case, s, status="missing", message=gaps[s])
            else:
                run = run_child(case, s, limit, budget, args.memory, args.threads, base_path)
            runs.append(run)
            line.append(
                f"{s} {run.status}" + (f" {run.first_s:.3f}s mk {run.makespan:.1f}" if run.ok else "")
            )
        print(f"[{i}/{len(cases)}] {case.set} {case.name}: " + "; ".join(line), file=sys.stderr, flush=True)
    print(report(runs, solvers, limit, budget, args.details))
    la = os.getloadavg()
    print(f"\nload at end: {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}; whole run {time.monotonic() - t_all:.0f} s")
    if args.json:
        data = [{**asdict(r), "case": asdict(r.case)} for r in runs]
        args.json.write_text(json.dumps(data, indent=1))
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
