"""The validator's set fast path (a plain-STRIPS ground action checked and applied as frozen
sets) says exactly what the general evaluation says: the same verdict, message, failed
step, time and state on Kairos's plans and on their broken variants."""

from __future__ import annotations

import random

import pytest

from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem
from plansys.planner import Planner
from plansys.semantics import actions
from plansys.semantics.validate import validate_plan
from tests.corpus import CASES, load_case
from tests.test_planner_validator_vs_kairos import QUIRK_CASES, _extra_cases, retyped, variants


def _report(domain, problem, plan):
    r = validate_plan(domain, problem, plan)
    facts = sorted(r.final_state.facts) if r.final_state is not None else None
    return r.ok, r.message, r.failed_action_index, r.time, facts  # where it stopped, and what held there


def plan_and_variants(domain, problem, plan, seed: int) -> list:
    """``plan``, its shifted / dropped / swapped variants and its retyped ones (seeded)."""
    objects = sorted({*domain.constants, *problem.objects})
    return [
        plan,
        *(p for _, p in variants(plan, random.Random(seed))),
        *(p for _, p in retyped(plan, objects, random.Random(seed + 1))),
    ]


TEMPORAL_AND_QUIRK_NAMES = ["factory 3 cars", "concurrency", *QUIRK_CASES]


def temporal_or_quirk_case(name: str) -> tuple:
    """The (domain, problem) of one of :data:`TEMPORAL_AND_QUIRK_NAMES`."""
    extra = {n: (d, p) for n, d, p in _extra_cases()}
    if name in extra:
        return extra[name]
    dom, prob = QUIRK_CASES[name]
    d = read_domain(dom)
    return d, read_problem(prob, d)


def _compare(domain, problem, planner, seed, monkeypatch) -> int:
    res = planner.solve(domain, problem)
    if not res.solved:
        return 0
    plans = plan_and_variants(domain, problem, res.plan, seed)
    fast = [_report(domain, problem, p) for p in plans]
    with monkeypatch.context() as m:
        m.setattr(actions.GroundAction, "set_view", lambda self: None)  # the general path only
        general = [_report(domain, problem, p) for p in plans]
    assert fast == general
    return len(plans)


@pytest.fixture(scope="module")
def planner():
    with Planner("kairos", timeout=10.0) as p:
        yield p


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_corpus_plans_and_variants_get_the_same_report_on_both_paths(case, planner, monkeypatch):
    de, pe = load_case(case)
    if not _compare(de.domain, pe.to_problem(), planner, len(case[0]), monkeypatch):
        pytest.skip("Kairos has no plan for this case: nothing to compare")


@pytest.mark.parametrize("name", TEMPORAL_AND_QUIRK_NAMES)
def test_temporal_and_quirk_plans_get_the_same_report_on_both_paths(name, planner, monkeypatch):
    d, p = temporal_or_quirk_case(name)
    assert _compare(d, p, planner, 11, monkeypatch) >= 7


DOMAIN = parse_domain("""(define (domain w) (:requirements :typing :durative-actions :fluents
    :derived-predicates :negative-preconditions :equality)
  (:types door)
  (:predicates (open ?d - door) (locked ?d - door) (passable ?d - door))
  (:functions (wear ?d - door))
  (:derived (passable ?d - door) (and (open ?d) (not (locked ?d))))
  (:durative-action shut :parameters (?d ?e - door) :duration (= ?duration 1)
    :condition (and (at start (open ?d)) (at start (not (locked ?d))) (at start (not (= ?d ?e))))
    :effect (and (at end (not (open ?d)))))
  (:durative-action walk :parameters (?d - door) :duration (= ?duration 2)
    :condition (over all (passable ?d)) :effect (at end (increase (wear ?d) 1))))""")
PROBLEM = parse_problem(
    """(define (problem w1) (:domain w) (:objects d1 d2 - door)
  (:init (open d1) (= (wear d1) 0) (= (wear d2) 0)) (:goal (and (not (open d1)))))""",
    domain=DOMAIN,
)


def test_plain_strips_groundings_get_a_set_view_and_the_others_do_not():
    from plansys.domain_expert import DomainExpert
    from plansys.semantics.validate import initial_world_cached

    de = DomainExpert(DOMAIN)
    _, universe, _, _ = initial_world_cached(de, PROBLEM)
    shut = de.ground("shut", ("d1", "d2"), universe).set_view()
    assert shut is not None
    assert shut.at_start == (frozenset({("open", "d1")}), frozenset({("locked", "d1")}))
    assert shut.end_changes.deletes == {("open", "d1")} and not shut.end_changes.adds
    assert de.ground("shut", ("d1", "d1"), universe).set_view() is None  # (not (= ?d ?e)) never holds
    assert de.ground("walk", ("d1",), universe).set_view() is None  # a derived condition, a numeric effect


def test_a_failing_set_check_reports_what_the_general_check_says():
    from plansys.planner.plan import parse_plan_text

    plan = parse_plan_text("0: (shut d2 d1) [1]")  # d2 is not open
    r = validate_plan(DOMAIN, PROBLEM, plan)
    assert not r.ok and r.failed_action_index == 0
    assert "at-start condition (open d2) does not hold" in r.message
    assert validate_plan(DOMAIN, PROBLEM, parse_plan_text("0: (shut d1 d2) [1]")).ok


def test_the_same_fact_written_twice_at_one_instant_is_still_a_conflict():
    from plansys.planner.plan import parse_plan_text

    plan = parse_plan_text("0: (shut d1 d2) [1]\n0: (shut d1 d2) [1]")  # both delete (open d1) at 1
    r = validate_plan(DOMAIN, PROBLEM, plan)
    assert not r.ok and "conflicting effects at 1.000" in r.message
