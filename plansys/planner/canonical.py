"""One text per problem, whatever order its knowledge base was filled in.

Kairos breaks ties in the order of its input text: the same problem with its facts listed in
another order can get another first plan (PlanSys2's ``executor_client_ordered_sub_goals``,
charging domain: makespan 20 with the robot's position listed first, 30 with the facts
sorted by name). A knowledge base lists facts in the order they were added, so its plans
depended on that order. :func:`canonical_order` is the order plansys hands to engines
instead: objects by type (as the domain declares its types) and name, facts that actions
change before static ones (each group by predicate, in declaration order, then by
argument), fluents the same way, timed initial literals by time and text, the goal's
conjuncts by predicate and argument (and the conjunctions and disjunctions inside it, by
:func:`canonical_goal`); names compare in natural order (``wp2`` before ``wp10``).
"""

from __future__ import annotations

import re

from plansys.pddl import model as m
from plansys.pddl import writer
from plansys.pddl.writer import ProblemOrder
from plansys.planner.passes.statics import statics

_DIGITS = re.compile(r"(\d+)")


def natural(name: str) -> tuple:
    """A sort key that orders the numbers inside names by value (``wp2`` < ``wp10``)."""
    return tuple(int(part) if part.isdigit() else part for part in _DIGITS.split(name))


class _Keys(dict):
    """``natural`` of each name, computed once (names repeat across many facts)."""

    def __missing__(self, name: str) -> tuple:
        got = self[name] = natural(name)
        return got


def canonical_order(domain: m.Domain) -> ProblemOrder:
    """The :class:`~plansys.pddl.writer.ProblemOrder` of problems of ``domain``."""
    st = statics(domain)
    preds = list(domain.predicates)
    pred_rank = {p: (p not in st.changed_predicates, k) for k, p in enumerate(preds)}
    funcs = list(domain.functions)
    func_rank = {f: (f not in st.changed_functions, k) for k, f in enumerate(funcs)}
    type_rank = {t: k for k, t in enumerate(domain.types)}
    far = (True, len(preds) + len(funcs))
    keys = _Keys()

    def _args_key(args) -> tuple:
        return tuple([keys[a] for a in args])

    def obj(o: m.ObjectDecl) -> tuple:
        return (type_rank.get(o.type, len(type_rank)), keys[o.name])

    def fact(g: m.GroundAtom) -> tuple:
        return (pred_rank.get(g.predicate, far), g.predicate, _args_key(g.args))

    def fluent(key: tuple[str, ...]) -> tuple:
        return (func_rank.get(key[0], far), key[0], _args_key(key[1:]))

    def goal(f: m.Formula) -> tuple:
        atom = f.arg if isinstance(f, m.Not) else f
        if isinstance(atom, m.Atom):
            terms = tuple(getattr(t, "name", "") for t in atom.args)
            return (
                0,
                pred_rank.get(atom.predicate, far),
                atom.predicate,
                _args_key(terms),
                isinstance(f, m.Not),
            )
        return (1, writer.write_formula(f))  # other conjuncts after the atoms, by their text

    def timed(til: m.TimedLiteral) -> tuple:
        return (til.time, writer.write_effect(til.effect))

    return ProblemOrder(objects=obj, facts=fact, fluents=fluent, goal=goal, timed_literals=timed)


def canonical_goal(order: ProblemOrder, goal: m.Formula) -> m.Formula:
    """``goal`` with the arguments of every conjunction and disjunction in it, at any depth,
    sorted by ``order.goal`` (innermost first, so equal subformulas get equal texts): the
    same formula whatever order its parts were written in."""
    if isinstance(goal, (m.And, m.Or)):
        return type(goal)(tuple(sorted((canonical_goal(order, a) for a in goal.args), key=order.goal)))
    if isinstance(goal, m.Not):
        return m.Not(canonical_goal(order, goal.arg))
    if isinstance(goal, m.Imply):
        return m.Imply(canonical_goal(order, goal.antecedent), canonical_goal(order, goal.consequent))
    if isinstance(goal, (m.Exists, m.Forall)):
        return type(goal)(goal.params, canonical_goal(order, goal.body))
    return goal


_MEMO: list[tuple] = []  # (ModelSnapshot(domain), ModelSnapshot(problem), texts), most recent first
_MEMO_MAX = 4


def canonical_texts(domain: m.Domain, problem: m.Problem) -> tuple[str, str]:
    """The (domain, problem) PDDL texts plansys hands to an engine for ``problem``: the same
    for every insertion order of the same knowledge base. Remembered for the last few
    unchanged models (a warm caller planning the same model again does not write it again)."""
    from plansys.pddl.snapshot import ModelSnapshot

    for dsnap, psnap, texts in _MEMO:
        if psnap.matches(problem) and dsnap.matches(domain):
            return texts
    from dataclasses import replace

    snaps = ModelSnapshot(domain), ModelSnapshot(problem)
    order = canonical_order(domain)
    ordered = replace(problem, goal=canonical_goal(order, problem.goal))
    texts = writer.write_domain(domain), writer.write_problem(ordered, domain, order)
    _MEMO.insert(0, (*snaps, texts))
    del _MEMO[_MEMO_MAX:]
    return texts
