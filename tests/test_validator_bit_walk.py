"""The validator's bit walk (facts as bits of one int, for plans whose every action is plain
STRIPS) accepts exactly the plans the set walk accepts, with the same final state; whatever
it cannot accept it leaves, untouched, to the walk that words the verdict."""

from __future__ import annotations

import random

import pytest

from plansys.domain_expert import DomainExpert
from plansys.pddl import parse_domain, parse_problem
from plansys.planner import Planner
from plansys.planner.plan import Plan, PlanItem, parse_plan_text
from plansys.semantics import bit_walk as bw
from plansys.semantics import validate
from plansys.semantics.validate import initial_world_cached, validate_plan
from tests.corpus import CASES, load_case
from tests.test_planner_validator_vs_kairos import _extra_cases, variants
from tests.test_validator_fast_path import plan_and_variants


def _report(domain, problem, plan):
    r = validate_plan(domain, problem, plan)
    facts = sorted(r.final_state.facts) if r.final_state is not None else None
    return r.ok, r.message, r.failed_action_index, r.time, facts


def _both(domain, problem, plans, monkeypatch) -> tuple[list, list]:
    with_bits = [_report(domain, problem, p) for p in plans]
    with monkeypatch.context() as m:
        m.setattr(validate, "bit_walk", lambda *a: None)  # the set walk only
        sets_only = [_report(domain, problem, p) for p in plans]
    return with_bits, sets_only


# a temporal STRIPS domain where many actions share instants: switches (flipped in at most
# one time unit, zero included: the start and end of one action at one instant), lamps that
# need their switch on over all of their run, and an instantaneous action
LAMPS = parse_domain("""(define (domain lamps) (:requirements :typing :durative-actions :negative-preconditions)
  (:types switch lamp)
  (:predicates (on ?s - switch) (lit ?l - lamp) (wired ?l - lamp ?s - switch) (busy ?s - switch))
  (:durative-action flip-on :parameters (?s - switch) :duration (<= ?duration 1)
    :condition (and (at start (not (on ?s))) (at start (not (busy ?s))))
    :effect (and (at start (busy ?s)) (at end (on ?s)) (at end (not (busy ?s)))))
  (:durative-action flip-off :parameters (?s - switch) :duration (<= ?duration 1)
    :condition (and (at start (on ?s)) (at start (not (busy ?s))))
    :effect (and (at start (busy ?s)) (at end (not (on ?s))) (at end (not (busy ?s)))))
  (:durative-action light :parameters (?l - lamp ?s - switch) :duration (= ?duration 2)
    :condition (and (at start (wired ?l ?s)) (over all (on ?s)))
    :effect (and (at end (lit ?l))))
  (:action unlight :parameters (?l - lamp) :precondition (lit ?l) :effect (not (lit ?l))))""")
LAMPS_PROBLEM = parse_problem(
    """(define (problem p) (:domain lamps) (:objects s1 s2 s3 - switch l1 l2 l3 - lamp)
  (:init (on s1) (lit l3) (wired l1 s1) (wired l2 s2) (wired l3 s3) (wired l3 s1))
  (:goal (and (lit l1) (lit l2))))""",
    domain=LAMPS,
)
LAMPS_PLAN = "0: (flip-on s2) [1]\n1: (light l2 s2) [2]\n1: (light l1 s1) [2]"
TIMES = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)


def _random_item(rng: random.Random) -> PlanItem:
    kind = rng.choice(["flip-on", "flip-off", "light", "unlight"])
    t = rng.choice(TIMES)
    if kind == "light":
        lamp, switch = rng.choice(["l1", "l2", "l3"]), rng.choice(["s1", "s2", "s3"])
        return PlanItem(t, kind, [lamp, switch], rng.choice([2.0, 2.0, 1.0]))
    if kind == "unlight":
        return PlanItem(t, kind, [rng.choice(["l1", "l2", "l3"])], 0.0)
    return PlanItem(t, kind, [rng.choice(["s1", "s2", "s3"])], rng.choice([0.0, 0.5, 1.0, 1.5]))


def _lamp_plan_variant(rng: random.Random) -> Plan:
    """The valid plan with 1-3 random changes: an action added, repeated, moved or dropped."""
    items = list(parse_plan_text(LAMPS_PLAN).items)
    for _ in range(rng.randint(1, 3)):
        change = rng.choice(["add", "add", "repeat", "move", "drop"])
        if change == "add":
            items.append(_random_item(rng))
        elif change == "repeat" and items:
            it = rng.choice(items)
            items.append(PlanItem(it.start + rng.choice([0.0, 0.0, 0.5]), it.name, it.args, it.duration))
        elif change == "move" and items:
            it = rng.choice(items)
            it.start = max(0.0, it.start + rng.choice([-1.0, -0.5, 0.5, 1.0]))
        elif change == "drop" and items:
            items.pop(rng.randrange(len(items)))
    items.sort(key=lambda i: i.start)
    return Plan(items=items)


def test_random_plans_of_a_concurrent_strips_domain_get_the_same_report_on_both_walks(monkeypatch):
    rng = random.Random(7)
    plans = [parse_plan_text(LAMPS_PLAN), *(_lamp_plan_variant(rng) for _ in range(1500))]
    decided = []

    def counted(*args):
        got = bw.bit_walk(*args)
        decided.append(got is not None)
        return got

    monkeypatch.setattr(validate, "bit_walk", counted)
    with_bits, sets_only = _both(LAMPS, LAMPS_PROBLEM, plans, monkeypatch)
    assert with_bits == sets_only
    valid = sum(r[0] for r in with_bits)
    assert 100 <= valid <= len(plans) - 100  # (both kinds of verdict were compared)
    assert sum(decided) == valid  # every valid plan of plain STRIPS actions is the bit walk's
    peaks = [(validate_plan(LAMPS, LAMPS_PROBLEM, p).peak_concurrency, p.peak_concurrency) for p in plans]
    counted_on_the_way = [(walk, plan) for walk, plan in peaks if walk is not None]
    assert len(counted_on_the_way) == valid and all(walk == plan for walk, plan in counted_on_the_way)
    assert {plan for _, plan in counted_on_the_way} >= {2, 3, 4}


def test_a_valid_plain_strips_plan_is_decided_by_the_bit_walk_with_the_final_state():
    de = DomainExpert(LAMPS)
    plan = parse_plan_text(LAMPS_PLAN + "\n3.5: (unlight l1)")
    state, universe, goal, _ = initial_world_cached(de, LAMPS_PROBLEM)
    before = set(state.facts)
    assert bw.bit_walk(de, plan.items, state, universe, goal) is None  # (unlight l1): the goal fails
    assert state.facts == before  # ... and the state is as it was

    plan.items.pop()
    assert bw.bit_walk(de, plan.items, state, universe, goal) == (3.0, 2)  # makespan, peak concurrency
    assert state.facts == before | {("on", "s2"), ("lit", "l1"), ("lit", "l2")}
    assert validate_plan(de, LAMPS_PROBLEM, plan).message == "plan valid (3 actions, makespan 3.000)"


def test_what_the_bit_walk_cannot_accept_is_worded_by_the_general_walk():
    plan = parse_plan_text("0: (light l2 s2) [2]")  # s2 is off over all of it
    r = validate_plan(LAMPS, LAMPS_PROBLEM, plan)
    assert not r.ok and r.failed_action_index == 0
    assert "over-all condition (on s2) does not hold at 0.000" in r.message
    clash = parse_plan_text("0: (flip-on s2) [1]\n0: (flip-on s2) [1]")  # both write (busy s2) at 0
    assert "conflicting effects at 0.000" in validate_plan(LAMPS, LAMPS_PROBLEM, clash).message


def test_past_the_bit_limit_the_set_walk_decides(monkeypatch):
    de = DomainExpert(LAMPS)
    plan = parse_plan_text(LAMPS_PLAN)
    state, universe, goal, _ = initial_world_cached(de, LAMPS_PROBLEM)
    monkeypatch.setattr(bw, "MAX_BITS", 3)
    assert bw.bit_walk(de, plan.items, state, universe, goal) is None
    assert validate_plan(de, LAMPS_PROBLEM, plan).ok  # (the set walk)


@pytest.fixture(scope="module")
def planner():
    with Planner("kairos", timeout=10.0) as p:
        yield p


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_corpus_plans_and_variants_get_the_same_report_on_both_walks(case, planner, monkeypatch):
    de, pe = load_case(case)
    domain, problem = de.domain, pe.to_problem()
    res = planner.solve(domain, problem)
    if not res.solved:
        pytest.skip("Kairos has no plan for this case: nothing to compare")
    plans = plan_and_variants(domain, problem, res.plan, 3)
    with_bits, sets_only = _both(domain, problem, plans, monkeypatch)
    assert with_bits == sets_only


def test_the_factory_plan_and_its_variants_get_the_same_report_on_both_walks(planner, monkeypatch):
    d, p = next((d, p) for n, d, p in _extra_cases() if n == "factory 3 cars")
    res = planner.solve(d, p)
    assert res.solved
    plans = [res.plan, *(q for _, q in variants(res.plan, random.Random(5), n=30))]
    with_bits, sets_only = _both(d, p, plans, monkeypatch)
    assert with_bits == sets_only and with_bits[0][0]


def test_a_time_that_is_no_finite_number_is_refused_with_the_step_that_has_it():
    for start, duration in ((float("nan"), 1.0), (0.0, float("inf"))):
        plan = Plan(items=[*parse_plan_text(LAMPS_PLAN).items, PlanItem(start, "flip-on", ["s3"], duration)])
        r = validate_plan(LAMPS, LAMPS_PROBLEM, plan)
        assert not r.ok and r.failed_action_index == 3
        assert "must be finite numbers" in r.message


def test_a_candidate_not_expected_to_be_valid_skips_the_bit_walk_with_the_same_verdict(monkeypatch):
    calls = []
    monkeypatch.setattr(validate, "bit_walk", lambda *a: calls.append(a) or bw.bit_walk(*a))
    plan = parse_plan_text(LAMPS_PLAN)
    expected = validate_plan(LAMPS, LAMPS_PROBLEM, plan)
    assert expected.ok and len(calls) == 1
    r = validate_plan(LAMPS, LAMPS_PROBLEM, plan, expect_valid=False)
    assert (r.ok, r.message, sorted(r.final_state.facts)) == (
        expected.ok,
        expected.message,
        sorted(expected.final_state.facts),
    )
    assert len(calls) == 1  # (not asked again)


def test_a_knowledge_base_changed_between_two_validations_is_validated_as_it_is_now():
    from plansys.problem_expert import ProblemExpert

    pe = ProblemExpert(DomainExpert(LAMPS))
    pe.load_problem(LAMPS_PROBLEM)
    plan = parse_plan_text(LAMPS_PLAN)
    assert validate_plan(pe.de, pe, plan).ok
    pe.remove_fact("(on s1)")  # (light l1 s1) needs s1 on over all of its run
    r = validate_plan(pe.de, pe, plan)
    assert not r.ok and "(on s1)" in r.message
    pe.add_fact("(on s1)")
    pe.add_fact("(on s2)")  # now (flip-on s2) cannot start
    r = validate_plan(pe.de, pe, plan)
    assert not r.ok and r.failed_action_index == 0
    pe.remove_fact("(on s2)")
    assert validate_plan(pe.de, pe, plan).ok


def test_an_instantaneous_action_given_a_duration_leaves_the_peak_to_the_plan():
    plan = parse_plan_text(LAMPS_PLAN + "\n3: (light l3 s1) [2]\n5.5: (unlight l3) [2]")
    r = validate_plan(LAMPS, LAMPS_PROBLEM, plan)
    assert r.ok and r.peak_concurrency is None and plan.peak_concurrency == 2
    plan.items[-1].duration = 0.0
    r = validate_plan(LAMPS, LAMPS_PROBLEM, plan)
    assert r.ok and r.peak_concurrency == plan.peak_concurrency == 2


def test_an_end_and_a_start_apart_only_by_float_noise_are_one_instant_for_the_peak():
    assert 5.001 + 5.0 != 10.001
    plan = Plan(items=[PlanItem(5.001, "flip-on", ["s2"], 5.0), PlanItem(10.001, "flip-off", ["s2"], 1.0)])
    assert plan.peak_concurrency == 1
    assert Plan(items=[PlanItem(0.0, "a", [], 5.0), PlanItem(4.999, "b", [], 1.0)]).peak_concurrency == 2


def test_the_peak_of_a_plan_with_a_time_that_is_no_finite_number_is_still_counted():
    plan = Plan(items=[PlanItem(0.0, "a", [], 5.0), PlanItem(float("inf"), "b", [], 1.0)])
    assert plan.peak_concurrency == 1
