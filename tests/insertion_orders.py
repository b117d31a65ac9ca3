"""Knowledge bases filled in a random order, for the tests that check plans do not follow it."""

from __future__ import annotations

import random

from plansys.domain_expert import DomainExpert
from plansys.pddl import model as m
from plansys.problem_expert import ProblemExpert


def filled_in_random_order(
    domain: m.Domain, problem: m.Problem, seed: int, *, shuffle_goal: bool = False
) -> ProblemExpert:
    """A knowledge base holding ``problem``: its objects, facts and fluents added in the
    ``seed``-th random order, and with ``shuffle_goal`` the goal's conjuncts too (a goal
    that is one ``and``)."""
    rng = random.Random(seed)
    pe = ProblemExpert(DomainExpert(domain))
    objects = list(problem.objects.values())
    rng.shuffle(objects)
    for o in objects:
        pe.add_instance(o.name, o.type)
    facts = sorted(g.key() for g in problem.init_facts)
    rng.shuffle(facts)
    for key in facts:
        pe.add_fact(key)
    fluents = sorted(problem.init_fluents.items())
    rng.shuffle(fluents)
    for key, value in fluents:
        pe.set_fluent(key, value)
    goal = problem.goal
    if shuffle_goal and isinstance(goal, m.And):
        goals = list(goal.args)
        rng.shuffle(goals)
        goal = m.And(tuple(goals))
    pe.set_goal(goal)
    return pe
