"""ProblemExpert (the knowledge base): checks, all-or-nothing updates, cascade, notifications."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from plansys.domain_expert import DomainExpert
from plansys.errors import KnowledgeBaseError, PlansysError
from plansys.pddl import parse_problem
from plansys.problem_expert import ProblemExpert
from plansys.semantics.effects import Changes
from tests.corpus import corpus_file

DOMAIN = """(define (domain house)
  (:requirements :strips :typing :fluents)
  (:types robot room person - object)
  (:constants dock - room leia - robot)
  (:predicates (robot_at ?r - robot ?l - room) (person_at ?p - person ?l - room) (clean ?l - room))
  (:functions (battery ?r - robot))
  (:action noop :parameters () :precondition (and) :effect (and)))"""


def fresh_kb() -> ProblemExpert:
    pe = ProblemExpert(DOMAIN_EXPERT)
    pe.add_instance("r2d2", "robot")
    pe.add_instance("kitchen", "room")
    pe.add_instance("hall", "room")
    pe.add_instance("jack", "person")
    return pe


DOMAIN_EXPERT = DomainExpert(DOMAIN)


@pytest.fixture()
def kb() -> ProblemExpert:
    return fresh_kb()


def test_facts_as_text_or_tuples(kb):
    assert kb.add_fact("(robot_at r2d2 kitchen)")
    assert not kb.add_fact(("robot_at", "r2d2", "kitchen"))  # already true
    assert kb.has_fact("(ROBOT_AT r2d2 Kitchen)")  # PDDL is case-insensitive
    assert kb.remove_fact(("robot_at", "r2d2", "kitchen"))
    assert kb.facts() == frozenset()


@pytest.mark.parametrize(
    "fact, why",
    [
        ("(robot_at r2d2)", "takes 2 argument"),
        ("(robot_at kitchen r2d2)", "has type room, expected robot"),
        ("(robot_at r2d2 mars)", "unknown object 'mars'"),
        ("(flying r2d2)", "unknown predicate 'flying'"),
        ("robot_at r2d2 kitchen", "cannot read fact"),
    ],
)
def test_bad_facts_are_rejected_and_change_nothing(kb, fact, why):
    before = kb.snapshot()
    with pytest.raises(KnowledgeBaseError, match=why):
        kb.add_fact(fact)
    assert kb.snapshot() == before


def test_constants_are_valid_arguments_and_not_repeated_in_objects(kb):
    kb.add_fact("(robot_at leia dock)")
    assert "dock" not in kb.instances() and "leia" not in kb.instances()
    problem = kb.to_problem()
    assert set(problem.objects) == {"r2d2", "kitchen", "hall", "jack"}
    text = kb.to_pddl()
    objects_section = text.split(":objects", 1)[1].split(":init", 1)[0]
    assert "dock" not in objects_section and "leia" not in objects_section
    back = parse_problem(text, domain=kb.de.domain)
    assert back.init_facts == problem.init_facts


def test_an_instance_redeclared_with_another_type_is_rejected(kb):
    assert not kb.add_instance("kitchen", "room")  # same type: no-op
    with pytest.raises(KnowledgeBaseError, match="already declared with type room"):
        kb.add_instance("kitchen", "robot")
    with pytest.raises(KnowledgeBaseError, match="domain constant 'dock'"):
        kb.add_instance("dock", "robot")
    with pytest.raises(KnowledgeBaseError, match="unknown type 'planet'"):
        kb.add_instance("mars", "planet")


def test_fluents_are_checked_and_can_be_undefined(kb):
    assert kb.set_fluent("(battery r2d2)", 40)
    assert kb.fluent_value(("battery", "r2d2")) == 40.0
    with pytest.raises(KnowledgeBaseError, match="unknown function"):
        kb.set_fluent("(charge r2d2)", 1)
    with pytest.raises(KnowledgeBaseError, match="must be a number"):
        kb.set_fluent("(battery r2d2)", "full")
    kb.set_fluent("(battery r2d2)", None)
    assert kb.fluents() == {}


def test_removing_an_instance_cascades_to_facts_fluents_and_goal_conjuncts(kb):
    kb.add_fact("(robot_at r2d2 kitchen)")
    kb.add_fact("(person_at jack kitchen)")
    kb.add_fact("(clean hall)")
    kb.set_fluent("(battery r2d2)", 3)
    kb.set_goal("(and (robot_at r2d2 hall) (clean kitchen) (person_at jack hall))")
    kb.remove_instance("kitchen")
    assert kb.facts() == {("clean", "hall")}
    assert kb.fluents() == {("battery", "r2d2"): 3.0}
    assert kb.to_problem().goal == kb.goal
    from plansys.semantics.grounding import formula_text

    assert formula_text(kb.goal) == "(and (robot_at r2d2 hall) (person_at jack hall))"
    kb.remove_instance("r2d2")
    assert kb.fluents() == {} and formula_text(kb.goal) == "(person_at jack hall)"
    with pytest.raises(KnowledgeBaseError, match="constant"):
        kb.remove_instance("dock")


def test_goal_from_text_is_checked_and_evaluated(kb):
    with pytest.raises(KnowledgeBaseError, match="bad goal"):
        kb.set_goal("(and (robot_at r2d2 mars))")
    kb.set_goal("(and (robot_at r2d2 hall) (not (clean kitchen)))")
    assert not kb.is_goal_satisfied()
    assert kb.explain_goal() == "(robot_at r2d2 hall)"
    kb.add_fact("(robot_at r2d2 hall)")
    assert kb.is_goal_satisfied()
    kb.clear_goal()
    assert kb.is_goal_satisfied()


def test_a_transaction_is_all_or_nothing_and_notifies_once(kb):
    records = []
    kb.subscribe(records.append)
    before = kb.snapshot()
    with pytest.raises(KnowledgeBaseError):
        with kb.transaction():
            kb.add_fact("(robot_at r2d2 kitchen)")
            kb.add_instance("bath", "room")
            kb.add_fact("(robot_at r2d2 mars)")  # rejected -> everything rolls back
    assert kb.snapshot() == before and records == []
    with kb.transaction():
        kb.add_fact("(robot_at r2d2 kitchen)")
        kb.add_fact("(clean hall)")
        kb.remove_fact("(clean hall)")  # net: no change for this one
        kb.set_fluent("(battery r2d2)", 7)
        assert records == []  # nothing before the commit
    assert len(records) == 1
    rec = records[0]
    assert rec.kind == "transaction"
    assert rec.added_facts == {("robot_at", "r2d2", "kitchen")} and rec.removed_facts == frozenset()
    assert rec.fluents_changed == {("battery", "r2d2"): 7.0}


def test_an_exception_in_user_code_rolls_back_a_transaction(kb):
    before = kb.snapshot()
    with pytest.raises(RuntimeError):
        with kb.transaction():
            kb.remove_instance("jack")
            raise RuntimeError("boom")
    assert kb.snapshot() == before and "jack" in kb.instances()


def test_subscribe_and_unsubscribe(kb):
    records = []
    unsubscribe = kb.subscribe(records.append)
    kb.add_fact("(clean hall)")
    kb.add_fact("(clean hall)")  # no change, no notification
    unsubscribe()
    kb.remove_fact("(clean hall)")
    assert [r.kind for r in records] == ["add_fact"]
    assert records[0].added_facts == {("clean", "hall")}


def test_snapshot_and_restore_keep_the_live_state_object(kb):
    live = kb.state
    kb.add_fact("(clean hall)")
    snap = kb.snapshot()
    kb.remove_instance("hall")
    kb.set_fluent("(battery r2d2)", 1)
    kb.restore(snap)
    assert kb.state is live and kb.has_fact("(clean hall)") and kb.fluents() == {}
    assert "hall" in kb.instances()


def test_apply_changes_is_one_checked_update_with_one_notification(kb):
    kb.add_fact("(robot_at r2d2 kitchen)")
    kb.set_fluent("(battery r2d2)", 5)
    records = []
    kb.subscribe(records.append)
    ga = kb.ground("noop")
    assert ga.name == "noop"
    rec = kb.apply_changes(
        Changes(
            adds={("robot_at", "r2d2", "hall")},
            deletes={("robot_at", "r2d2", "kitchen")},
            fluents={("battery", "r2d2"): 4.0},
        )
    )
    assert kb.facts() == {("robot_at", "r2d2", "hall")} and kb.fluent_value("(battery r2d2)") == 4.0
    assert records == [rec] and rec.removed_facts == {("robot_at", "r2d2", "kitchen")}
    before = kb.snapshot()
    with pytest.raises(KnowledgeBaseError):
        kb.apply_changes(Changes(adds={("clean", "hall"), ("clean", "mars")}))
    assert kb.snapshot() == before


def test_load_problem_replaces_the_content_and_checks_the_domain():
    de = DomainExpert(corpus_file("plansys2_problem_expert__test__pddl__domain_simple_constants.pddl"))
    pe = ProblemExpert(de)
    pe.load_problem(corpus_file("plansys2_problem_expert__test__pddl__problem_simple_constants_1.pddl"))
    assert pe.has_fact("(robot_at leia kitchen)")
    assert "leia" not in pe.instances()  # a constant
    assert not pe.is_goal_satisfied()
    other = "(define (problem x) (:domain charging) (:objects) (:init) (:goal (and)))"
    before = pe.snapshot()
    with pytest.raises(PlansysError, match="charging"):
        pe.load_problem(other)
    assert pe.snapshot() == before


NAMES = ("r2d2", "kitchen", "hall", "jack", "dock", "leia", "mars")
OPS = st.one_of(
    st.tuples(
        st.just("add_fact"),
        st.sampled_from(["robot_at", "person_at", "clean", "nope"]),
        st.lists(st.sampled_from(NAMES), min_size=1, max_size=3),
    ),
    st.tuples(
        st.just("remove_fact"),
        st.sampled_from(["robot_at", "clean"]),
        st.lists(st.sampled_from(NAMES), min_size=1, max_size=2),
    ),
    st.tuples(
        st.just("add_instance"),
        st.sampled_from(NAMES + ("bath",)),
        st.sampled_from(["room", "robot", "planet"]),
    ),
    st.tuples(st.just("remove_instance"), st.sampled_from(NAMES + ("bath",)), st.none()),
    st.tuples(st.just("set_fluent"), st.sampled_from(NAMES), st.sampled_from([1.0, None, "x"])),
)


def _run_op(kb, op):
    kind, a, b = op
    if kind in ("add_fact", "remove_fact"):
        getattr(kb, kind)((a, *b))
    elif kind == "add_instance":
        kb.add_instance(a, b)
    elif kind == "remove_instance":
        kb.remove_instance(a)
    else:
        kb.set_fluent(("battery", a), b)


@settings(max_examples=150, deadline=None)
@given(st.lists(OPS, max_size=8), st.booleans())
def test_every_update_is_all_or_nothing_and_notifications_describe_the_net_change(ops, fail_at_end):
    """Each call either succeeds or raises KnowledgeBaseError leaving the KB unchanged; a
    transaction that fails restores everything and sends nothing; one that commits sends
    one record whose added/removed facts are exactly the difference of the snapshots."""
    kb = fresh_kb()
    records = []
    unsubscribe = kb.subscribe(records.append)
    try:
        start = kb.snapshot()
        try:
            with kb.transaction():
                for op in ops:
                    before = kb.snapshot()
                    try:
                        _run_op(kb, op)
                    except KnowledgeBaseError:
                        assert kb.snapshot() == before
                if fail_at_end:
                    raise RuntimeError("abort")
        except RuntimeError:
            assert kb.snapshot() == start and records == []
            return
        end = kb.snapshot()
        if end.facts == start.facts and end.objects == start.objects and end.fluents == start.fluents:
            assert all(not r.added_facts and not r.removed_facts for r in records)
        else:
            assert len(records) == 1
            assert records[0].added_facts == end.facts - start.facts
            assert records[0].removed_facts == start.facts - end.facts
    finally:
        unsubscribe()


def test_goal_text_and_unset_fluent(kb):
    kb.set_goal("(and (clean hall) (not (clean kitchen)))")
    assert kb.goal_text() == "(and (clean hall) (not (clean kitchen)))"
    kb.set_fluent("(battery r2d2)", 2)
    assert kb.unset_fluent("(battery r2d2)") and kb.fluent_value("(battery r2d2)") is None


@pytest.mark.parametrize("text", ["", "   \n\t", "; only a comment\n"])
def test_loading_empty_problem_text_says_the_problem_is_empty_and_changes_nothing(kb, text):
    before = kb.snapshot()
    with pytest.raises(PlansysError) as err:
        kb.load_problem(text)
    assert "the problem is empty" in str(err.value)
    assert "cannot read PDDL file" not in str(err.value)
    assert kb.snapshot() == before


def test_an_empty_domain_text_is_text_not_the_current_folder():
    with pytest.raises(PlansysError, match="the domain is empty"):
        DomainExpert("")
