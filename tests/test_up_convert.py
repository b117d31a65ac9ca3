"""up_convert: our PDDL model -> unified-planning, and UP plans -> our Plan (no PDDL text)."""

from __future__ import annotations

from pathlib import Path

import pytest

from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem
from plansys.planner.up_convert import UnsupportedFeature, from_up_plan, to_up, to_up_plan

DATA = Path(__file__).parent / "data" / "planner"


def _features():
    d = read_domain(DATA / "features_domain.pddl")
    return d, read_problem(DATA / "features_problem.pddl", d)


def test_types_objects_and_constants_keep_the_hierarchy():
    up, names = to_up(*_features())
    bigtruck = up.user_type("bigtruck")
    assert bigtruck.father.name == "truck" and bigtruck.father.father.name == "vehicle"
    assert {o.name for o in up.all_objects} == {"t1", "a", "b", "depot"}  # constant included


def test_numeric_fluents_default_to_zero_and_keep_initial_values():
    up, _ = to_up(*_features())
    fuel = up.fluent("fuel")
    assert fuel.type.is_real_type()
    t1 = up.object("t1")
    assert up.initial_value(fuel(t1)).constant_value() == 3
    assert up.initial_value(up.fluent("dist")(up.object("a"), up.object("b"))).constant_value() == 3
    assert up.fluents_defaults[fuel].constant_value() == 0


def test_durative_action_timings_duration_interval_and_timed_effects():
    from unified_planning.model.timing import EndTiming, StartTiming

    up, _ = to_up(*_features())
    drive = up.action("drive")
    assert str(drive.duration.lower) == "dist(a, b)" and str(drive.duration.upper) == "(2 * dist(a, b))"
    kinds = {(str(i.lower), str(i.upper)) for i in drive.conditions}
    assert kinds == {("start", "start"), ("start", "end"), ("end", "end")}
    assert any(e.is_decrease() for e in drive.effects[EndTiming()])
    assert all(not e.value.is_true() for e in drive.effects[StartTiming()])  # at start (not (at ?v ?a))
    # ?duration in an effect of a fixed-duration action becomes that duration
    honk = up.action("honk")
    assert [str(e.value) for e in honk.effects[EndTiming()]] == ["2"]
    # timed initial literal -> UP timed effect
    assert [str(e) for effs in up.timed_effects.values() for e in effs] == ["open(depot) := false"]


def test_quantifiers_imply_conditional_and_scale_effects():
    up, _ = to_up(*_features())
    wash = up.action("wash")
    text = str(wash.preconditions[0])
    assert "implies" in text and "Forall" in text and " or " in text
    effs = [str(e) for e in wash.effects]
    assert "if at(t, depot) then visited(depot) := true" in effs
    assert any(e.startswith("forall place") for e in effs)
    assert "fuel(t) := (fuel(t) * 2)" in effs  # scale-up as an assignment


def test_derived_predicates_are_inlined_into_conditions():
    up, _ = to_up(*_features())
    assert "reachable" not in {f.name for f in up.fluents}
    start_cond = str(
        up.action("drive").conditions[
            next(i for i in up.action("drive").conditions if str(i.upper) == "start")
        ][0]
    )
    assert "Exists (place q_q) (at(v, q_q) and road(q_q, b))" in start_cond


def test_goal_and_metric():
    up, _ = to_up(*_features())
    assert [str(g) for g in up.goals] == ["(at(t1, b) and clean(t1))"]
    assert [str(qm) for qm in up.quality_metrics] == ["minimize total"]


def test_recursive_derived_predicates_are_unsupported():
    d = read_domain(DATA / "recursive_domain.pddl")
    p = read_problem(DATA / "recursive_problem.pddl", d)
    with pytest.raises(UnsupportedFeature, match="recursive derived predicates path"):
        to_up(d, p)


def test_either_types_become_a_disjunction_of_type_fluents():
    """UP has no union types: the flat form guards ``?x - (either a b)`` with
    ``is_a(x) or is_b(x)``; an object of a third type does not fit."""
    from unified_planning.plans import ActionInstance, SequentialPlan

    from plansys.planner.up_validate import validate_up_plan

    d = parse_domain("""(define (domain e) (:requirements :typing) (:types a b c)
      (:predicates (p ?x)) (:action act :parameters (?x - (either a b)) :precondition (p ?x) :effect (not (p ?x))))""")
    p = parse_problem(
        "(define (problem e1) (:domain e) (:objects x - a y - b z - c) (:init (p x) (p y) (p z)) (:goal (not (p x))))",
        domain=d,
    )
    up, _ = to_up(d, p)
    act = up.action("act")
    verdicts = [validate_up_plan(up, SequentialPlan([ActionInstance(act, [up.object(o)])]))[0] for o in "xz"]
    assert verdicts == [True, False]
    # y (a b) fits too: act(y) then act(x) reaches the goal
    plan = SequentialPlan([ActionInstance(act, [up.object("y")]), ActionInstance(act, [up.object("x")])])
    assert validate_up_plan(up, plan)[0]


def test_name_clashes_are_renamed_and_mapped_back():
    # a type and a predicate share a name: UP needs unique names, plans use ours
    d = parse_domain("""(define (domain clash) (:requirements :typing) (:types car)
      (:predicates (car ?c - car) (done ?c - car))
      (:action car :parameters (?c - car) :precondition (car ?c) :effect (done ?c)))""")
    p = parse_problem(
        "(define (problem c1) (:domain clash) (:objects done - car) (:init (car done)) (:goal (done done)))",
        domain=d,
    )
    up, names = to_up(d, p)
    from unified_planning.plans import ActionInstance, SequentialPlan

    act = up.actions[0]
    plan = from_up_plan(SequentialPlan([ActionInstance(act, [up.all_objects[0]])]), names)
    assert [(i.name, i.args) for i in plan.items] == [("car", ["done"])]
    up_names = {up.user_types[0].name, act.name} | {
        f.name for f in up.fluents if names.fluents[f.name] == "car"
    }
    assert len(up_names) == 3 and names.action(act.name) == "car"


def test_plans_round_trip_through_up_and_validate():
    from plansys.planner.plan import parse_plan_text
    from plansys.planner.up_validate import validate_up_plan

    d = parse_domain((Path(__file__).parent / "data" / "planner" / "simple_domain.pddl").read_text())
    p = parse_problem((DATA / "simple_problem.pddl").read_text(), domain=d)
    up, names = to_up(d, p)
    plan = parse_plan_text(
        "0.000: (move r2d2 bedroom living)  [5.000]\n5.001: (move r2d2 living kitchen)  [5.000]"
    )
    up_plan = to_up_plan(plan, up, names, temporal=True)
    assert validate_up_plan(up, up_plan) == (True, "")
    back = from_up_plan(up_plan, names)
    assert back.to_text() == plan.to_text()
    too_early = parse_plan_text(
        "0.000: (move r2d2 bedroom living)  [5.000]\n5.000: (move r2d2 living kitchen)  [5.000]"
    )
    ok, why = validate_up_plan(up, to_up_plan(too_early, up, names, temporal=True))
    assert not ok and "move" in why


def test_conditional_effect_evaluated_at_the_other_end_is_unsupported():
    from dataclasses import replace

    from plansys.pddl import model as m

    d = read_domain(DATA / "simple_domain.pddl")
    p = read_problem(DATA / "simple_problem.pddl", d)
    move = d.durative_actions["move"]
    r, r2 = m.Variable("?r"), m.Variable("?r2")
    late = m.ConditionalEffect(
        m.Atom("robot_at", (r, r2)), (m.AddEffect(m.Atom("robot_at", (r, r2))),), condition_time="start"
    )
    d.durative_actions["move"] = replace(move, effects_end=move.effects_end + (late,))
    with pytest.raises(UnsupportedFeature, match="evaluated at start"):
        to_up(d, p)
    same_end = replace(late, condition_time="end")
    d.durative_actions["move"] = replace(move, effects_end=move.effects_end + (same_end,))
    up, _ = to_up(d, p)
    assert any(e.is_conditional() for effs in up.action("move").effects.values() for e in effs)
