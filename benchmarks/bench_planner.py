"""Planner benchmarks (medians, measured side by side in one run).

(a) overhead of plansys' warm-worker path (a full ``Planner.solve`` round trip: IPC,
    cached conversion + compilation, solve, map back, rescheduling, validation of the
    returned plan by the native validator; the ``up-val`` column adds UP's validator,
    ``validate="up"``) over a direct, warm, in-process UP call of the same engine on an
    already-built and already-compiled UP problem, with no validation (target ≤ 10 %).
    Two direct baselines: ``direct`` is plain UP, what a UP user writes (``with
    OneshotPlanner(name=...)`` per call, UP recomputing ``problem.kind`` as it does, UP's
    own plan-back conversion); ``held`` is exactly the engine work plansys does inside its
    worker (one engine instance made beforehand, memoised kinds, plansys' map back), so
    ``plansys / held`` is the pure wrapper overhead (IPC, rescheduling, validation, plan
    conversion);
(b) time to a *validated* plan: the ``auto`` portfolio vs each single UP engine through
    plansys, on PlanSys2 corpus problems and on factory problems (target: no worse than
    the best single engine, < 1 s where any strategy can do it).

Usage: ``python benchmarks/bench_planner.py [repeats]`` (default 5).
"""

from __future__ import annotations

import statistics
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
CORPUS = ROOT.parent / "shared" / "corpus" / "plansys2"
ENGINES = ("tamer", "aries", "fast-downward", "pyperplan")

warnings.filterwarnings("ignore")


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
        "\n(a) overhead: warm Planner.solve (IPC+cached convert/compile+solve+map back+validate) vs direct warm UP solve"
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
    strategies = ("auto",) + ENGINES
    print(f"\n(b) time to a validated plan (median of {repeats}; timeout {timeout:.0f} s; '-' = no plan)")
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
                    winner = r.planner
            if ok:
                row.append(f"{statistics.median(times):13.4f}")
        print(f"{cname:24s} " + " ".join(row) + f"   {winner}")


def main() -> None:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    from plansys.planner import Planner

    with Planner(timeout=30, prestart=True) as planner:
        t = time.perf_counter()
        from plansys.pddl import read_domain, read_problem

        d = read_domain(ROOT / "domains" / "simple.pddl")
        p = read_problem(ROOT / "problems" / "simple.pddl", d)
        planner.solve(d, p, planner="aries")  # wait for warm workers
        print(f"workers warm after {time.perf_counter() - t:.2f} s")
        ns = []
        for _ in range(50):
            t = time.perf_counter()
            r = planner.solve(d, p)
            ns.append(time.perf_counter() - t)
        print(f"auto (native) on simple, warm: median {statistics.median(ns) * 1000:.2f} ms  [{r.planner}]")
        overhead(planner, repeats)
        portfolio(planner, repeats, timeout=10.0)


if __name__ == "__main__":
    main()
