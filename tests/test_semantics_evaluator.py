"""The evaluator, effects and derived predicates, as specifications on hand-built models."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from plansys.errors import PDDLSemanticError
from plansys.pddl.model import (
    AddEffect,
    And,
    Atom,
    BinaryOp,
    Compare,
    ConditionalEffect,
    DeleteEffect,
    DerivedDecl,
    DurationRef,
    Equals,
    Exists,
    FluentExpr,
    Forall,
    ForallEffect,
    Imply,
    Not,
    Number,
    NumericEffect,
    ObjectRef,
    Or,
    Parameter,
    PredicateDecl,
    Variable,
)
from plansys.semantics import (
    Changes,
    ConflictingEffectsError,
    DerivedPredicates,
    EffectError,
    State,
    Universe,
    compile_condition,
    compile_effects,
)

V, O = Variable, ObjectRef
U = Universe(
    {"robot": "object", "room": "object", "bigroom": "room"},
    {"r2d2": "robot", "kitchen": "room", "hall": "room", "atrium": "bigroom"},
)


def at(r, l):
    return Atom("robot_at", (r, l))


def battery(r):
    return FluentExpr("battery", (r,))


def state(*facts):
    return State(set(facts), {}, U)


def test_atoms_are_closed_world_and_variables_bind_by_position():
    c = compile_condition(at(V("?r"), V("?l")), ("?r", "?l"), U)
    s = state(("robot_at", "r2d2", "kitchen"))
    assert c.holds(s, ("r2d2", "kitchen"))
    assert not c.holds(s, ("r2d2", "hall"))


def test_not_of_a_conjunction_is_the_disjunction_of_negations():
    """PlanSys2 evaluates (not (and a b)) as (and (not a) (not b)); we do not."""
    c = compile_condition(Not(And((Atom("a"), Atom("b")))), (), U)
    assert c.holds(state(("a",)), ())  # b false -> (not (and a b)) true
    assert not c.holds(state(("a",), ("b",)), ())
    assert c.explain(state(("a",), ("b",)), ()) == "(or (not (a)) (not (b)))"


def test_empty_and_is_true_and_empty_or_is_false():
    assert compile_condition(And(()), (), U).holds(state(), ())
    assert not compile_condition(Or(()), (), U).holds(state(), ())


def test_imply_and_object_equality():
    c = compile_condition(Imply(Atom("a"), Equals(V("?x"), O("kitchen"))), ("?x",), U)
    assert c.holds(state(), ("hall",))  # antecedent false
    assert c.holds(state(("a",)), ("kitchen",))
    assert not c.holds(state(("a",)), ("hall",))


def test_explain_names_the_first_unmet_literal_in_ground_pddl():
    f = And(
        (at(V("?r"), V("?l")), Not(Atom("door_open", (O("d1"),))), Compare(">", battery(V("?r")), Number(10)))
    )
    c = compile_condition(f, ("?r", "?l"), U)
    assert c.explain(state(), ("r2d2", "kitchen")) == "(robot_at r2d2 kitchen)"
    s = state(("robot_at", "r2d2", "kitchen"), ("door_open", "d1"))
    s.set_fluent(("battery", "r2d2"), 50)
    assert c.explain(s, ("r2d2", "kitchen")) == "(not (door_open d1))"
    s.remove_fact(("door_open", "d1"))
    s.set_fluent(("battery", "r2d2"), 5)
    assert c.explain(s, ("r2d2", "kitchen")) == "(> (battery r2d2) 10)"
    s.set_fluent(("battery", "r2d2"), 11)
    assert c.explain(s, ("r2d2", "kitchen")) is None


def test_arithmetic_over_fluents_and_duration():
    f = Compare("=", BinaryOp("*", FluentExpr("speed", (V("?r"),)), DurationRef()), FluentExpr("dist"))
    c = compile_condition(f, ("?r",), U)
    s = state()
    s.set_fluent(("speed", "r2d2"), 2)
    s.set_fluent(("dist",), 10)
    assert c.holds(s, ("r2d2",), duration=5)
    assert not c.holds(s, ("r2d2",), duration=4)
    assert not c.holds(s, ("r2d2",))  # ?duration unknown -> not satisfied


def test_an_undefined_fluent_makes_the_whole_condition_unsatisfied_like_up():
    """UP raises when a condition reads an undefined fluent; the condition does not hold,
    even under not and even when another disjunct is true."""
    cmp_ = Compare(">", battery(O("r2d2")), Number(10))
    s = state(("a",))
    for f in (cmp_, Not(cmp_), Or((Atom("a"), cmp_)), Or((cmp_, Atom("a")))):
        c = compile_condition(f, (), U)
        assert not c.holds(s, ())
        assert "(battery r2d2) is undefined" in c.explain(s, ())


def test_division_by_zero_makes_the_condition_unsatisfied():
    c = compile_condition(Compare("<", BinaryOp("/", Number(1), FluentExpr("z")), Number(5)), (), U)
    s = state()
    s.set_fluent(("z",), 0)
    assert not c.holds(s, ())
    assert "division by zero" in c.explain(s, ())


def test_quantifiers_iterate_objects_of_the_type_including_subtypes():
    room = Parameter("?x", ("room",))
    all_clean = compile_condition(Forall((room,), Atom("clean", (V("?x"),))), (), U)
    some_clean = compile_condition(Exists((room,), Atom("clean", (V("?x"),))), (), U)
    s = state(("clean", "kitchen"), ("clean", "hall"))
    assert some_clean.holds(s, ()) and not all_clean.holds(s, ())
    assert all_clean.explain(s, ()) == "(clean atrium)"  # the subtype's object counts
    s.add_fact(("clean", "atrium"))
    assert all_clean.holds(s, ())


def test_quantifiers_see_objects_added_to_the_state_universe_later():
    u = U.copy()
    c = compile_condition(Forall((Parameter("?r", ("robot",)),), Atom("ok", (V("?r"),))), (), u)
    s = State({("ok", "r2d2")}, {}, u)
    assert c.holds(s, ())
    u.add_object("c3po", "robot")
    assert not c.holds(s, ())


def test_unknown_variables_are_rejected_at_compile_time():
    with pytest.raises(PDDLSemanticError, match=r"\?nope"):
        compile_condition(Atom("p", (V("?nope"),)), ("?r",), U)


def test_literals_lists_atoms_with_polarity_and_fluents_read():
    f = And(
        (
            at(V("?r"), O("kitchen")),
            Not(And((Atom("a"), Atom("b")))),
            Compare(">", battery(V("?r")), Number(1)),
        )
    )
    c = compile_condition(f, ("?r",), U)
    assert c.literals(("r2d2",)) == [
        (("robot_at", "r2d2", "kitchen"), True),
        (("a",), False),
        (("b",), False),
    ]
    assert c.fluents_read(("r2d2",)) == [("battery", "r2d2")]


# ---------------------------------------------------------------------------- effects
def test_effects_are_computed_in_the_state_before_and_deletes_come_before_adds():
    prog = compile_effects(
        (
            DeleteEffect(at(V("?r"), V("?a"))),
            AddEffect(at(V("?r"), V("?b"))),
            DeleteEffect(Atom("x")),
            AddEffect(Atom("x")),
        ),
        ("?r", "?a", "?b"),
        U,
    )
    s = state(("robot_at", "r2d2", "kitchen"))
    ch = prog.changes(s, ("r2d2", "kitchen", "hall"))
    assert s.facts == {("robot_at", "r2d2", "kitchen")}  # changes() does not mutate
    ch.apply(s)
    assert s.facts == {("robot_at", "r2d2", "hall"), ("x",)}  # delete+add of one atom: add wins (UP)


def test_numeric_effects_read_the_old_values_and_increases_accumulate():
    prog = compile_effects(
        (
            NumericEffect("decrease", battery(V("?r")), Number(5)),
            NumericEffect("decrease", battery(V("?r")), Number(5)),
            NumericEffect("assign", FluentExpr("copy"), battery(V("?r"))),  # old value: 50
            NumericEffect("scale-up", FluentExpr("k"), Number(3)),
        ),
        ("?r",),
        U,
    )
    s = state()
    s.set_fluent(("battery", "r2d2"), 50)
    s.set_fluent(("k",), 2)
    prog.changes(s, ("r2d2",)).apply(s)
    assert s.fluents == {("battery", "r2d2"): 40.0, ("copy",): 50.0, ("k",): 6.0}


def test_conflicting_assignments_and_undefined_reads_are_errors():
    two = compile_effects(
        (
            NumericEffect("assign", FluentExpr("k"), Number(1)),
            NumericEffect("assign", FluentExpr("k"), Number(2)),
        ),
        (),
        U,
    )
    with pytest.raises(ConflictingEffectsError):
        two.changes(state(), ())
    inc = compile_effects((NumericEffect("increase", FluentExpr("k"), Number(1)),), (), U)
    with pytest.raises(EffectError, match="undefined"):
        inc.changes(state(), ())


def test_conditional_and_forall_effects():
    room = Parameter("?x", ("room",))
    prog = compile_effects(
        (
            ForallEffect(
                (room,),
                (
                    ConditionalEffect(
                        Atom("dirty", (V("?x"),)),
                        (DeleteEffect(Atom("dirty", (V("?x"),))), AddEffect(Atom("clean", (V("?x"),)))),
                    ),
                ),
            ),
        ),
        (),
        U,
    )
    s = state(("dirty", "kitchen"), ("dirty", "atrium"))
    prog.changes(s, ()).apply(s)
    assert s.facts == {("clean", "kitchen"), ("clean", "atrium")}
    assert prog.adds() == [("clean", "kitchen"), ("clean", "hall"), ("clean", "atrium")]  # possible adds
    assert prog.deletes() == [("dirty", "kitchen"), ("dirty", "hall"), ("dirty", "atrium")]


def test_changes_merge_detects_simultaneous_conflicts_and_adds_increments():
    base = state()
    base.set_fluent(("k",), 10)
    a = Changes(adds={("p",)}, fluents={("k",): 11.0}, increments={("k",): 1.0})
    b = Changes(fluents={("k",): 13.0}, increments={("k",): 3.0})
    assert a.merge(b, base).fluents == {("k",): 14.0}
    with pytest.raises(ConflictingEffectsError):
        a.merge(Changes(deletes={("p",)}), base)


# ---------------------------------------------------------------------------- derived
ROOMS = ("r0", "r1", "r2", "r3", "r4")
ROOM_A, ROOM_B, ROOM_C = (Parameter(n, ("room",)) for n in ("?a", "?b", "?c"))
REACH = DerivedDecl(
    PredicateDecl("reach", (ROOM_A, ROOM_B)),
    Or(
        (
            Atom("conn", (V("?a"), V("?b"))),
            Exists((ROOM_C,), And((Atom("conn", (V("?a"), V("?c"))), Atom("reach", (V("?c"), V("?b")))))),
        )
    ),
)


def test_recursive_derived_predicates_compute_the_transitive_closure():
    d = DerivedPredicates({"reach": (REACH,)}, U)
    s = state(("conn", "kitchen", "hall"), ("conn", "hall", "atrium"))
    assert d.facts(s) == {
        ("reach", "kitchen", "hall"),
        ("reach", "hall", "atrium"),
        ("reach", "kitchen", "atrium"),
    }
    c = compile_condition(Atom("reach", (V("?x"), O("atrium"))), ("?x",), U, derived=d)
    assert c.holds(s, ("kitchen",))
    s.remove_fact(("conn", "hall", "atrium"))  # the cache follows the state version
    assert not c.holds(s, ("kitchen",))
    assert c.explain(s, ("kitchen",)) == "(reach kitchen atrium)"


def test_derived_predicates_with_negation_are_stratified():
    isolated = DerivedDecl(
        PredicateDecl("isolated", (ROOM_A,)), Not(Exists((ROOM_B,), Atom("reach", (V("?a"), V("?b")))))
    )
    d = DerivedPredicates({"isolated": (isolated,), "reach": (REACH,)}, U)
    assert d.strata.index(("reach",)) < d.strata.index(("isolated",))
    s = state(("conn", "kitchen", "hall"))
    assert d.facts(s) >= {("isolated", "hall"), ("isolated", "atrium")}
    assert ("isolated", "kitchen") not in d.facts(s)


def test_derived_strata_are_computed_on_demand():
    isolated = DerivedDecl(
        PredicateDecl("isolated", (ROOM_A,)), Not(Exists((ROOM_B,), Atom("reach", (V("?a"), V("?b")))))
    )
    d = DerivedPredicates({"isolated": (isolated,), "reach": (REACH,)}, U)
    s = state(("conn", "kitchen", "hall"))
    only_reach = set(d.facts(s, "reach"))
    assert only_reach == {("reach", "kitchen", "hall")}  # isolated/1 not computed yet
    assert d.holds(s, ("isolated", "hall")) and ("isolated", "hall") in d.facts(s)


def test_negation_through_recursion_is_rejected():
    p = DerivedDecl(PredicateDecl("p", ()), Not(Atom("q")))
    q = DerivedDecl(PredicateDecl("q", ()), Not(Atom("p")))
    with pytest.raises(PDDLSemanticError, match="not stratified"):
        DerivedPredicates({"p": (p,), "q": (q,)}, U)


def test_a_derived_predicate_holds_if_any_rule_holds():
    r1 = DerivedDecl(PredicateDecl("busy", ()), Atom("talking"))
    r2 = DerivedDecl(PredicateDecl("busy", ()), Atom("moving"))
    d = DerivedPredicates({"busy": (r1, r2)}, U)
    assert d.holds(state(("moving",)), ("busy",))
    assert not d.holds(state(), ("busy",))


@settings(max_examples=100, deadline=None)
@given(st.sets(st.tuples(st.sampled_from(ROOMS), st.sampled_from(ROOMS)), max_size=12))
def test_recursive_reachability_equals_the_transitive_closure_of_random_graphs(edges):
    u = Universe({"room": "object"}, {r: "room" for r in ROOMS})
    d = DerivedPredicates({"reach": (REACH,)}, u)
    s = State({("conn", a, b) for a, b in edges}, {}, u)
    closure = set(edges)
    while True:
        more = {(a, c) for a, b in closure for b2, c in closure if b == b2} - closure
        if not more:
            break
        closure |= more
    assert d.facts(s) == {("reach", a, b) for a, b in closure}
