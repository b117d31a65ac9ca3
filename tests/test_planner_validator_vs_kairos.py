"""plansys's validator agrees with Kairos's (VAL semantics) on the corpus and on broken plans.

For every PlanSys2 corpus case the reader loads and Kairos solves (plus the factory and the
required-concurrency problem), the plan Kairos returns and 12 seeded random variants of it
(one start shifted by -5.001 .. +5.001, one action dropped, two starts swapped) are checked by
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
    plans = [("kairos's plan", res.plan), *variants(res.plan, random.Random(seed))]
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
    assert checked == 13 and disagreements == []
