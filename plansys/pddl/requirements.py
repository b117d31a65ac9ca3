"""The requirement flags plansys knows, for ``(:requirements ...)`` in domains and problems.

Why a module of its own: the list is data shared by whoever checks or offers
requirement names (the reader rejects unknown ones with a "did you mean" hint), and it
changes with PDDL versions, not with the grammar.
"""

from __future__ import annotations

__all__ = ["REQUIREMENTS"]

#: Every requirement flag of PDDL 1.2, 2.1, 2.2, 3.0 and 3.1.
REQUIREMENTS = frozenset(
    """
    :strips :typing :negative-preconditions :disjunctive-preconditions :equality
    :existential-preconditions :universal-preconditions :quantified-preconditions
    :conditional-effects :adl :fluents :numeric-fluents :object-fluents
    :durative-actions :duration-inequalities :continuous-effects
    :derived-predicates :timed-initial-literals :preferences :constraints
    :action-costs :domain-axioms :subgoals-through-axioms :safety-constraints
    :expression-evaluation :open-world :true-negation :ucpop :time
    :timed-effects :non-deterministic
    """.split()
)
