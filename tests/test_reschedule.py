"""Rescheduling a sequential plan into the earliest-start temporal plan its causal
structure allows; the result must validate."""

from __future__ import annotations

from pathlib import Path

from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem
from plansys.planner.plan import parse_plan_text
from plansys.planner.reschedule import conflicts, read_write_sets, reschedule
from plansys.semantics.validate import validate_plan

DATA = Path(__file__).parent / "data" / "planner"

TWO_ROBOTS = parse_domain((DATA / "simple_domain.pddl").read_text())
PROBLEM = parse_problem(
    """(define (problem two) (:domain simple)
  (:objects r1 r2 - robot a b c - room)
  (:init (robot_at r1 a) (robot_at r2 b) (connected a b) (connected b c) (connected b a))
  (:goal (and (robot_at r1 b) (robot_at r2 c))))""",
    domain=TWO_ROBOTS,
)


def test_independent_actions_start_together():
    seq = parse_plan_text("0: (move r2 b c) [5]\n5.01: (move r1 a b) [5]")
    # r1 enters b, which r2 leaves: different facts (robot_at r1 b vs robot_at r2 b)
    plan = reschedule(TWO_ROBOTS, PROBLEM, seq)
    assert [(i.start, i.signature()) for i in plan.items] == [(0.0, "(move r2 b c)"), (0.0, "(move r1 a b)")]
    assert validate_plan(TWO_ROBOTS, PROBLEM, plan).ok


def test_dependent_actions_wait_for_the_end_plus_epsilon():
    d = read_domain(DATA / "simple_domain.pddl")
    p = read_problem(DATA / "simple_problem.pddl", d)
    seq = parse_plan_text("0: (move r2d2 bedroom living) [5]\n7: (move r2d2 living kitchen) [5]")
    plan = reschedule(d, p, seq)
    assert [i.start for i in plan.items] == [0.0, 5.001]
    assert validate_plan(d, p, plan).ok
    assert not validate_plan(d, p, reschedule(d, p, seq, eps=0.0)).ok  # UP needs the separation


def test_over_all_reads_conflict_with_writes():
    d = parse_domain("""(define (domain w) (:requirements :typing :durative-actions) (:types door)
      (:predicates (open ?d - door) (passed ?d - door))
      (:durative-action pass :parameters (?d - door) :duration (= ?duration 3)
        :condition (over all (open ?d)) :effect (at end (passed ?d)))
      (:durative-action shut :parameters (?d - door) :duration (= ?duration 1)
        :condition (at start (open ?d)) :effect (at end (not (open ?d)))))""")
    p = parse_problem(
        "(define (problem w1) (:domain w) (:objects d1 d2 - door) (:init (open d1) (open d2)) (:goal (and (passed d1) (not (open d1)) (not (open d2)))))",
        domain=d,
    )
    seq = parse_plan_text("0: (pass d1) [3]\n3.01: (shut d1) [1]\n4.02: (shut d2) [1]")
    plan = reschedule(d, p, seq)
    starts = {i.signature(): i.start for i in plan.items}
    assert starts == {"(pass d1)": 0.0, "(shut d1)": 3.001, "(shut d2)": 0.0}
    assert validate_plan(d, p, plan).ok
    assert conflicts(read_write_sets(d, "pass", ["d1"]), read_write_sets(d, "shut", ["d1"]))
    assert not conflicts(read_write_sets(d, "pass", ["d1"]), read_write_sets(d, "shut", ["d2"]))


def test_quantified_reads_are_wildcards():
    d = parse_domain("""(define (domain q) (:requirements :typing :universal-preconditions) (:types t)
      (:predicates (on ?x - t) (done))
      (:action finish :parameters () :precondition (forall (?x - t) (on ?x)) :effect (done))
      (:action flip :parameters (?x - t) :precondition (and) :effect (on ?x)))""")
    reads, _ = read_write_sets(d, "finish", [])
    assert ("p", "on", (None,)) in reads
    assert conflicts(read_write_sets(d, "flip", ["a"]), read_write_sets(d, "finish", []))


def test_left_shift_removes_slack_and_keeps_what_the_validator_needs():
    import time

    from plansys.planner.reschedule import left_shift

    slack = parse_plan_text("0: (move r2 b c) [5]\n20: (move r1 a b) [5]\n40: (move r1 b c) [5]")
    valid = lambda plan: validate_plan(TWO_ROBOTS, PROBLEM_CHAIN, plan).ok  # noqa: E731
    shifted = left_shift(slack, valid, time.monotonic() + 10)
    # r1 can enter b at once (r2 leaves it at 0); its second move waits for its first to end
    assert [(i.start, i.signature()) for i in shifted.items] == [
        (0.0, "(move r2 b c)"),
        (0.0, "(move r1 a b)"),
        (5.001, "(move r1 b c)"),
    ]
    assert valid(shifted) and shifted.makespan < slack.makespan


def test_left_shift_keeps_the_plan_when_no_move_validates():
    import time

    from plansys.planner.reschedule import left_shift

    slack = parse_plan_text("0: (move r2 b c) [5]\n20: (move r1 a b) [5]")
    assert left_shift(slack, lambda plan: False, time.monotonic() + 10) is slack


PROBLEM_CHAIN = parse_problem(
    """(define (problem chain) (:domain simple)
  (:objects r1 r2 - robot a b c - room)
  (:init (robot_at r1 a) (robot_at r2 b) (connected a b) (connected b c) (connected b a))
  (:goal (and (robot_at r1 c) (robot_at r2 c))))""",
    domain=TWO_ROBOTS,
)


ONLY_R1 = parse_problem(
    """(define (problem one) (:domain simple)
  (:objects r1 r2 - robot a b c - room)
  (:init (robot_at r1 a) (robot_at r2 b) (connected a b) (connected b c) (connected b a))
  (:goal (and (robot_at r1 b))))""",
    domain=TWO_ROBOTS,
)


def test_drop_redundant_leaves_out_an_action_the_goal_does_not_need():
    import time

    from plansys.planner.reschedule import drop_redundant

    plan = parse_plan_text("0: (move r2 b c) [5]\n0: (move r1 a b) [5]")
    valid = lambda p: validate_plan(TWO_ROBOTS, ONLY_R1, p).ok  # noqa: E731
    lean = drop_redundant(plan, valid, time.monotonic() + 10)
    assert [i.signature() for i in lean.items] == ["(move r1 a b)"]  # r2's move served nothing
    assert valid(lean)


def test_drop_redundant_keeps_every_action_a_valid_plan_needs():
    import time

    from plansys.planner.reschedule import drop_redundant

    chain = parse_plan_text("0: (move r2 b c) [5]\n0: (move r1 a b) [5]\n5.001: (move r1 b c) [5]")
    valid = lambda p: validate_plan(TWO_ROBOTS, PROBLEM_CHAIN, p).ok  # noqa: E731
    assert valid(chain)
    assert drop_redundant(chain, valid, time.monotonic() + 10) is chain


def test_the_key_tables_give_the_starts_every_pair_compared_gives():
    import random

    from plansys.planner.plan import PlanItem
    from plansys.planner.reschedule import _rw_of, _starts_by_key, _starts_by_pairs

    d = read_domain(DATA / "simple_domain.pddl")
    rw = _rw_of(d)
    rng = random.Random(1)
    robots, rooms = ["r1", "r2", "r3"], ["a", "b", "c", "d"]
    parallel = 0
    for _ in range(200):  # random moves of three robots, one after another
        items = [
            PlanItem(float(k), "move", [rng.choice(robots), *rng.sample(rooms, 2)], rng.choice([1.0, 5.0]))
            for k in range(rng.randint(2, 12))
        ]
        rws = [rw(it.name, it.args)[0] for it in items]
        for eps in (0.001, 0.0):
            starts = _starts_by_key(items, rw, eps)
            assert starts == _starts_by_pairs(items, rws, eps)
            parallel += len(set(starts)) < len(starts)  # (some actions do start together)
    assert parallel >= 200


def test_read_write_sets_are_asked_again_when_the_domain_changed():
    from dataclasses import replace

    from plansys.planner.reschedule import _rw_of

    d = read_domain(DATA / "simple_domain.pddl")
    before, ground = _rw_of(d)("move", ("r2d2", "bedroom", "living"))
    d.durative_actions["move"] = replace(d.durative_actions["move"], effects_end=())
    after, _ = _rw_of(d)("move", ("r2d2", "bedroom", "living"))
    assert ground and ("p", "robot_at", ("r2d2", "living")) in before[1]
    assert ("p", "robot_at", ("r2d2", "living")) not in after[1]  # the writes went with the effect
