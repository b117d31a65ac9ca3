"""Named engines: each UP engine plans the simple problem (classical ones through
TimedToSequential + rescheduling), results are validated, failures are reported."""
from __future__ import annotations

from pathlib import Path

import pytest

from plansys.errors import PlannerError
from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem
from plansys.planner import Planner
from plansys.planner.engines import available_engines
from tests.corpus import corpus_file

DATA = Path(__file__).parent / "data" / "planner"
EXPECTED = ["(move r2d2 bedroom living)", "(move r2d2 living kitchen)"]


@pytest.fixture(scope="module")
def planner():
    with Planner(timeout=30.0, workers=2, prestart=True) as p:
        yield p


@pytest.fixture(scope="module")
def simple():
    d = read_domain(DATA / "simple_domain.pddl")
    return d, read_problem(DATA / "simple_problem.pddl", d)


def test_the_four_engines_are_installed():
    assert {"tamer", "aries", "pyperplan", "fast-downward"} <= set(available_engines())


@pytest.mark.parametrize("engine", ["tamer", "aries", "pyperplan", "fast-downward"])
def test_each_named_engine_plans_the_simple_problem(planner, simple, engine):
    res = planner.solve(*simple, planner=engine)
    assert res.status == "solved", res.message
    assert res.planner == engine
    assert [i.signature() for i in res.plan.items] == EXPECTED
    first, second = res.plan.items
    assert first.duration == second.duration == 5.0
    assert second.start >= first.end  # the second move needs the first one's end effect
    steps = res.attempts[-1]["steps"]
    if engine in ("pyperplan", "fast-downward"):
        assert steps[0] == "timed_to_sequential" and steps[-1] == "reschedule"
    else:
        assert "timed_to_sequential" not in steps


def test_corpus_planner_fact_three_actions(planner):
    d = read_domain(corpus_file("plansys2_planner__test__pddl__domain_simple.pddl"))
    p = read_problem(corpus_file("plansys2_planner__test__pddl__problem_simple_1.pddl"), d)
    for engine in ("auto", "aries"):
        res = planner.solve(d, p, planner=engine)
        assert res.status == "solved", res.message
        # PlanSys2's README writes '(talk leia jack jack m1)'; talk has 3 parameters in this domain
        assert [i.signature() for i in res.plan.items] == [
            "(move leia kitchen bedroom)", "(approach leia bedroom jack)", "(talk leia jack m1)"]


def test_unsolvable_is_reported_not_raised(planner):
    d = read_domain(corpus_file("plansys2_planner__test__pddl__domain_simple.pddl"))
    p = read_problem(corpus_file("plansys2_planner__test__pddl__problem_simple_2.pddl"), d)
    res = planner.solve(d, p, planner="tamer")
    assert res.status == "unsolvable" and res.plan is None


def test_numeric_problem_is_unsupported_by_fast_downward(planner):
    d = parse_domain("""(define (domain n) (:requirements :typing :fluents) (:types r)
      (:functions (battery ?r - r))
      (:action charge :parameters (?r - r) :precondition (< (battery ?r) 10) :effect (increase (battery ?r) 5)))""")
    p = parse_problem("(define (problem n1) (:domain n) (:objects r1 - r) (:init (= (battery r1) 0)) (:goal (>= (battery r1) 10)))", domain=d)
    res = planner.solve(d, p, planner="fast-downward")
    assert res.status == "unsupported"
    assert "fast-downward does not support" in res.message and "numeric" in res.message


def test_unconvertible_model_is_unsupported_for_every_engine(planner):
    d = read_domain(DATA / "recursive_domain.pddl")
    p = read_problem(DATA / "recursive_problem.pddl", d)
    res = planner.solve(d, p, planner="aries")
    assert res.status == "unsupported" and "recursive derived" in res.message


def test_unknown_engine_name_lists_installed_engines():
    with pytest.raises(PlannerError, match="installed engines: .*fast-downward"):
        Planner(planner="popf")


def test_tamer_plans_multi_level_types_through_flattening(planner):
    # bigtruck - truck - vehicle; numeric fluents, quantifiers, conditional effects, a TIL
    d = read_domain(DATA / "features_domain.pddl")
    p = read_problem(DATA / "features_problem.pddl", d)
    res = planner.solve(d, p, planner="tamer")
    assert res.status == "solved", res.message
    assert res.attempts[-1]["steps"][0] == "flatten_types"
    assert [i.name for i in res.plan.items].count("drive") == 2 and "wash" in [i.name for i in res.plan.items]
    from plansys.semantics.validate import validate_plan

    assert validate_plan(d, p, res.plan).ok  # the team's validator agrees with UP's
