"""Every PlanSys2 executor test problem of the corpus plans the same from a knowledge base
filled in any order as from its well-ordered file, and as well as POPF where PlanSys2's tests
(or the corpus README) state the plan: instances, facts, fluents and the goal's conjuncts
added in random orders (with duplicate facts and instances added then removed), or the
knowledge base loaded from the problem text with every list permuted."""

from __future__ import annotations

import random
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from plansys.domain_expert import DomainExpert
from plansys.errors import PlansysError
from plansys.pddl import model as m
from plansys.pddl import parse_problem, read_domain, read_problem
from plansys.pddl.writer import write_formula
from plansys.planner import Planner
from plansys.problem_expert import ProblemExpert
from tests.corpus import corpus_file
from tests.test_planner_insertion_order import ORDERED_SUB_GOALS

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from factory_problems import plansys2_factory_problem_text  # noqa: E402

EXECUTOR = "plansys2_executor__test__pddl__"
FACTORY = "plansys2_domain_expert__test__pddl__factory.pddl"
ORDERS = 6


def _case(name: str):
    """(domain, problem as read from its file) of one executor test problem."""
    if name == "ordered_sub_goals":
        d = read_domain(corpus_file(EXECUTOR + "domain_charging.pddl"))
        return d, parse_problem(ORDERED_SUB_GOALS, domain=d)
    if name.startswith("problem_simple_"):
        d = read_domain(corpus_file(EXECUTOR + "domain_simple.pddl"))
        return d, read_problem(corpus_file(f"{EXECUTOR}{name}.pddl"), d)
    if name == "bathroom":
        d = read_domain(corpus_file(EXECUTOR + "domain_simple_2.pddl"))
        return d, read_problem(Path(__file__).parent / "data/executor/simple2_bathroom.pddl", d)
    d = read_domain(corpus_file(FACTORY))
    p = parse_problem(plansys2_factory_problem_text(3, 3), domain=d)
    if name == "factory_car_1":  # PlanSys2's action_executor test: the same factory, one car
        p = replace(p, goal=m.And((m.Atom("car_assembled", (m.ObjectRef("car_1"),)),)))
    return d, p


def _permuted_text(p: m.Problem, rng: random.Random) -> str:
    objects = [f"{o.name} - {o.type}" for o in p.objects.values()]
    init = [f"({' '.join(g.key())})" for g in p.init_facts]
    init += [f"(= ({' '.join(k)}) {v})" for k, v in p.init_fluents.items()]
    goals = [write_formula(g) for g in p.goal.args]
    for part in (objects, init, goals):
        rng.shuffle(part)
    return (
        f"(define (problem permuted) (:domain {p.domain_name}) (:objects {' '.join(objects)})"
        f" (:init {' '.join(init)}) (:goal (and {' '.join(goals)})))"
    )


def _filled(d: m.Domain, p: m.Problem, seed: int) -> m.Problem:
    """``p`` through a knowledge base filled in the ``seed``-th random order."""
    rng = random.Random(seed)
    pe = ProblemExpert(DomainExpert(d))
    if seed % 2:
        pe.load_problem(_permuted_text(p, rng))
        return pe.to_problem()
    objects = list(p.objects.values())
    rng.shuffle(objects)
    for k, o in enumerate(objects):
        pe.add_instance(o.name, o.type)
        if k % 3 == 0:
            pe.add_instance(f"spare_{k}", o.type)  # added, then removed below
    facts = sorted(g.key() for g in p.init_facts)
    rng.shuffle(facts)
    for k, key in enumerate(facts):
        pe.add_fact(key)
        if k % 4 == 0:
            pe.add_fact(key)  # a duplicate
    fluents = sorted(p.init_fluents.items())
    rng.shuffle(fluents)
    for key, value in fluents:
        pe.set_fluent(key, value)
    for k in range(0, len(objects), 3):
        pe.remove_instance(f"spare_{k}")
    goals = list(p.goal.args)
    rng.shuffle(goals)
    pe.set_goal(m.And(tuple(goals)))
    return pe.to_problem()


@pytest.fixture(scope="module")
def planner():
    with Planner(timeout=20.0) as p:
        yield p


def _answer(res) -> tuple:
    return ("solved", res.plan.to_text()) if res.solved else (res.status,)


@pytest.mark.parametrize(
    "name",
    ["ordered_sub_goals", "problem_simple_1", "problem_simple_2", "bathroom", "factory", "factory_car_1"],
)
def test_the_knowledge_base_in_any_order_plans_as_the_file_does(planner, name):
    d, p = _case(name)
    from_file = planner.solve(d, p)
    answers = {_answer(planner.solve(d, _filled(d, p, seed))) for seed in range(ORDERS)}
    assert answers == {_answer(from_file)}


def test_the_ordered_sub_goals_plan_patrols_wp1_then_wp2_in_popfs_makespan(planner):
    d, p = _case("ordered_sub_goals")
    res = planner.solve(d, _filled(d, p, 0))
    assert res.makespan == pytest.approx(20.0)  # PlanSys2's expected order: wp1, then wp2
    patrols = [it.args[1] for it in res.plan.items if it.name == "patrol"]
    assert patrols == ["wp1", "wp2"]


def test_problem_simple_1_gets_plansys2s_three_actions(planner):
    d, p = _case("problem_simple_1")
    res = planner.solve(d, _filled(d, p, 2))
    assert [it.signature() for it in res.plan.items] == [
        "(move leia kitchen bedroom)",
        "(approach leia bedroom jack)",
        "(talk leia jack jack m1)",
    ]


def test_problem_simple_2_has_no_plan_from_the_knowledge_base_either(planner):
    d, p = _case("problem_simple_2")
    res = planner.solve(d, _filled(d, p, 0))
    assert res.status == "unsolvable" and "(robot_talk leia m1 jack)" in res.message


def test_the_bathroom_plan_starts_by_asking_for_a_charge_and_is_no_longer_than_popfs(planner):
    d, p = _case("bathroom")
    res = planner.solve(d, _filled(d, p, 4))
    assert len(res.plan.items) == 6
    assert res.plan.items[0].signature() == "(askcharge leia entrance chargingroom)"
    assert res.makespan <= 30.005 + 1e-9  # POPF's plan (tests/corpus.SIMPLE2_PLAN)


def test_the_factory_plan_uses_all_three_robots_within_45_008(planner):
    d, p = _case("factory")
    res = planner.solve(d, _filled(d, p, 0))
    assert res.makespan <= 45.008 + 1e-9
    assert {it.args[0] for it in res.plan.items} == {"robot1", "robot2", "robot3"}


def test_problem_simple_3s_syntax_error_names_the_place_and_leaves_the_knowledge_base_as_it_was():
    d, p = _case("problem_simple_1")
    pe = ProblemExpert(DomainExpert(d))
    pe.load_problem(p)
    before = pe.snapshot()
    with pytest.raises(PlansysError, match=r"problem_simple_3\.pddl:14:4: unknown section keyword ':goa'"):
        pe.load_problem(corpus_file(EXECUTOR + "problem_simple_3.pddl"))
    assert pe.snapshot() == before
