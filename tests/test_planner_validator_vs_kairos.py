"""plansys's validator agrees with Kairos's (VAL semantics) on the corpus and on broken plans.

For every PlanSys2 corpus case the reader loads and Kairos solves (plus the factory, the
required-concurrency problem, and the three PDDL quirks with the IPC families that have
them: zenotravel's bare 0-ary functions, storage's type under two parents, tms's objects
with two types), the plan Kairos returns, 12 seeded random variants of it (one start
shifted by -5.001 .. +5.001, one action dropped, two starts swapped) and 6 with one
argument replaced by another object (a type misuse, or the wrong object) are checked by
``plansys.semantics.validate.validate_plan`` and by ``kairos.validate``: the verdicts must be
the same on every plan, with one explained exception:

* **Interference at one instant.** Kairos follows VAL: two actions whose effects or
  conditions interfere must be separated by epsilon (``validate.interference``). plansys's
  validator follows unified-planning's ``TimeTriggeredPlanValidator`` (see
  :mod:`plansys.semantics.validate`): a happening's conditions are checked in the state
  before it and its effects applied together, without an epsilon rule. A start shifted
  onto another action's start can make such a plan: 1 in ~330 here (multidomain example:
  ``pick_object`` and ``askcharge`` both at 0.000, ``askcharge`` deleting the
  ``robot_at`` that ``pick_object`` needs at start). UP's validator cannot confirm it on
  that plan: it rejects Kairos's own plan there (an ``over all`` condition that another
  action's at-end effect makes true at the very instant the action starts), where
  plansys and Kairos both accept it.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest

from plansys.pddl import read_domain, read_problem
from plansys.planner import Planner
from plansys.planner.plan import Plan
from plansys.semantics.validate import validate_plan
from tests.corpus import CASES, load_case

DATA = Path(__file__).parent / "data" / "planner"
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from factory_problems import factory  # noqa: E402

SHIFTS = (-5.001, -2.5, -0.001, 0.001, 2.5, 5.001)


def variants(plan: Plan, rng: random.Random, n: int = 12) -> list[tuple[str, Plan]]:
    out = []
    for _ in range(n):
        kind = rng.choice(["shift", "drop", "swap"])
        items = [i.model_copy() for i in plan.items]
        if kind == "shift" and items:
            k = rng.randrange(len(items))
            items[k].start = max(0.0, items[k].start + rng.choice(SHIFTS))
        elif kind == "drop" and items:
            items.pop(rng.randrange(len(items)))
        elif kind == "swap" and len(items) >= 2:
            a, b = rng.sample(range(len(items)), 2)
            items[a].start, items[b].start = items[b].start, items[a].start
        items.sort(key=lambda i: i.start)
        out.append((kind, Plan(items=items)))
    return out


def retyped(plan: Plan, objects: list[str], rng: random.Random, n: int = 6) -> list[tuple[str, Plan]]:
    """Plans with one argument of one action replaced by another object of the problem
    (often of another type): both validators must refuse a type misuse alike."""
    out = []
    for _ in range(n):
        items = [i.model_copy(deep=True) for i in plan.items]
        with_args = [i for i in items if i.args]
        if not with_args or len(objects) < 2:
            break
        it = rng.choice(with_args)
        k = rng.randrange(len(it.args))
        it.args[k] = rng.choice([o for o in objects if o != it.args[k]])
        out.append(("retype", Plan(items=items)))
    return out


def _extra_cases():
    d, p = factory(cars=3, robots=3)
    cd = read_domain(DATA / "concurrency_domain.pddl")
    return [
        ("factory 3 cars", d, p),
        ("concurrency", cd, read_problem(DATA / "concurrency_problem.pddl", cd)),
    ]


@pytest.fixture(scope="module")
def kairos_planner():
    with Planner("kairos", timeout=10.0) as p:
        yield p


def _check(name, domain, problem, planner, seed) -> tuple[int, list[str]]:
    import kairos

    from plansys.planner.kairos_engine import kairos_problem

    res = planner.solve(domain, problem)
    if not res.solved:
        return 0, []
    kp = kairos_problem(domain, problem)
    disagreements = []
    objects = sorted({*domain.constants, *problem.objects})
    plans = [
        ("kairos's plan", res.plan),
        *variants(res.plan, random.Random(seed)),
        *retyped(res.plan, objects, random.Random(seed + 1)),
    ]
    for kind, plan in plans:
        ours = validate_plan(domain, problem, plan)
        theirs = kairos.validate(kp, kairos.parse_plan(plan.to_text()))
        if bool(ours.ok) != bool(theirs.valid):
            why = "; ".join(str(d) for d in theirs.diagnostics)
            if ours.ok and "[validate.interference]" in why:
                continue  # explained in the module docstring: UP's semantics, no epsilon rule
            disagreements.append(
                f"{name} / {kind}: plansys {ours.ok} ({ours.message}) kairos {theirs.valid} ({why})"
            )
    return len(plans), disagreements


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_corpus_plans_and_their_variants_get_the_same_verdict(case, kairos_planner):
    de, pe = load_case(case)
    checked, disagreements = _check(case[0], de.domain, pe.to_problem(), kairos_planner, seed=len(case[0]))
    if not checked:
        pytest.skip("Kairos has no plan for this case (unsolvable or refused): nothing to compare")
    assert disagreements == []


@pytest.mark.parametrize("name", ["factory 3 cars", "concurrency"])
def test_temporal_plans_and_their_variants_get_the_same_verdict(name, kairos_planner):
    (_, d, p) = next(c for c in _extra_cases() if c[0] == name)
    checked, disagreements = _check(name, d, p, kairos_planner, seed=7)
    assert checked == 19 and disagreements == []


QUIRKS = Path(__file__).parent / "data" / "quirks"
IPC = Path(__file__).resolve().parent.parent / "benchmarks" / "problems" / "ipc"
# the three PDDL quirks (tests/data/quirks) and the IPC families that have them: zenotravel
# (0-ary functions without parentheses), storage (a type under two parents), tms (objects
# with two types)
QUIRK_CASES = {
    "bare function": (QUIRKS / "zeno_domain.pddl", QUIRKS / "zeno_problem.pddl"),
    "type under two parents": (QUIRKS / "storage_domain.pddl", QUIRKS / "storage_problem.pddl"),
    "object with two types": (QUIRKS / "machine_shop_domain.pddl", QUIRKS / "machine_shop_problem.pddl"),
    **{
        f"ipc {fam} {pn}": (IPC / fam / "domain.pddl", IPC / fam / f"{pn}.pddl")
        for fam in ("zenotravel", "storage", "tms")
        for pn in ("p01",)  # p02 and p03 take seconds each to plan: p01 keeps the file fast
    },
}


@pytest.mark.parametrize("name", QUIRK_CASES)
def test_quirk_families_plans_and_their_variants_get_the_same_verdict(name, kairos_planner):
    dom, prob = QUIRK_CASES[name]
    d = read_domain(dom)
    checked, disagreements = _check(name, d, read_problem(prob, d), kairos_planner, seed=len(name))
    assert checked >= 7 and disagreements == []
