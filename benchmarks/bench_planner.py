"""Planner benchmarks: plansys against Kairos alone, side by side in one run (medians).

Sections (``--only a,b``; default: everything but ``up``):

* ``floor``: ``python -c pass`` and ``plansys --help``, cold, in this run (the floor under
  every cold figure).
* ``factory``: PlanSys2's factory (corpus ``factory.pddl``, 3 robots, 3 cars, robots at the
  assembly zone: :func:`factory_problems.plansys2_factory_problem_text`): first-plan
  makespan and time, cold (``plansys plan`` vs the ``kairos`` command, one thread, first
  plan) and warm (library: ``Planner.solve`` vs Kairos in-process). Targets: makespan
  ≤ 45.008, cold ≤ 0.5 s.
* ``ratio``: warm time to the first plan per problem: ``auto`` on plansys's models (Kairos
  reads plansys's written PDDL), ``auto`` with ``pddl_texts`` (Kairos reads the files, as
  ``plansys plan`` does), and Kairos alone on its already-parsed problem
  (``Planner.start`` + ``wait_first``, its fastest path). Target: ≤ 1.2 x Kairos + 2 ms.
  ``auto 1st``: when ``auto``'s first validated plan reached ``on_plan`` (``solve`` itself
  returns once the better of the two texts' first plans is known).
* ``timeout``: ``--timeout 1`` on factory problems too big to plan (library and cold CLI):
  return time, overshoot past the limit, processes left; peak RSS of each CLI run.
* ``timeout-files``: cold ``plansys plan --timeout S`` on every problem of ``--timeout-dir``
  (bench's scaled set, written by ``gen_scaled.py``): overshoot, status, peak RSS, processes left.
* ``anytime``: IPC score (best makespan over both / own, summed) of ``auto --anytime`` and
  of Kairos anytime alone with the same budget and threads.
* ``up``: the UP engines through plansys (warm-worker overhead vs direct UP, and time to a
  validated plan per engine): what ``auto`` falls back on.

Problem sets: the PlanSys2 corpus, ``tests/data/planner``, factory variants, and every
``DIR/*/domain.pddl`` + the other ``DIR/*/*.pddl`` under ``benchmarks/problems`` (bench's IPC-style
and scaled sets) or ``--problems DIR``.

Usage: ``python benchmarks/bench_planner.py [--repeats N] [--only SECTIONS] [--problems DIR]
[--timeout S] [--budget S] [--match REGEX]``.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
CORPUS = ROOT.parent / "shared" / "corpus" / "plansys2"
ENGINES = ("tamer", "aries", "fast-downward", "pyperplan")
KAIROS_CMD = str(Path(sys.executable).with_name("kairos"))
PLANSYS_CMD = str(Path(sys.executable).with_name("plansys"))

warnings.filterwarnings("ignore")


def load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg())


def med(xs) -> float:
    return statistics.median(xs)


def child_rss(cmd: list[str]) -> tuple[float, int, int, str, str]:
    """(wall s, exit code, peak RSS KB, stdout, stderr) of one cold command (its own rusage:
    os.wait4; stderr is read after stdout, fine for the short status lines these print)."""
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out = proc.stdout.read()
    err = proc.stderr.read()
    _, status, ru = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return time.perf_counter() - t, proc.returncode, ru.ru_maxrss, out, err


run_cold = child_rss


# ---------------------------------------------------------------------------
# problem sets
# ---------------------------------------------------------------------------
def factory_texts() -> tuple[str, str]:
    from factory_problems import plansys2_factory_problem_text

    return (CORPUS / "plansys2_domain_expert__test__pddl__factory.pddl").read_text(), (
        plansys2_factory_problem_text(3, 3)
    )


def problem_files(extra: list[Path]) -> list[tuple[str, Path, Path]]:
    """(name, domain file, problem file) of every set on disk."""
    out = []
    data = ROOT / "tests" / "data" / "planner"
    for dom in sorted(data.glob("*_domain.pddl")):
        prob = data / dom.name.replace("_domain", "_problem")
        if prob.exists():
            out.append((f"data/{dom.name.replace('_domain.pddl', '')}", dom, prob))
    pairs = [
        (
            "corpus planner simple_1",
            "plansys2_planner__test__pddl__domain_simple.pddl",
            "plansys2_planner__test__pddl__problem_simple_1.pddl",
        ),
        (
            "corpus planner simple_2 (unsolvable)",
            "plansys2_planner__test__pddl__domain_simple.pddl",
            "plansys2_planner__test__pddl__problem_simple_2.pddl",
        ),
        (
            "corpus constants_1",
            "plansys2_planner__test__pddl__domain_simple_constants.pddl",
            "plansys2_planner__test__pddl__problem_simple_constants_1.pddl",
        ),
        (
            "corpus executor simple_1",
            "plansys2_executor__test__pddl__domain_simple.pddl",
            "plansys2_executor__test__pddl__problem_simple_1.pddl",
        ),
        (
            "corpus charging (unsolvable)",
            "plansys2_domain_expert__test__pddl__domain_charging.pddl",
            "plansys2_domain_expert__test__pddl__problem_charging.pddl",
        ),
        (
            "corpus pddl_parser prob1",
            "plansys2_pddl_parser__test__pddl__dom1.pddl",
            "plansys2_pddl_parser__test__pddl__prob1.pddl",
        ),
    ]
    if CORPUS.is_dir():
        out += [(n, CORPUS / d, CORPUS / p) for n, d, p in pairs]
    roots = [ROOT / "benchmarks" / "problems", *extra]
    for root in roots:
        if not root.is_dir():
            continue
        for dom in sorted(root.rglob("domain.pddl")):
            probs = [f for f in dom.parent.glob("*.pddl") if f.name != "domain.pddl"]
            for prob in sorted(
                probs, key=lambda f: [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", f.stem)]
            ):
                out.append((f"{dom.parent.relative_to(root.parent)}/{prob.stem}", dom, prob))
    return out


def factory_cases() -> list[tuple[str, str, str]]:
    """(name, domain text, problem text) of generated factory problems."""
    from factory_problems import factory_domain_text, factory_problem_text

    dom, prob = factory_texts()
    out = [("factory plansys2 3r3c", dom, prob)]
    out += [
        (f"factory recharge {c}c3r", factory_domain_text(), factory_problem_text(c, 3)) for c in (1, 2, 3)
    ]
    return out


def _corpus_cases():
    from plansys.pddl import read_domain, read_problem

    pairs = [
        (
            "planner simple_1",
            "plansys2_planner__test__pddl__domain_simple.pddl",
            "plansys2_planner__test__pddl__problem_simple_1.pddl",
        ),
        (
            "planner constants_1",
            "plansys2_planner__test__pddl__domain_simple_constants.pddl",
            "plansys2_planner__test__pddl__problem_simple_constants_1.pddl",
        ),
        (
            "executor simple_1",
            "plansys2_executor__test__pddl__domain_simple.pddl",
            "plansys2_executor__test__pddl__problem_simple_1.pddl",
        ),
        (
            "domain_expert charging",
            "plansys2_domain_expert__test__pddl__domain_charging.pddl",
            "plansys2_domain_expert__test__pddl__problem_charging.pddl",
        ),
        (
            "terminal charging",
            "plansys2_terminal__test__pddl__simple_example.pddl",
            "plansys2_terminal__test__pddl__problem_charging.pddl",
        ),
        (
            "pddl_parser prob1",
            "plansys2_pddl_parser__test__pddl__dom1.pddl",
            "plansys2_pddl_parser__test__pddl__prob1.pddl",
        ),
    ]
    out = []
    if not CORPUS.is_dir():
        return out
    for name, dom, prob in pairs:
        d = read_domain(CORPUS / dom)
        out.append((name, d, read_problem(CORPUS / prob, d)))
    return out


def _factory_cases():
    from factory_problems import factory

    return [(f"factory {n} car(s)", *factory(n, 3)) for n in (1, 2, 3)]


def _direct(engine: str, domain, problem):
    """Warm direct UP calls: conversion and compilations done beforehand, solve (+ map back) only.

    Returns ``(run_direct, run_held)``: plain UP (engine made per call by UP's factory), or
    the engine work plansys does in its worker (see the module docstring)."""
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    from plansys.planner.engines import _map_back, compile_for, memo_kind
    from plansys.planner.up_convert import to_up

    up_problem, _ = to_up(domain, problem)
    compiled, results, _, reason = compile_for(engine, up_problem)
    if reason:
        return None
    held_compiled, held_results, _, _ = compile_for(engine, memo_kind(to_up(domain, problem)[0]))
    for r in results:  # plain UP: no memoised kinds on the problems the direct call sees
        r.problem.__dict__.pop("_plansys_memo_kind", None)
        r.problem.__dict__.pop("_plansys_kind", None)
    compiled.__dict__.pop("_plansys_memo_kind", None)
    compiled.__dict__.pop("_plansys_kind", None)

    def map_back(plan):
        for r in reversed(results):  # UP's own map back, as a UP user does it
            if plan is not None:
                plan = (
                    r.plan_back_conversion(plan)
                    if r.plan_back_conversion
                    else plan.replace_action_instances(r.map_back_action_instance)
                )
        return plan

    def run_factory():
        t = time.perf_counter()
        with OneshotPlanner(name=engine) as p:
            res = p.solve(compiled)
        map_back(res.plan)
        return time.perf_counter() - t

    held = get_environment().factory.engine(engine)()
    held.skip_checks = True

    def run_held():
        t = time.perf_counter()
        res = held.solve(held_compiled)
        _map_back(res.plan, held_results)
        return time.perf_counter() - t

    return run_factory, run_held


def overhead(planner, repeats: int) -> None:
    from unified_planning.shortcuts import get_environment

    from plansys.planner.engines import warm_up

    warm_up()
    get_environment().credits_stream = None
    from factory_problems import factory

    from plansys.pddl import read_domain, read_problem

    d = read_domain(ROOT / "domains" / "simple.pddl")
    cases = [
        ("simple", d, read_problem(ROOT / "problems" / "simple.pddl", d)),
        ("factory 1 car", *factory(1, 3)),
        ("factory 2 cars", *factory(2, 3)),
    ]
    print(
        "\n[up-a] overhead: warm Planner.solve (IPC+cached convert/compile+solve+map back+validate) vs direct warm UP solve"
    )
    print(
        f"{'problem':16s} {'engine':14s} {'direct s':>9s} {'held s':>9s} {'plansys s':>9s} {'up-val s':>9s}"
        f" {'ratio':>7s} {'r(held)':>7s} {'r(upval)':>8s}"
    )
    for cname, dom, prob in cases:
        for engine in ENGINES:
            if cname != "simple" and engine in ("tamer", "pyperplan"):
                continue  # tamer does not finish factory 2; pyperplan is slow there
            runs = _direct(engine, dom, prob)
            if runs is None:
                continue
            direct, held = runs
            direct(), held()
            planner.solve(dom, prob, planner=engine, timeout=60)
            ds, hs, ps, us = [], [], [], []
            planner.warm_up()
            for _ in range(repeats):  # interleaved, side by side
                ds.append(direct())
                hs.append(held())
                for v, acc in (("native", ps), ("up", us)):
                    planner.validate = v
                    t = time.perf_counter()
                    r = planner.solve(dom, prob, planner=engine, timeout=60)
                    acc.append(time.perf_counter() - t)
                    assert r.solved, r.message
                planner.validate = "native"
            dm, hm, pm, um = (statistics.median(x) for x in (ds, hs, ps, us))
            print(
                f"{cname:16s} {engine:14s} {dm:9.4f} {hm:9.4f} {pm:9.4f} {um:9.4f} {pm / dm:7.2f} {pm / hm:7.2f} {um / dm:8.2f}"
            )


def portfolio(planner, repeats: int, timeout: float) -> None:
    cases = _corpus_cases() + _factory_cases()
    strategies = ("auto", "kairos") + ENGINES
    print(f"\n[up-b] time to a validated plan (median of {repeats}; timeout {timeout:.0f} s; '-' = no plan)")
    print(f"{'problem':24s} " + " ".join(f"{s:>13s}" for s in strategies) + "   auto winner")
    for cname, dom, prob in cases:
        row = []
        winner = ""
        for s in strategies:
            n = repeats if s == "auto" else max(1, repeats // 2)
            times, ok = [], True
            for _ in range(n):
                planner.warm_up()  # a worker killed by a previous timeout must not steal the CPU
                t = time.perf_counter()
                r = planner.solve(dom, prob, planner=s, timeout=timeout)
                times.append(time.perf_counter() - t)
                if not r.solved:
                    ok = False
                    row.append(f"{'- ' + r.status[:9]:>13s}")
                    break
                if s == "auto":
                    winner = r.engine
            if ok:
                row.append(f"{statistics.median(times):13.4f}")
        print(f"{cname:24s} " + " ".join(row) + f"   {winner}")


# ---------------------------------------------------------------------------
# sections
# ---------------------------------------------------------------------------
def floor(repeats: int) -> None:
    py = med([run_cold([sys.executable, "-c", "pass"])[0] for _ in range(repeats)])
    hp = med([run_cold([PLANSYS_CMD, "--help"])[0] for _ in range(repeats)])
    print(f"\n[floor] cold: python -c pass {py * 1000:.1f} ms, plansys --help {hp * 1000:.1f} ms  ({load()})")


def factory_section(repeats: int) -> None:
    import kairos

    from plansys.pddl import parse_domain, parse_problem
    from plansys.planner import Planner

    dom_text, prob_text = factory_texts()
    tmp = Path(tempfile.mkdtemp())
    dom, prob = tmp / "factory.pddl", tmp / "factory_3r3c.pddl"
    dom.write_text(dom_text)
    prob.write_text(prob_text)
    print(f"\n[factory] PlanSys2 factory.pddl, 3 robots, 3 cars, first plan (median of {repeats}; {load()})")
    ps, ks, spans, kspans, rss = [], [], [], [], []
    for _ in range(repeats):
        w, code, kb, out, err = child_rss([PLANSYS_CMD, "plan", str(dom), str(prob), "--json"])
        import json

        ps.append(w)
        rss.append(kb)
        spans.append(json.loads(out)["makespan"])
        w2, _, _, kout, _ = child_rss(
            [KAIROS_CMD, str(dom), str(prob), "--no-anytime", "--threads", "1", "--timeout", "10"]
        )
        ks.append(w2)
        kspans.append(float(kout.split("makespan = ")[1].split()[0]))
    print(
        f"  cold  plansys plan       {med(ps) * 1000:7.1f} ms  makespan {med(spans):.3f}  peak RSS {med(rss) / 1024:.0f} MB   (target ≤ 500 ms, ≤ 45.008)"
    )
    print(f"  cold  kairos (command)   {med(ks) * 1000:7.1f} ms  makespan {med(kspans):.3f}")
    d = parse_domain(dom_text)
    p = parse_problem(prob_text, domain=d)
    kp = kairos.parse_problem(prob_text, kairos.parse_domain(dom_text))
    with Planner() as planner:
        planner.solve(d, p)
        wa, wt, wk = [], [], []
        for _ in range(max(repeats, 10)):
            t = time.perf_counter()
            r = planner.solve(d, p)
            wa.append(time.perf_counter() - t)
            t = time.perf_counter()
            rt = planner.solve(d, p, pddl_texts=(dom_text, prob_text))
            wt.append(time.perf_counter() - t)
            t = time.perf_counter()
            s = kairos.Planner().start(kp, timeout=10, anytime=False, threads=1)
            kplan = s.wait_first(10)
            wk.append(time.perf_counter() - t)
            s.stop()
    print(
        f"  warm  Planner.solve      {med(wa) * 1000:7.2f} ms  makespan {r.makespan:.3f}  peak concurrency {r.peak_concurrency}  [{r.engine}]"
    )
    print(f"  warm  + pddl_texts       {med(wt) * 1000:7.2f} ms  makespan {rt.makespan:.3f}")
    print(f"  warm  Kairos alone       {med(wk) * 1000:7.2f} ms  makespan {kplan.makespan():.3f}")


def ratio_cases(extra: list[Path], scaled_sizes: tuple[int, ...]) -> list[tuple[str, Path, Path]]:
    """(name, domain file, problem file): the sets on disk, factory variants and the scaled set
    (``gen_scaled.py``, written to a temporary folder) at ``scaled_sizes``."""
    tmp = Path(tempfile.mkdtemp(prefix="plansys-ratio-"))
    cases = list(problem_files(extra))
    for k, (name, dt, pt) in enumerate(factory_cases()):
        dom, prob = tmp / f"f{k}_domain.pddl", tmp / f"f{k}_problem.pddl"
        dom.write_text(dt)
        prob.write_text(pt)
        cases.append((name, dom, prob))
    if scaled_sizes:
        from gen_scaled import write_suite

        for sp in write_suite(tmp / "scaled", sizes=scaled_sizes):
            cases.append((f"scaled/{sp.family}/{sp.size}", sp.domain, sp.problem))
    return cases


def ratio_section(
    repeats: int, extra: list[Path], timeout: float, scaled_sizes: tuple[int, ...], match: str = ""
) -> None:
    """Warm time to the first plan: ``auto`` (models read from files, as a library caller
    reads them), ``auto`` on models without a source (Kairos reads plansys's written PDDL) and
    Kairos alone on its parsed problem, interleaved in rotating order; medians. Fast problems
    get more repetitions (up to ~1 s of Kairos time each, at most 25) so a median is not one
    unlucky scheduling slice of a shared machine."""
    import kairos

    from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem
    from plansys.planner import Planner

    cases = [c for c in ratio_cases(extra, scaled_sizes) if re.search(match, c[0])]
    print(
        f"\n[ratio] warm time to the first plan, ms (median of {repeats}-25 interleaved; limit {timeout:g} s; {load()})"
    )
    print(
        f"  {'problem':40s} {'auto':>9s} {'kairos':>9s} {'ratio':>6s} {'target':>8s}  ok?  {'auto(w)':>9s}  "
        f"{'auto 1st':>9s}  status [engine] makespans auto / kairos / auto(w)"
    )
    worst, checked, worst_first = [], 0, []
    compared, longer, ratios = 0, [], []
    with Planner(timeout=timeout) as planner:
        for name, dfile, pfile in cases:
            dt, pt = dfile.read_text(), pfile.read_text()
            try:
                d = read_domain(dfile)
                p = read_problem(pfile, domain=d)
                dw = parse_domain(dt)
                pw = parse_problem(pt, domain=dw)
            except Exception as exc:
                print(f"  {name:40s} plansys cannot read it: {str(exc)[:70]}")
                continue
            try:
                kp = kairos.parse_problem(pt, kairos.parse_domain(dt))
            except kairos.PddlError as exc:
                ra = planner.solve(d, p)
                print(
                    f"  {name:40s} {'-':>9s} Kairos refuses it ({str(exc)[:40]}); auto: {ra.status} [{ra.engine}]"
                )
                continue

            def run_kairos(kp=kp):
                t = time.perf_counter()
                s = kairos.Planner().start(kp, timeout=timeout, anytime=False, threads=1)
                kplan = s.wait_first(timeout + 1)
                el = time.perf_counter() - t
                res = s.wait().status.name.lower() if kplan is None else f"{kplan.makespan():.3f}"
                s.stop()
                return el, res, kplan is not None

            def run_auto(dm, pm, firsts=None):
                t = time.perf_counter()
                seen: list[float] = []
                r = planner.solve(dm, pm, on_plan=lambda _r: seen.append(time.perf_counter()))
                el = time.perf_counter() - t
                if firsts is not None:  # when the first validated plan was handed to on_plan
                    firsts.append(seen[0] - t if seen else el)
                return el, r

            planner.solve(d, p)  # warm: parsed and compiled once, as for any warm caller
            if planner.worker_pids():
                # a UP race (an earlier problem, or this warm-up) replaces the workers it stopped;
                # a replacement imports UP in the background (~1.5 s of a core), which is not
                # this problem's time: measured after it (data/speed after data/overlap's race:
                # auto 3.2 ms against 0.8 ms otherwise)
                planner.warm_up()
            k0, kres, ksolved = run_kairos()
            if not ksolved:  # nothing to compare: one run of auto says what it does
                el, ra = run_auto(d, p)
                print(
                    f"  {name:40s} {el * 1000:9.2f} {k0 * 1000:9.2f}  Kairos: {kres}; auto: {ra.status} [{ra.engine}]"
                )
                continue
            n = repeats if k0 > 1.0 else max(repeats, min(25, int(1.0 / max(k0, 1e-4))))
            a, k, w, a1 = [], [k0], [], []
            ra = rw = None
            for i in range(n):
                steps = ["a", "k", "w"] if k0 < 0.5 or i == 0 else ["a", "k"]  # auto(w): once when slow
                for step in steps[i % len(steps) :] + steps[: i % len(steps)]:
                    if step == "a":
                        el, ra = run_auto(d, p, a1)
                        a.append(el)
                    elif step == "k" and len(k) < n:
                        el, kres, ksolved = run_kairos()
                        k.append(el)
                    elif step == "w":
                        el, rw = run_auto(dw, pw)
                        w.append(el)
            am, km, wm, a1m = med(a) * 1000, med(k) * 1000, med(w) * 1000, med(a1) * 1000
            alone = planner.solve(d, p, planner="kairos")  # the files' text alone, validated
            if ra.solved:  # issue 26: auto's first plan is as short as the better of the two
                rivals = [q for q in (quality(alone, d, p), quality(rw, d, p)) if q is not None]
                compared += 1
                if rivals and quality(ra, d, p) > min(rivals) + 1e-6:
                    longer.append(name)
            target = 1.2 * km + 2.0
            both = ra.solved and ksolved
            ok = ("yes" if am <= target else "NO") if both else "  -"
            if both:
                checked += 1
                ratios.append(am / km)
                if am > target:
                    worst.append(f"{name} ({am:.1f} vs {km:.1f} ms)")
                if a1m > target:
                    worst_first.append(name)

            def ms(r):
                return "-" if r is None or r.makespan is None else f"{r.makespan:.3f}"

            print(
                f"  {name:40s} {am:9.2f} {km:9.2f} {am / km:6.2f} {target:8.2f}  {ok:3s}  {wm:9.2f}  "
                f"{a1m:9.2f}  {ra.status} [{ra.engine}] {ms(ra)} / {kres} / {ms(rw)}"
            )
    print(
        f"  within the target on {checked - len(worst)} of {checked} problems both solve; over it "
        f"(auto > 1.2 x kairos + 2 ms): {', '.join(worst) if worst else 'none'}  ({load()})"
    )
    print(
        f"  auto's first validated plan (handed to on_plan, 'auto 1st'; solve returns with the better "
        f"of the two texts' plans later) within the target on {checked - len(worst_first)} of {checked}; "
        f"over it: {', '.join(worst_first) or 'none'}"
    )
    print(
        f"  ratios auto / kairos: median {statistics.median(ratios):.2f}, max {max(ratios):.2f}"
        if ratios
        else "  no ratios"
    )
    print(
        f"  auto's first plan as short as the better of the files' (planner='kairos') and the canonical "
        f"text's (auto(w)) on {compared - len(longer)} of {compared} solved; longer: {', '.join(longer) or 'none'}"
    )


def quality(r, domain, problem) -> float | None:
    """Lower is better: a solved result's makespan (temporal) or number of actions; None unsolved."""
    from plansys.planner.validation import temporal

    if r is None or not r.solved:
        return None
    return r.makespan if temporal(domain, problem) else float(len(r.plan))


def timeout_files_section(dirs: list[Path], limit: float) -> None:
    """Cold ``plansys plan --timeout`` on every problem under ``dirs`` (e.g. the scaled set)."""
    import json

    import psutil

    cases = [c for d in dirs for c in problem_files([d]) if str(d) in str(c[1])]
    print(f"\n[timeout-files] cold plansys plan --timeout {limit:g} on {len(cases)} problems ({load()})")
    print(
        f"  {'problem':44s} {'MB in':>6s} {'wall s':>7s} {'over':>7s} {'status':>9s} {'engine':>8s} {'RSS MB':>7s} left"
    )
    worst = 0.0
    for name, dom, prob in cases:
        before = {c.pid for c in psutil.Process().children(recursive=True)}
        w, code, kb, out, err = child_rss(
            [PLANSYS_CMD, "plan", str(dom), str(prob), "--timeout", str(limit), "--json"]
        )
        left = [c for c in psutil.Process().children(recursive=True) if c.pid not in before]
        left = [c for c in left if c.is_running() and c.status() != "zombie"]
        try:
            res = json.loads(out)
            st, eng = res["status"], res.get("engine", "")
        except (json.JSONDecodeError, KeyError):
            st, eng = f"exit {code}", err.strip().splitlines()[-1][:30] if err.strip() else ""
        worst = max(worst, w - limit)
        size = prob.stat().st_size / 1e6
        print(
            f"  {name:44s} {size:6.2f} {w:7.3f} {w - limit:+7.3f} {st:>9s} {eng:>8s} {kb / 1024:7.0f} {len(left)}"
        )
    print(f"  worst overshoot {worst:+.3f} s (target ≤ +0.5 s, cold interpreter start included)")


def timeout_section(limit: float = 1.0) -> None:
    import psutil
    from factory_problems import factory, factory_domain_text, factory_problem_text

    from plansys.planner import Planner

    print(f"\n[timeout] --timeout {limit:g} on factory problems too big to plan ({load()})")
    print(
        f"  {'problem':22s} {'library s':>10s} {'over':>7s} {'status':>8s}   {'CLI s':>7s} {'over':>7s} {'status':>8s} {'peak RSS MB':>12s} left"
    )
    tmp = Path(tempfile.mkdtemp())
    dom = tmp / "factory.pddl"
    dom.write_text(factory_domain_text())
    for cars in (10, 15, 25, 40, 80):
        d, p = factory(cars, 3)
        with Planner() as planner:
            t = time.monotonic()
            r = planner.solve(d, p, timeout=limit)
            lib = time.monotonic() - t
        prob = tmp / f"f{cars}.pddl"
        prob.write_text(factory_problem_text(cars, 3))
        before = {c.pid for c in psutil.Process().children(recursive=True)}
        w, code, kb, out, err = child_rss(
            [PLANSYS_CMD, "plan", str(dom), str(prob), "--timeout", str(limit), "--json"]
        )
        left = [
            c
            for c in psutil.Process().children(recursive=True)
            if c.pid not in before and c.status() != "zombie"
        ]
        import json

        cst = json.loads(out)["status"] if out.strip() else f"exit {code}"
        print(
            f"  factory {cars:3d} cars      {lib:10.3f} {lib - limit:+7.3f} {r.status:>8s}   {w:7.3f} {w - limit:+7.3f} {cst:>8s} {kb / 1024:12.0f} {len(left)}"
        )


def anytime_section(extra: list[Path], budget: float) -> None:
    import kairos

    from plansys.pddl import parse_domain, parse_problem
    from plansys.planner import Planner

    cases = factory_cases() + [
        (n, d.read_text(), p.read_text()) for n, d, p in problem_files(extra) if "/" in n and "data/" not in n
    ]
    threads = min(4, os.cpu_count() or 1)
    print(f"\n[anytime] best makespan within {budget:g} s, {threads} threads each ({load()})")
    print(f"  {'problem':40s} {'auto --anytime':>15s} {'kairos anytime':>15s}")
    score_a = score_k = 0.0
    n = 0
    with Planner(timeout=budget) as planner:
        for name, dt, pt in cases:
            try:
                d = parse_domain(dt)
                p = parse_problem(pt, domain=d)
                kp = kairos.parse_problem(pt, kairos.parse_domain(dt))
            except Exception:
                continue
            r = planner.solve(d, p, anytime=True, quality_budget=budget, pddl_texts=(dt, pt))
            kr = kairos.Planner().solve(kp, timeout=budget, anytime=True, threads=threads)
            a = r.makespan if r.solved else None
            k = kr.plan.makespan() if kr.plan is not None and kairos.validate(kp, kr.plan).valid else None
            if a is None and k is None:
                print(f"  {name:40s} {'-':>15s} {'-':>15s}")
                continue
            best = min(x for x in (a, k) if x is not None)
            n += 1
            score_a += best / a if a else 0.0
            score_k += best / k if k else 0.0
            print(
                f"  {name:40s} {a if a is None else round(a, 3)!s:>15s} {k if k is None else round(k, 3)!s:>15s}"
            )
    print(f"  IPC score over {n} problems: auto --anytime {score_a:.2f}, Kairos anytime {score_k:.2f}")


def up_section(repeats: int) -> None:
    from plansys.planner import Planner

    with Planner(timeout=30, prestart=True) as planner:
        planner.warm_up()
        overhead(planner, repeats)
        portfolio(planner, repeats, timeout=10.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--only", default="floor,factory,ratio,timeout,anytime")
    ap.add_argument("--problems", action="append", type=Path, default=[])
    ap.add_argument("--timeout", type=float, default=10.0, help="per-problem limit in [ratio]")
    ap.add_argument(
        "--scaled-sizes",
        type=lambda t: tuple(int(x) for x in t.split(",") if x),
        default=(10, 100, 1000),
        help="scaled-set sizes in [ratio] (gen_scaled.py; empty: none)",
    )
    ap.add_argument("--match", default="", help="[ratio]: only problems whose name matches this regex")
    ap.add_argument("--budget", type=float, default=10.0, help="anytime budget in [anytime]")
    ap.add_argument("--timeout-dir", action="append", type=Path, default=[], help="[timeout-files] sets")
    ap.add_argument("--file-timeout", type=float, default=5.0, help="--timeout in [timeout-files]")
    args = ap.parse_args()
    only = set(args.only.split(","))
    if "floor" in only:
        floor(args.repeats)
    if "factory" in only:
        factory_section(args.repeats)
    if "ratio" in only:
        ratio_section(args.repeats, args.problems, args.timeout, args.scaled_sizes, args.match)
    if "timeout" in only:
        timeout_section()
    if "timeout-files" in only:
        timeout_files_section(args.timeout_dir, args.file_timeout)
    if "anytime" in only:
        anytime_section(args.problems, args.budget)
    if "up" in only:
        up_section(args.repeats)


if __name__ == "__main__":
    main()
