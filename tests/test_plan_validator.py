"""The native plan validator: temporal semantics, messages, and agreement with UP's validators."""

from __future__ import annotations

import random

import pytest

from plansys.domain_expert import DomainExpert
from plansys.pddl import parse_domain, parse_problem
from plansys.planner.plan import Plan, PlanItem, parse_plan_text
from plansys.semantics.validate import validate_plan

DOMAIN = """(define (domain deliver)
  (:requirements :strips :typing :durative-actions :fluents :timed-initial-literals)
  (:types robot room)
  (:predicates (at ?r - robot ?l - room) (connected ?a ?b - room) (door_open ?a ?b - room)
               (delivered ?l - room) (has_parcel ?r - robot))
  (:functions (battery ?r - robot))
  (:durative-action move
    :parameters (?r - robot ?a ?b - room)
    :duration (= ?duration 5)
    :condition (and (at start (at ?r ?a)) (at start (connected ?a ?b)) (at start (door_open ?a ?b))
                    (over all (door_open ?a ?b)) (at start (>= (battery ?r) 1)))
    :effect (and (at start (not (at ?r ?a))) (at end (at ?r ?b)) (at end (decrease (battery ?r) 1))))
  (:durative-action deliver
    :parameters (?r - robot ?l - room)
    :duration (and (>= ?duration 1) (<= ?duration 3))
    :condition (and (at start (at ?r ?l)) (over all (at ?r ?l)) (at start (has_parcel ?r)))
    :effect (and (at end (delivered ?l)) (at end (not (has_parcel ?r)))))
  (:action close
    :parameters (?a ?b - room)
    :precondition (door_open ?a ?b)
    :effect (not (door_open ?a ?b))))"""

PROBLEM = """(define (problem p1) (:domain deliver)
  (:objects r1 r2 - robot kitchen hall bath - room)
  (:init (at r1 kitchen) (at r2 hall) (has_parcel r1)
         (connected kitchen hall) (connected hall kitchen) (connected hall bath)
         (door_open kitchen hall) (door_open hall kitchen) (door_open hall bath)
         (= (battery r1) 2) (= (battery r2) 1)
         (at 30 (not (door_open hall bath))))
  (:goal (and (delivered bath))))"""

VALID = """0.000: (move r1 kitchen hall)  [5.000]
5.001: (move r1 hall bath)  [5.000]
10.002: (deliver r1 bath)  [2.000]"""


@pytest.fixture(scope="module")
def model():
    domain = parse_domain(DOMAIN)
    return DomainExpert(domain), domain, parse_problem(PROBLEM, domain=domain)


def check(model, text):
    de, _, problem = model
    return validate_plan(de, problem, parse_plan_text(text))


def test_a_valid_temporal_plan_is_accepted_with_the_final_state(model):
    r = check(model, VALID)
    assert r.ok, r.message
    assert ("delivered", "bath") in r.final_state.facts
    assert r.final_state.fluents[("battery", "r1")] == 0.0


def test_an_unmet_at_start_condition_names_action_condition_and_time(model):
    r = check(model, "0.000: (move r1 hall bath)  [5.000]")
    assert not r.ok and r.failed_action_index == 0 and r.time == 0.0
    assert (
        r.message
        == "start of action 0 (move r1 hall bath): at-start condition (at r1 hall) does not hold at 0.000"
    )


def test_an_over_all_condition_broken_in_the_middle_is_reported(model):
    r = check(model, VALID + "\n2.000: (close kitchen hall)  [0.000]")
    assert not r.ok and r.failed_action_index == 0 and r.time == 2.0
    assert "over-all condition (door_open kitchen hall) does not hold at 2.000" in r.message


def test_an_over_all_condition_may_change_exactly_at_the_end(model):
    """The end happening is not inside the open interval: closing the door at 5 is fine."""
    r = check(model, VALID + "\n5.000: (close kitchen hall)  [0.000]")
    assert r.ok, r.message


def test_a_wrong_duration_is_rejected(model):
    r = check(model, VALID.replace("[2.000]", "[4.000]"))
    assert not r.ok and r.failed_action_index == 2
    assert "duration 4 violates (<= ?duration 3)" in r.message
    assert not check(
        model,
        VALID.replace("0.000: (move r1 kitchen hall)  [5.000]", "0.000: (move r1 kitchen hall)  [4.000]"),
    ).ok


def test_an_unmet_goal_is_reported(model):
    r = check(model, "0.000: (move r1 kitchen hall)  [5.000]")
    assert not r.ok and r.failed_action_index is None
    assert r.message == "the goal does not hold at the end of the plan: (delivered bath) is not satisfied"


def test_numeric_preconditions_use_the_fluents(model):
    r = check(model, "0.000: (move r2 hall kitchen)  [5.000]\n5.001: (move r2 kitchen hall)  [5.000]")
    assert not r.ok and r.failed_action_index == 1
    assert "(>= (battery r2) 1)" in r.message


def test_timed_initial_literals_are_applied_at_their_time(model):
    late = "20.000: (move r1 kitchen hall)  [5.000]\n30.001: (move r1 hall bath)  [5.000]\n40.000: (deliver r1 bath)  [1.000]"
    r = check(model, late)
    assert not r.ok and r.failed_action_index == 1 and "(door_open hall bath)" in r.message
    # the TIL at 30 falls inside the second move of this plan
    r = check(
        model,
        "20.000: (move r1 kitchen hall)  [5.000]\n26.000: (move r1 hall bath)  [5.000]\n31.000: (deliver r1 bath)  [1.000]",
    )
    assert not r.ok and r.time == 30.0 and "over-all condition (door_open hall bath)" in r.message


def test_unknown_actions_and_bad_arguments_are_invalid(model):
    assert "unknown action 'fly'" in check(model, "0.000: (fly r1)  [1.000]").message
    assert "has type room" in check(model, "0.000: (move kitchen r1 hall)  [5.000]").message


def test_simultaneous_writes_of_one_fact_are_a_conflict(model):
    r = check(model, "0.000: (close hall bath)  [0.000]\n0.000: (close hall bath)  [0.000]")
    assert not r.ok and "conflicting effects at 0.000" in r.message


def test_the_validator_accepts_a_problem_expert(model):
    from plansys.problem_expert import ProblemExpert

    de, domain, problem = model
    pe = ProblemExpert(DomainExpert(domain))
    pe.load_problem(PROBLEM)
    assert validate_plan(pe.de, pe, parse_plan_text(VALID)).ok


def _mutations(rng: random.Random, base: list[PlanItem]) -> Plan:
    items = [it.model_copy() for it in base]
    for _ in range(rng.randint(0, 2)):
        kind = rng.choice(["shift", "drop", "dur", "swap_args", "add_close"])
        if kind == "shift" and items:
            it = rng.choice(items)
            it.start = max(0.0, it.start + rng.choice([-5.0, -1.0, -0.001, 0.001, 1.0, 5.0, 25.0]))
        elif kind == "drop" and items:
            items.pop(rng.randrange(len(items)))
        elif kind == "dur" and items:
            it = rng.choice(items)
            if it.duration:
                it.duration = rng.choice([0.5, 1.0, 2.0, 3.0, 5.0])
        elif kind == "swap_args" and items:
            it = rng.choice(items)
            if it.name == "move":
                it.args = [rng.choice(["r1", "r2"]), *it.args[1:]]
        elif kind == "add_close":
            a, b = rng.choice([("kitchen", "hall"), ("hall", "bath"), ("hall", "kitchen")])
            items.append(
                PlanItem(start=rng.choice([0.0, 2.0, 5.0, 7.0, 10.0, 11.0]), name="close", args=[a, b])
            )
    items.sort(key=lambda i: i.start)
    return Plan(items=items)


def test_agrees_with_unified_planning_time_triggered_validator_on_mutated_plans(model):
    """Random mutations (shifted times, dropped actions, other durations/arguments, extra
    actions) of a valid plan: our verdict equals UP's ``up_time_triggered_validator``."""
    from plansys.planner.up_validate import validate_with_up

    de, domain, problem = model
    base = parse_plan_text(VALID).items
    rng = random.Random(7)
    verdicts = []
    for _ in range(40):
        plan = _mutations(rng, base)
        ours = validate_plan(de, problem, plan)
        theirs, why = validate_with_up(domain, problem, plan)
        assert ours.ok == theirs, f"{plan.to_text()}\nours: {ours.message}\nUP: {why}"
        verdicts.append(ours.ok)
    assert any(verdicts) and not all(verdicts)  # both kinds were exercised


def test_agrees_with_unified_planning_on_a_sequential_corpus_plan():
    from plansys.pddl import read_domain
    from plansys.planner.up_validate import validate_with_up
    from tests.corpus import corpus_file

    domain = read_domain(corpus_file("plansys2_problem_expert__test__pddl__domain_simple_derived.pddl"))
    problem = parse_problem(
        """(define (problem t) (:domain simple)
      (:objects r2d2 - robot hall - room tp - room_with_teleporter)
      (:init (robot_at r2d2 tp) (is_teleporter_enabled tp) (is_teleporter_destination hall))
      (:goal (and (inferred-robot_at r2d2 hall))))""",
        domain=domain,
    )
    de = DomainExpert(domain)
    good = Plan(items=[PlanItem(start=0, name="teleport", args=["r2d2", "tp", "hall"])])
    bad = Plan(items=[PlanItem(start=0, name="teleport", args=["r2d2", "tp", "tp"])])
    for plan in (good, bad):
        ours = validate_plan(de, problem, plan)
        theirs, why = validate_with_up(domain, problem, plan)
        assert ours.ok == theirs, (ours.message, why)
    assert validate_plan(de, problem, good).ok
    assert not validate_plan(de, problem, bad).ok


def test_a_zero_duration_action_is_one_source_of_effects():
    domain = parse_domain("""(define (domain lamp) (:requirements :durative-actions)
      (:predicates (on) (blinked))
      (:durative-action blink :parameters () :duration (>= ?duration 0)
        :condition (at start (on))
        :effect (and (at start (not (on))) (at end (on)) (at end (blinked)))))""")
    problem = parse_problem(
        "(define (problem p) (:domain lamp) (:init (on)) (:goal (and (on) (blinked))))", domain=domain
    )
    r = validate_plan(domain, problem, parse_plan_text("0.000: (blink)  [0.000]"))
    assert r.ok, r.message
    assert validate_plan(domain, problem, parse_plan_text("0.000: (blink)  [1.000]")).ok
