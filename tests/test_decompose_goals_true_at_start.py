"""A goal that already holds at the start and that another subgoal's subplan undoes (a robot
that must be back at its base after its patrol, PlanSys2's usual "return to the dock") is
planned again by the decomposition's goal agenda, instead of the merged plan failing the goal
check and the decomposition giving up."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from plansys.pddl import parse_domain, parse_problem
from plansys.planner.strategies.base import Task
from plansys.planner.strategies.decompose import DecomposeStrategy
from plansys.planner.validation import PlanCheck
from plansys.semantics.validate import validate_plan

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from gen_scaled import scale_domain  # noqa: E402

EDGES = " ".join(f"(connected wp{i} wp{i + 1}) (connected wp{i + 1} wp{i})" for i in range(7))
PATROL_AND_RETURN = f"""(define (problem back_home) (:domain patrol)
  (:objects r1 r2 - robot {" ".join(f"wp{i}" for i in range(8))} - waypoint)
  (:init (robot_at r1 wp0) (robot_at r2 wp7) {EDGES})
  (:goal (and {" ".join(f"(patrolled wp{i})" for i in range(8))} (robot_at r1 wp0) (robot_at r2 wp7))))"""


def test_robots_patrol_and_come_back_to_where_they_started():
    d = parse_domain(scale_domain("patrol"))
    p = parse_problem(PATROL_AND_RETURN, domain=d)
    t0 = time.monotonic()
    out = DecomposeStrategy(2048).solve(Task(d, p, t0, t0 + 30.0, PlanCheck(d, p)))
    assert out.status == "solved", out.message
    assert validate_plan(d, p, out.plan).ok
    last = {}
    for it in out.plan.items:
        if it.name == "move":
            last[it.args[0]] = it.args[2]
    assert last == {"r1": "wp0", "r2": "wp7"}
    assert any("true at the start" in line for line in out.explain)
