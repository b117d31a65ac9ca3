"""The model's one visitor: walks, substitution (with quantifier shadowing) and the printer."""

from __future__ import annotations

from plansys.pddl import parse_domain
from plansys.pddl.model import (
    And,
    Atom,
    Compare,
    Exists,
    FluentExpr,
    Not,
    Number,
    ObjectRef,
    Parameter,
    Variable,
)
from plansys.pddl.visit import (
    FormulaMap,
    atoms,
    expr_nodes,
    free_variables,
    mentions,
    signed_atoms,
    substitute,
    terms,
    walk,
    walk_scoped,
)
from plansys.pddl.writer import write_formula

DOMAIN = parse_domain(
    """(define (domain d) (:requirements :adl :fluents)
  (:types robot room)
  (:constants dock - room)
  (:predicates (at ?r - robot ?l - room) (free ?r - robot))
  (:functions (battery ?r - robot))
  (:action a :parameters (?r - robot ?l - room)
    :precondition (and (at ?r ?l) (imply (free ?r) (not (at ?r dock)))
                       (exists (?l - room) (at ?r ?l)) (> (battery ?r) 2))
    :effect (free ?r)))"""
)
PRE = DOMAIN.actions["a"].precondition


def test_walk_visits_every_sub_formula_in_pre_order():
    kinds = [type(g).__name__ for g in walk(PRE)]
    assert kinds == ["And", "Atom", "Imply", "Atom", "Not", "Atom", "Exists", "Atom", "Compare"]


def test_walk_scoped_binds_a_quantifiers_variables_in_its_body_only():
    scopes = {type(g).__name__ + str(i): b for i, (g, b) in enumerate(walk_scoped(PRE))}
    assert scopes["Exists6"] == frozenset()
    assert scopes["Atom7"] == frozenset({"?l"})


def test_terms_atoms_and_polarity():
    assert ObjectRef("dock") in set(terms(PRE))
    assert Variable("?r") in set(terms(PRE))  # also the function argument in the comparison
    assert [a.predicate for a in atoms(PRE)] == ["at", "free", "at", "at"]
    # the antecedent of imply and the argument of not are negative
    assert [pos for _, pos in signed_atoms(PRE)] == [True, False, False, True]
    assert mentions(PRE, "dock") and not mentions(PRE, "kitchen")


def test_substitute_grounds_free_variables_and_respects_shadowing():
    ground = substitute(PRE, {"?r": "r2", "?l": "hall"})
    assert write_formula(ground) == (
        "(and (at r2 hall) (imply (free r2) (not (at r2 dock)))"
        " (exists (?l - room) (at r2 ?l)) (> (battery r2) 2))"
    )
    # a term (not only an object name) may replace a variable
    renamed = substitute(Atom("at", (Variable("?r"), Variable("?l"))), {"?r": Variable("?x")})
    assert renamed == Atom("at", (Variable("?x"), Variable("?l")))


def test_the_printer_grounds_with_a_binding_without_touching_bound_variables():
    f = Exists((Parameter("?l", ("room",)),), And((Atom("at", (Variable("?r"), Variable("?l"))),)))
    assert write_formula(f, binding={"?r": "r2", "?l": "kitchen"}) == "(exists (?l - room) (and (at r2 ?l)))"


def test_a_formula_map_rebuilds_with_changed_leaves():
    class Rename(FormulaMap):
        def atom(self, f):
            return Atom(f.predicate.upper(), f.args)

    out = Rename()(Not(Atom("free", (ObjectRef("r"),))))
    assert out == Not(Atom("FREE", (ObjectRef("r"),)))


def test_expr_nodes_walks_numeric_expressions():
    cmp = PRE.args[-1]
    assert isinstance(cmp, Compare)
    assert [type(e) for e in expr_nodes(cmp.left)] == [FluentExpr]
    assert list(expr_nodes(Number(1))) == [Number(1)]


def test_walk_is_iterative_for_deep_formulas():
    f = Atom("free", ())
    for _ in range(5000):
        f = Not(f)
    assert sum(1 for _ in walk(f)) == 5001


def test_free_variables_are_those_no_quantifier_binds():
    battery = Compare(">", FluentExpr("battery", (Variable("?b"),)), Number(5))
    body = And((Atom("at", (Variable("?r"), Variable("?l"))), Not(battery), Atom("at", (ObjectRef("dock"),))))
    f = Exists((Parameter("?l", ("room",)),), body)
    assert free_variables(f) == {"?r", "?b"}
    assert free_variables(f, frozenset({"?r"})) == {"?b"}
    assert free_variables(body) == {"?r", "?l", "?b"}
