"""Every part of a problem is in the canonical order in the text plansys hands to Kairos, not
only the objects, facts, fluents and the goal's top-level atoms: timed initial literals (a
knowledge base takes them from the problem it loads, in that file's order) and the goal's
inner conjunctions and disjunctions too, so no order a user or a file chose reaches the
engine's tie order."""

from __future__ import annotations

import random

from plansys.domain_expert import DomainExpert
from plansys.pddl import model as m
from plansys.pddl import parse_domain, parse_problem
from plansys.planner.canonical import canonical_texts
from plansys.planner.up_convert import to_up
from plansys.problem_expert import ProblemExpert

DOMAIN = """(define (domain deliver)
  (:requirements :strips :typing :durative-actions :negative-preconditions :disjunctive-preconditions
                 :timed-initial-literals)
  (:types place vehicle pkg)
  (:predicates (at ?v - vehicle ?p - place) (pat ?k - pkg ?p - place) (in ?k - pkg ?v - vehicle)
               (road ?a ?b - place) (open ?p - place) (busy ?v - vehicle))
  (:durative-action drive :parameters (?v - vehicle ?a ?b - place) :duration (= ?duration 3)
    :condition (and (at start (at ?v ?a)) (at start (road ?a ?b)))
    :effect (and (at start (not (at ?v ?a))) (at end (at ?v ?b))))
  (:durative-action pick :parameters (?v - vehicle ?k - pkg ?p - place) :duration (= ?duration 1)
    :condition (and (over all (at ?v ?p)) (at start (pat ?k ?p)) (at start (open ?p)))
    :effect (and (at start (not (pat ?k ?p))) (at end (in ?k ?v))))
  (:durative-action drop :parameters (?v - vehicle ?k - pkg ?p - place) :duration (= ?duration 1)
    :condition (and (over all (at ?v ?p)) (at start (in ?k ?v)))
    :effect (and (at start (not (in ?k ?v))) (at end (pat ?k ?p)))))"""

TILS = ["(at 2 (open c))", "(at 1 (open d))", "(at 1 (open b))", "(at 30 (not (open b)))"]
GOALS = [
    "(pat k1 a)",
    "(or (pat k2 a) (pat k2 b) (pat k2 d))",
    "(or (and (pat k3 a) (pat k1 a)) (pat k3 d))",
    "(not (busy t1))",
]


def _loaded(seed: int) -> ProblemExpert:
    """The same knowledge base loaded from a problem text with its timed literals, the goal's
    conjuncts and the disjuncts inside them listed in a random order."""
    rng = random.Random(seed)
    tils = list(TILS)
    rng.shuffle(tils)
    goals = []
    for g in GOALS:
        f = parse_problem(
            f"(define (problem q) (:domain deliver) (:objects a b c d - place t1 - vehicle k1 k2 k3 - pkg)"
            f" (:init) (:goal {g}))",
            domain=parse_domain(DOMAIN),
        ).goal
        goals.append(_shuffled(f, rng))
    rng.shuffle(goals)
    pe = ProblemExpert(DomainExpert(parse_domain(DOMAIN)))
    pe.load_problem(
        "(define (problem p) (:domain deliver) (:objects a b c d - place t1 - vehicle k1 k2 k3 - pkg)"
        f" (:init (at t1 a) (road a b) (road b a) (road b c) (road c d) (road d a) (open a) (pat k1 c)"
        f" (pat k2 c) (pat k3 b) {' '.join(tils)}) (:goal (and)))"
    )
    pe.set_goal(m.And(tuple(goals)))
    return pe


def _shuffled(f, rng: random.Random):
    if isinstance(f, (m.And, m.Or)):
        args = [_shuffled(a, rng) for a in f.args]
        rng.shuffle(args)
        return type(f)(tuple(args))
    return f


def test_timed_literals_and_the_goals_inner_connectives_are_listed_in_one_order():
    d = parse_domain(DOMAIN)
    texts = {canonical_texts(d, _loaded(seed).to_problem())[1] for seed in range(8)}
    assert len(texts) == 1
    (text,) = texts
    assert text.index("(at 1 (open b))") < text.index("(at 1 (open d))") < text.index("(at 2 (open c))")


def test_the_up_problem_has_one_goal_for_every_order_of_its_connectives():
    d = parse_domain(DOMAIN)
    goals = {str(to_up(d, _loaded(seed).to_problem())[0].goals) for seed in range(8)}
    assert len(goals) == 1


# trucks and a drone carry packages on numeric loads; one goal is a disjunction
FLEET_DOMAIN = """(define (domain fleet)
  (:requirements :strips :typing :durative-actions :negative-preconditions :fluents
                 :disjunctive-preconditions)
  (:types place vehicle - object truck drone - vehicle pkg)
  (:constants depot - place)
  (:predicates (at ?v - vehicle ?p - place) (pat ?k - pkg ?p - place) (in ?k - pkg ?v - vehicle)
               (road ?a ?b - place) (busy ?v - vehicle))
  (:functions (load ?v - vehicle) (cap ?v - vehicle))
  (:durative-action drive :parameters (?v - vehicle ?a ?b - place) :duration (= ?duration 3)
    :condition (and (at start (at ?v ?a)) (at start (road ?a ?b)) (at start (not (busy ?v))))
    :effect (and (at start (not (at ?v ?a))) (at end (at ?v ?b))))
  (:durative-action pick :parameters (?v - vehicle ?k - pkg ?p - place) :duration (= ?duration 1)
    :condition (and (over all (at ?v ?p)) (at start (pat ?k ?p)) (at start (< (load ?v) (cap ?v))))
    :effect (and (at start (not (pat ?k ?p))) (at end (in ?k ?v)) (at start (increase (load ?v) 1))))
  (:durative-action drop :parameters (?v - vehicle ?k - pkg ?p - place) :duration (= ?duration 1)
    :condition (and (over all (at ?v ?p)) (at start (in ?k ?v)))
    :effect (and (at start (not (in ?k ?v))) (at end (pat ?k ?p)) (at end (decrease (load ?v) 1)))))"""

FLEET = """(define (problem fleet) (:domain fleet)
  (:objects a b c d - place t1 t2 - truck q1 - drone k1 k2 k3 k4 - pkg)
  (:init (at t1 depot) (at t2 depot) (at q1 a) (road depot a) (road a depot) (road a b) (road b a)
    (road b c) (road c b) (road c d) (road d c) (road depot d) (road d depot)
    (pat k1 a) (pat k2 b) (pat k3 c) (pat k4 d)
    (= (load t1) 0) (= (load t2) 0) (= (load q1) 0) (= (cap t1) 2) (= (cap t2) 2) (= (cap q1) 1))
  (:goal (and (pat k1 depot) (pat k2 depot) (or (pat k3 depot) (pat k3 a)) (pat k4 depot)
              (not (busy t1)))))"""


def test_kairos_plans_the_same_whichever_order_a_disjunctive_goal_was_written_in():
    # Kairos's first plan on this problem followed the order of the disjuncts it was given
    from plansys.planner import Planner

    d = parse_domain(FLEET_DOMAIN)
    p = parse_problem(FLEET, domain=d)
    with Planner(planner="kairos", timeout=20.0) as planner:
        plans = set()
        for seed in range(4):
            rng = random.Random(seed)
            goals = [_shuffled(g, rng) for g in p.goal.args]
            rng.shuffle(goals)
            pe = ProblemExpert(DomainExpert(d))
            pe.load_problem(p)
            pe.set_goal(m.And(tuple(goals)))
            res = planner.solve(d, pe.to_problem())
            assert res.solved, res.message
            plans.add(res.plan.to_text())
    assert len(plans) == 1
