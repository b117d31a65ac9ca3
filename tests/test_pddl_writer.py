"""Specification of the PDDL writer: parse(write(x)) == x, user spelling, no repeated constants."""

from __future__ import annotations

from dataclasses import replace

from plansys.errors import PDDLSyntaxError
from plansys.pddl import parse_domain, parse_problem, write_domain, write_problem
from plansys.pddl.model import And, Atom, ConditionalEffect, FluentExpr, Not, Number, NumericEffect, ObjectRef
from plansys.pddl.writer import format_number, write_formula

RICH_DOMAIN = """
(define (domain Rich)
  (:requirements :strips :typing :adl :fluents :durative-actions :derived-predicates)
  (:types Vehicle - object car truck - Vehicle sports_car - car Place)
  (:constants Depot - Place)
  (:predicates (At_Place ?v - (either car truck) ?p - Place) (road ?a ?b - Place) (reachable ?a ?b - Place) (busy ?v - Vehicle))
  (:functions (fuel ?v - Vehicle) (dist ?a ?b - Place) - number (total-cost))
  (:derived (reachable ?a ?b - Place) (or (road ?a ?b) (exists (?c - Place) (and (road ?a ?c) (reachable ?c ?b)))))
  (:action refuel :parameters (?v - Vehicle)
    :precondition (and (< (fuel ?v) 10) (not (busy ?v)) (imply (busy ?v) (= ?v ?v)) (forall (?p - Place) (not (At_Place ?v ?p))))
    :effect (and (assign (fuel ?v) (* 2 (- 5 (/ 1 3)))) (increase (total-cost) 0.001) (scale-up (fuel ?v) 1.5)
                 (when (busy ?v) (not (busy ?v)))
                 (forall (?p - Place) (when (road ?p Depot) (road Depot ?p)))))
  (:durative-action Drive
    :parameters (?v - car ?a ?b - Place)
    :duration (and (>= ?duration (dist ?a ?b)) (<= ?duration (* 2 (dist ?a ?b))))
    :condition (and (at start (At_Place ?v ?a)) (at start (>= (fuel ?v) (- (dist ?a ?b)))) (over all (road ?a ?b)) (at end (not (busy ?v))))
    :effect (and (at start (not (At_Place ?v ?a))) (at start (busy ?v))
                 (at end (At_Place ?v ?b)) (at end (decrease (fuel ?v) (* ?duration 0.5)))
                 (when (at start (road ?b ?a)) (at end (road ?a ?b)))
                 (forall (?p - Place) (at end (when (road ?b ?p) (reachable ?a ?p))))))
  (:durative-action wait :parameters () :duration (= ?duration 1) :condition (and) :effect (and))
)
"""

RICH_PROBLEM = """
(define (problem Trip)
  (:domain Rich)
  (:requirements :timed-initial-literals)
  (:objects Herbie - sports_car Lorry - truck Home Work - Place Depot - Place)
  (:init (At_Place Herbie Home) (road Home Work) (road Work Depot)
         (= (fuel Herbie) 7.25) (= (dist Home Work) 3) (= (total-cost) 0)
         (at 4.5 (busy Lorry)) (at 9 (not (busy Lorry))) (at 12 (= (fuel Lorry) 1)))
  (:goal (and (At_Place Herbie Work) (not (busy Herbie)) (exists (?p - Place) (road ?p Depot))))
  (:metric minimize (+ (total-time) (total-cost)))
)
"""


def test_rich_domain_round_trips_to_an_equal_model():
    d = parse_domain(RICH_DOMAIN)
    text = write_domain(d)
    again = parse_domain(text)
    assert again == d
    assert write_domain(again) == text  # writing is deterministic and a fixed point


def test_rich_problem_round_trips_to_an_equal_model():
    d = parse_domain(RICH_DOMAIN)
    p = parse_problem(RICH_PROBLEM, None, d)
    text = write_problem(p, d)
    assert parse_problem(text, None, d) == p
    assert parse_problem(write_problem(p), None, d) == p  # also without the domain


def test_writer_uses_the_users_spelling():
    d = parse_domain(RICH_DOMAIN)
    text = write_domain(d)
    assert "(define (domain Rich)" in text and "(:durative-action Drive" in text
    assert "(At_Place ?v - (either car truck) ?p - Place)" in text and "sports_car - car" in text
    p = parse_problem(RICH_PROBLEM, None, d)
    ptext = write_problem(p, d)
    assert "(At_Place Herbie Home)" in ptext and "Herbie - sports_car" in ptext


def test_domain_constants_are_not_repeated_in_objects():
    d = parse_domain(RICH_DOMAIN)
    p = parse_problem(RICH_PROBLEM, None, d)
    assert "depot" not in p.objects
    objects_section = write_problem(p, d).split("(:objects")[1].split(")")[0]
    assert "Depot" not in objects_section and "Home" in objects_section


def test_model_built_in_code_round_trips():
    d = parse_domain(
        "(define (domain d) (:types r) (:constants k - r) (:predicates (p ?x - r)) (:functions (f ?x - r)))"
    )
    act = parse_domain(
        "(define (domain d) (:types r) (:constants k - r) (:predicates (p ?x - r)) (:functions (f ?x - r))"
        " (:action a :parameters (?x - r) :precondition (p ?x) :effect (p k)))"
    ).actions["a"]
    act = replace(
        act,
        effects=(
            ConditionalEffect(
                And((Atom("p", (ObjectRef("k"),)),)),
                (NumericEffect("assign", FluentExpr("f", (ObjectRef("k"),)), Number(-0.125)),),
            ),
        ),
    )
    d.actions["a"] = act
    assert parse_domain(write_domain(d)) == d


def test_numbers_are_plain_decimals_that_read_back_exactly():
    for v in (5.0, -3.0, 0.5, 1e-7, 0.1 + 0.2, 123456.789, 1e20):
        text = format_number(v)
        assert "e" not in text.lower() and float(text) == v


def test_write_formula_for_messages():
    d = parse_domain(RICH_DOMAIN)
    pre = d.actions["refuel"].precondition
    assert write_formula(pre.args[1], d.spelling) == "(not (busy ?v))"


def test_writing_an_absurdly_deep_model_is_a_clean_error():
    import pytest

    d = parse_domain(
        "(define (domain d) (:predicates (p)) (:action a :parameters () :precondition (p) :effect (p)))"
    )
    deep = Atom("p")
    for _ in range(5000):
        deep = Not(deep)
    d.actions["a"] = replace(d.actions["a"], precondition=deep)
    with pytest.raises(PDDLSyntaxError) as info:
        write_domain(d)
    assert "nesting too deep" in info.value.message
