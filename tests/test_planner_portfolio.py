"""The auto portfolio: cheap in-process strategy first, UP strategies with real timeouts,
first validated plan wins, attempts are recorded."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from plansys.pddl import read_domain, read_problem
from plansys.planner import Planner, plan_problem
from plansys.semantics.validate import validate_plan
from tests.corpus import corpus_file

DATA = Path(__file__).parent / "data" / "planner"
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from factory_problems import factory  # noqa: E402


@pytest.fixture(scope="module")
def planner():
    with Planner(timeout=30.0, prestart=True) as p:
        yield p


def _load(dom: str, prob: str):
    d = read_domain(DATA / dom)
    return d, read_problem(DATA / prob, d)


def test_small_problem_is_solved_in_process_without_workers():
    d, p = _load("simple_domain.pddl", "simple_problem.pddl")
    with Planner() as fresh:
        res = fresh.solve(d, p)
        assert res.status == "solved" and res.planner == "native"
        assert fresh.worker_pids() == []  # no UP process was needed
    assert [i.to_text() for i in res.plan.items] == [
        "0.000: (move r2d2 bedroom living)  [5.000]",
        "5.001: (move r2d2 living kitchen)  [5.000]",
    ]
    assert validate_plan(d, p, res.plan).ok
    assert [a["strategy"] for a in res.attempts] == ["native"]


def test_native_plans_can_also_be_checked_by_up(planner):
    d, p = _load("simple_domain.pddl", "simple_problem.pddl")
    planner.validate = "up"
    try:
        res = planner.solve(d, p)
    finally:
        planner.validate = "native"
    assert res.status == "solved" and res.planner == "native"
    assert "validators_disagree" not in res.attempts[0]


def test_required_concurrency_is_served_by_a_temporal_engine(planner):
    d, p = _load("concurrency_domain.pddl", "concurrency_problem.pddl")
    res = planner.solve(d, p)
    assert res.status == "solved", res.message
    assert res.planner in ("aries", "tamer")
    by = {a["strategy"]: a for a in res.attempts}
    assert by["native"]["status"] == "unsolvable"  # no sequential plan: not a proof
    sw, cr = sorted(res.plan.items, key=lambda i: i.name, reverse=True)
    assert sw.name == "switch_on" and sw.start < cr.end < sw.end  # cross ends while the light is on
    assert validate_plan(d, p, res.plan).ok


def test_unsolvable_is_proved_in_process(planner):
    d = read_domain(corpus_file("plansys2_planner__test__pddl__domain_simple.pddl"))
    p = read_problem(corpus_file("plansys2_planner__test__pddl__problem_simple_2.pddl"), d)
    res = planner.solve(d, p)
    assert res.status == "unsolvable" and res.planner == "native"
    assert "robot_talk leia m1 jack" in res.message


def test_factory_goes_to_the_up_strategies_and_records_the_winner(planner):
    d, p = factory(cars=2, robots=3)
    res = planner.solve(d, p, timeout=30)
    assert res.status == "solved", res.message
    assert res.planner in ("fast-downward", "aries", "tamer", "pyperplan")
    assert len(res.plan) >= 14
    assert validate_plan(d, p, res.plan).ok
    strategies = [a["strategy"] for a in res.attempts]
    assert strategies[0] == "native" and res.planner in strategies
    # rescheduled: never longer than running the actions one after another
    assert res.plan.makespan <= sum(i.duration for i in res.plan.items) + 0.001 * len(res.plan)


def test_plan_problem_convenience_closes_its_workers():
    d, p = _load("simple_domain.pddl", "simple_problem.pddl")
    res = plan_problem(d, p, planner="native", timeout=5)
    assert res.solved and res.planner == "native"


def test_recursive_derived_predicates_are_planned_in_process(planner):
    # UP 1.3 cannot express them (every UP engine: unsupported); the native search can
    d, p = _load("recursive_domain.pddl", "recursive_problem.pddl")
    res = planner.solve(d, p)
    assert res.status == "solved" and res.planner == "native"
    assert [i.signature() for i in res.plan.items] == ["(go n1 n3)"]
    up_only = planner.solve(d, p, planner="aries")
    assert up_only.status == "unsupported" and "recursive derived predicates path" in up_only.message
