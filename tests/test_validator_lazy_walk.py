"""A plan longer than the grounder's memo is walked with each step's ground action made when
the walk reaches it and dropped after (``validate.LAZY_STEPS``): the report is the one the
walk over actions grounded up front gives, on Kairos's plans and their broken variants."""

from __future__ import annotations

import pytest

from plansys.planner import Planner
from plansys.semantics import validate
from plansys.semantics.validate import validate_plan
from tests.corpus import CASES, load_case
from tests.test_validator_fast_path import (
    TEMPORAL_AND_QUIRK_NAMES,
    plan_and_variants,
    temporal_or_quirk_case,
)


def _report(domain, problem, plan):
    # expect_valid=False: the set walk decides every plan, the valid ones too (no bit walk)
    r = validate_plan(domain, problem, plan, expect_valid=False)
    facts = sorted(r.final_state.facts) if r.final_state is not None else None
    return r.ok, r.message, r.failed_action_index, r.time, facts


def _compare(domain, problem, planner, seed, monkeypatch) -> int:
    res = planner.solve(domain, problem)
    if not res.solved:
        return 0
    plans = plan_and_variants(domain, problem, res.plan, seed)
    up_front = [_report(domain, problem, p) for p in plans]
    with monkeypatch.context() as m:
        m.setattr(validate, "LAZY_STEPS", 0)  # every plan walked lazily
        lazy = [_report(domain, problem, p) for p in plans]
    assert lazy == up_front
    return len(plans)


@pytest.fixture(scope="module")
def planner():
    with Planner("kairos", timeout=10.0) as p:
        yield p


@pytest.mark.parametrize("case", CASES[:12], ids=[c[0] for c in CASES[:12]])
def test_corpus_plans_and_variants_get_the_same_report_walked_lazily(case, planner, monkeypatch):
    de, pe = load_case(case)
    if not _compare(de.domain, pe.to_problem(), planner, len(case[0]), monkeypatch):
        pytest.skip("Kairos has no plan for this case: nothing to compare")


@pytest.mark.parametrize("name", TEMPORAL_AND_QUIRK_NAMES)
def test_temporal_and_quirk_plans_get_the_same_report_walked_lazily(name, planner, monkeypatch):
    d, p = temporal_or_quirk_case(name)
    assert _compare(d, p, planner, 11, monkeypatch) >= 7


def test_a_lazy_walk_holds_the_running_actions_only(monkeypatch):
    """After the walk, no event of a long plan holds its ground action (what kept ~1.9 KB a
    step alive for the whole walk)."""
    held: list = []
    real = validate._reach

    def spy(events, i, j, *rest):
        real(events, i, j, *rest)
        held.append(events)

    monkeypatch.setattr(validate, "_reach", spy)
    monkeypatch.setattr(validate, "LAZY_STEPS", 0)
    from tests.test_planner_validator_vs_kairos import _extra_cases as extra

    d, p = {n: (d, p) for n, d, p in extra()}["factory 3 cars"]
    with Planner("kairos", timeout=10.0) as planner:
        res = planner.solve(d, p)
    assert res.solved
    assert validate_plan(d, p, res.plan, expect_valid=False).ok
    events = held[-1]
    assert len(events) == 2 * len(res.plan)
    assert all(ev.ground is None and ev.sets is None for ev in events)
