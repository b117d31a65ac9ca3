"""Which actions of a plan a later condition or the goal surely needs: those
``drop_redundant`` does not try to leave out (each try is one validation of the whole plan)."""

from __future__ import annotations

import time
from pathlib import Path

from plansys.pddl import parse_domain, parse_problem
from plansys.planner.plan import parse_plan_text
from plansys.planner.reschedule import drop_redundant
from plansys.planner.support import needed_actions
from plansys.semantics.validate import validate_plan

DATA = Path(__file__).parent / "data" / "planner"
SIMPLE = parse_domain((DATA / "simple_domain.pddl").read_text())


def _problem(goal: str):
    return parse_problem(
        f"""(define (problem p) (:domain simple)
  (:objects r1 r2 - robot a b c - room)
  (:init (robot_at r1 a) (robot_at r2 b) (connected a b) (connected b c) (connected b a))
  (:goal (and {goal})))""",
        domain=SIMPLE,
    )


def _items(text: str):
    return sorted(parse_plan_text(text).items, key=lambda i: i.start)


def test_a_chain_of_moves_to_the_goal_is_needed_action_by_action():
    items = _items("0: (move r1 a b) [5]\n5.001: (move r1 b c) [5]")
    assert needed_actions(SIMPLE, _problem("(robot_at r1 c)"), items) == {0, 1}


def test_a_move_nothing_reads_afterwards_is_not_needed():
    items = _items("0: (move r2 b c) [5]\n0: (move r1 a b) [5]")
    got = needed_actions(SIMPLE, _problem("(robot_at r1 b)"), items)
    assert [items[k].signature() for k in sorted(got)] == ["(move r1 a b)"]


def test_an_effect_that_was_true_already_makes_no_action_needed():
    # r1 goes a -> b -> a -> b: the goal's (robot_at r1 b) comes from the last move, which
    # needs the third; the second move's (robot_at r1 a) only feeds the third, and so on
    items = _items("0: (move r1 a b) [5]\n5.001: (move r1 b a) [5]\n10.002: (move r1 a b) [5]")
    assert needed_actions(SIMPLE, _problem("(robot_at r1 b)"), items) == {0, 1, 2}
    # the goal true from the start: no later condition reads what the moves make true
    # except the next move, and the last one's effect is read by nothing
    assert 2 not in needed_actions(SIMPLE, _problem("(robot_at r2 b)"), items)


def test_drop_redundant_does_not_try_the_needed_actions():
    problem = _problem("(robot_at r1 b)")
    plan = parse_plan_text("0: (move r2 b c) [5]\n0: (move r1 a b) [5]")
    order = sorted(plan.items, key=lambda i: i.start)
    tried: list[int] = []

    def valid(p) -> bool:
        tried.append(len(p))
        return validate_plan(SIMPLE, problem, p).ok

    lean = drop_redundant(plan, valid, time.monotonic() + 10, needed_actions(SIMPLE, problem, order))
    assert [i.signature() for i in lean.items] == ["(move r1 a b)"]
    assert tried == [1]  # one try: r2's move; r1's, which the goal needs, never left out
