"""The UP engines get one problem whatever order the knowledge base was filled in: objects,
facts, fluents and the goal's conjuncts reach unified-planning in the canonical order
(:func:`plansys.planner.canonical.canonical_order`), as Kairos's text does.

(aries and tamer themselves can answer the same problem with different plans from one run to
the next; what plansys controls is that their input does not follow the insertion order.)"""

from __future__ import annotations

import pytest

from plansys.pddl import parse_domain, parse_problem
from plansys.planner.up_convert import to_up
from plansys.problem_expert import ProblemExpert
from tests.insertion_orders import filled_in_random_order

DOMAIN = """(define (domain patrol)
  (:requirements :strips :typing :durative-actions)
  (:types robot waypoint)
  (:predicates (robot_at ?r - robot ?wp - waypoint) (connected ?a ?b - waypoint) (patrolled ?wp - waypoint))
  (:durative-action move
    :parameters (?r - robot ?wp1 ?wp2 - waypoint)
    :duration (= ?duration 5)
    :condition (and (at start (connected ?wp1 ?wp2)) (at start (robot_at ?r ?wp1)))
    :effect (and (at start (not (robot_at ?r ?wp1))) (at end (robot_at ?r ?wp2))))
  (:durative-action patrol
    :parameters (?r - robot ?wp - waypoint)
    :duration (= ?duration 5)
    :condition (at start (robot_at ?r ?wp))
    :effect (at end (patrolled ?wp))))"""

# two robots, a ring of six waypoints: many plans of the same length, so ties decide
PROBLEM = """(define (problem ring) (:domain patrol)
  (:objects r1 r2 - robot wp1 wp2 wp3 wp4 wp5 wp6 - waypoint)
  (:init (robot_at r1 wp1) (robot_at r2 wp4)
    (connected wp1 wp2) (connected wp2 wp1) (connected wp2 wp3) (connected wp3 wp2)
    (connected wp3 wp4) (connected wp4 wp3) (connected wp4 wp5) (connected wp5 wp4)
    (connected wp5 wp6) (connected wp6 wp5) (connected wp6 wp1) (connected wp1 wp6))
  (:goal (and (patrolled wp2) (patrolled wp3) (patrolled wp5) (patrolled wp6))))"""


def _filled(domain, problem, seed: int) -> ProblemExpert:
    return filled_in_random_order(domain, problem, seed, shuffle_goal=True)


@pytest.fixture(scope="module")
def models():
    d = parse_domain(DOMAIN)
    return d, parse_problem(PROBLEM, domain=d)


def test_the_up_problem_is_the_same_for_every_insertion_order(models):
    d, p = models
    texts = set()
    for seed in range(6):
        up, _ = to_up(d, _filled(d, p, seed).to_problem())
        texts.add(str(up))
    assert len(texts) == 1
