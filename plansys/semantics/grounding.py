"""Formula helpers shared by the evaluator, the effect compiler and the experts.

* :func:`nnf` pushes ``not`` down to literals (``(not (and a b))`` becomes
  ``(or (not a) (not b))``, quantifiers flip, ``imply`` is expanded). Evaluating the NNF
  is classically equivalent to the original, and it is what lets ``explain`` name a
  single unmet *literal* (PlanSys2 gets negated conjunctions wrong; we do not).
* :func:`formula_text` / :func:`expr_text` print model formulas as ground PDDL (bound
  variables substituted) with the writer's printer, so explanations and
  ``GroundCondition.text`` are ground PDDL.
* :func:`substitute` (grounding) and :func:`mentions` (cascade removal) are the model
  visitor's (:mod:`plansys.pddl.visit`), re-exported.

Standard library only.
"""

from __future__ import annotations

from collections.abc import Mapping

from plansys.pddl.model import And, Atom, Compare, Equals, Exists, Forall, Formula, Imply, Not, NumExpr, Or
from plansys.pddl.visit import mentions, substitute, substitute_expr
from plansys.pddl.writer import write_expr, write_formula

__all__ = ["nnf", "formula_text", "expr_text", "substitute", "substitute_expr", "mentions", "conjuncts"]

Binding = Mapping[str, str]  # "?r" -> "r2d2"


def nnf(f: Formula, negate: bool = False) -> Formula:
    """Negation normal form; ``negate`` asks for the NNF of ``(not f)``."""
    if isinstance(f, Not):
        return nnf(f.arg, not negate)
    if isinstance(f, And):
        args = tuple(nnf(a, negate) for a in f.args)
        return Or(args) if negate else And(args)
    if isinstance(f, Or):
        args = tuple(nnf(a, negate) for a in f.args)
        return And(args) if negate else Or(args)
    if isinstance(f, Imply):
        # a -> b  ==  (or (not a) b);  not (a -> b) == (and a (not b))
        if negate:
            return And((nnf(f.antecedent), nnf(f.consequent, True)))
        return Or((nnf(f.antecedent, True), nnf(f.consequent)))
    if isinstance(f, Exists):
        body = nnf(f.body, negate)
        return Forall(f.params, body) if negate else Exists(f.params, body)
    if isinstance(f, Forall):
        body = nnf(f.body, negate)
        return Exists(f.params, body) if negate else Forall(f.params, body)
    if isinstance(f, (Atom, Equals, Compare)):
        return Not(f) if negate else f
    raise TypeError(f"not a formula: {f!r}")


def formula_text(f: Formula, binding: Binding | None = None, duration: float | None = None) -> str:
    """PDDL text of ``f`` with the variables in ``binding`` replaced by objects (the
    writer's printer: one PDDL printer everywhere)."""
    return write_formula(f, None, binding, duration)


def expr_text(e: NumExpr, binding: Binding | None = None, duration: float | None = None) -> str:
    """PDDL text of a numeric expression, ground like :func:`formula_text`."""
    return write_expr(e, None, binding, duration)


def conjuncts(f: Formula) -> tuple[Formula, ...]:
    """Top-level conjuncts, nested ``and`` flattened (``(and)`` has none)."""
    if isinstance(f, And):
        out: list[Formula] = []
        for a in f.args:
            out.extend(conjuncts(a))
        return tuple(out)
    return (f,)
