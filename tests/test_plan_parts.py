"""A plan's independent parts judge leaving one action out as the whole plan's validator does,
so the decomposition's pass dropping unneeded actions completes within a budget of validated
actions: the plan it gives depends on the problem, not on how fast the machine validates."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from plansys.pddl import parse_domain, parse_problem
from plansys.planner.plan import Plan, parse_plan_text
from plansys.planner.plan_parts import plan_parts
from plansys.planner.reschedule import drop_redundant
from plansys.planner.strategies.base import Task
from plansys.planner.strategies.decompose import DecomposeStrategy
from plansys.planner.validation import PlanCheck
from plansys.semantics.validate import validate_plan

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from gen_scaled import problem_text, scale_domain  # noqa: E402

ROAD_TRIP = parse_domain(scale_domain("road_trip"))
# two cars on a line of cities a - b - c, every city a station; both cars visit b
TWO_CARS = parse_problem(
    """(define (problem two_cars) (:domain road_trip)
  (:objects c1 c2 - car a b c - city)
  (:init (road a b) (road b a) (road b c) (road c b)
         (= (distance a b) 10) (= (distance b a) 10) (= (distance b c) 10) (= (distance c b) 10)
         (gas_station a) (gas_station b) (gas_station c)
         (car_at c1 a) (car_at c2 c)
         (= (fuel c1) 30) (= (fuel c2) 30) (= (fuel_capacity c1) 30) (= (fuel_capacity c2) 30)
         (= (speed c1) 10) (= (speed c2) 10))
  (:goal (and (visited b) (visited a))))""",
    domain=ROAD_TRIP,
)
PLAN = parse_plan_text(
    """0.000: (refuel c1 a) [5]
0.000: (drive c2 c b) [1]
1.001: (refuel c2 b) [5]
5.001: (drive c1 a b) [1]
6.002: (drive c2 b a) [1]"""
)


def _in_order(plan):
    return sorted(plan.items, key=lambda i: i.start)


def _valid(problem, items) -> bool:
    return validate_plan(ROAD_TRIP, problem, Plan(items=list(items)), expect_valid=False).ok


def test_each_car_of_a_road_trip_is_a_part_and_the_shared_goal_fact_joins_none():
    items = _in_order(PLAN)
    parts = plan_parts(ROAD_TRIP, TWO_CARS, items)
    assert parts is not None
    by_part = sorted(sorted(items[k].args[0] for k in members) for members in parts.members)
    assert by_part == [["c1", "c1"], ["c2", "c2", "c2"]]  # (visited b), added by both, joins nothing


def test_leaving_out_one_action_is_judged_on_its_part_as_on_the_whole_plan():
    items = _in_order(PLAN)
    assert validate_plan(ROAD_TRIP, TWO_CARS, PLAN).ok
    verdicts = []
    for k in range(len(items)):
        parts = plan_parts(ROAD_TRIP, TWO_CARS, items)  # fresh: a verdict of True is recorded
        whole = validate_plan(
            ROAD_TRIP, TWO_CARS, Plan(items=items[:k] + items[k + 1 :]), expect_valid=False
        ).ok
        assert parts.valid_without(k, [True] * len(items), _valid) == whole, items[k].signature()
        verdicts.append(whole)
    # both refuels and c1's drive can go alone; c2's drives cannot (its refuel needs it at b,
    # and (visited a) has no other adder)
    assert verdicts == [True, False, True, True, False]


def test_the_last_adder_of_a_goal_fact_stays():
    items = _in_order(PLAN)
    lean = drop_redundant(PLAN, _valid, time.monotonic() + 10, parts=plan_parts(ROAD_TRIP, TWO_CARS, items))
    assert validate_plan(ROAD_TRIP, TWO_CARS, lean).ok
    assert sorted(i.signature() for i in lean.items) == ["(drive c2 b a)", "(drive c2 c b)"]


def test_a_budget_of_validated_actions_ends_the_pass_the_same_way_however_slow_the_clock(monkeypatch):
    items = _in_order(PLAN)
    fast: dict = {}
    slow: dict = {}
    ticks = [0.0]

    def slow_valid(problem, its) -> bool:
        ticks[0] += 1000.0  # each validation "takes" 1,000 s of a fake clock
        return _valid(problem, its)

    first = drop_redundant(
        PLAN,
        _valid,
        time.monotonic() + 10,
        parts=plan_parts(ROAD_TRIP, TWO_CARS, items),
        budget=5,
        report=fast,
    )
    real = time.monotonic
    monkeypatch.setattr(time, "monotonic", lambda: real() + ticks[0])
    again = drop_redundant(
        PLAN, slow_valid, real() + 1e6, parts=plan_parts(ROAD_TRIP, TWO_CARS, items), budget=5, report=slow
    )
    assert [i.signature() for i in again.items] == [i.signature() for i in first.items]
    assert fast["cut"] == slow["cut"] == "budget" and fast["tries"] == slow["tries"] == 3


def _decompose(d, p, limit: float = 60.0):
    t0 = time.monotonic()
    return DecomposeStrategy(2048).solve(Task(d, p, t0, t0 + limit, PlanCheck(d, p)))


@pytest.fixture(scope="module")
def road_trip_200():
    text = problem_text("road_trip", 200)
    return ROAD_TRIP, parse_problem(text, domain=ROAD_TRIP)


def _slow_validator(monkeypatch, seconds: float) -> None:
    """Every validation of a candidate (``expect_valid=False``) moves the clock ``seconds`` on."""
    import plansys.planner.validation as validation

    offset = [0.0]
    real_clock, real_report = time.monotonic, validation.native_report

    def report(de, problem, plan, expect_valid=True):
        if not expect_valid:
            offset[0] += seconds
        return real_report(de, problem, plan, expect_valid)

    monkeypatch.setattr(validation, "native_report", report)
    monkeypatch.setattr(time, "monotonic", lambda: real_clock() + offset[0])


def test_the_decomposed_plan_does_not_depend_on_how_fast_candidates_are_validated(road_trip_200, monkeypatch):
    d, p = road_trip_200
    quick = _decompose(d, p)
    assert quick.status == "solved", quick.message
    merged = next(x for x in quick.explain if x.startswith("merged:"))
    assert "actions it does not need" in merged and "of 46 candidates tried" in merged
    _slow_validator(monkeypatch, 0.1)  # 46 candidates: 4.6 s of a loaded machine's time
    slow = _decompose(d, p)
    assert slow.status == "solved", slow.message
    assert slow.plan.to_text() == quick.plan.to_text()
    assert validate_plan(d, p, slow.plan).ok


def test_a_pass_the_time_limit_cut_says_so(road_trip_200, monkeypatch):
    d, p = road_trip_200
    _slow_validator(monkeypatch, 2.0)  # slower than the safety net (a tenth of the time left)
    out = _decompose(d, p)
    assert out.status == "solved", out.message
    merged = next(x for x in out.explain if x.startswith("merged:"))
    assert "stopped by the time limit (this plan depends on the machine's speed)" in merged
