"""Formula helpers shared by the evaluator, the effect compiler and the experts.

* :func:`nnf` pushes ``not`` down to literals (``(not (and a b))`` becomes
  ``(or (not a) (not b))``, quantifiers flip, ``imply`` is expanded). Evaluating the NNF
  is classically equivalent to the original, and it is what lets ``explain`` name a
  single unmet *literal* (PlanSys2 gets negated conjunctions wrong; we do not).
* :func:`formula_text` / :func:`expr_text` print model formulas as PDDL, substituting
  bound variables, so explanations and ``GroundCondition.text`` are ground PDDL.
* :func:`substitute` grounds a formula (variables -> objects).
* :func:`mentions` tells whether a formula names an object (cascade removal).

Standard library only.
"""

from __future__ import annotations

from collections.abc import Mapping

from plansys.pddl.model import (
    And,
    Atom,
    BinaryOp,
    Compare,
    DurationRef,
    Equals,
    Exists,
    FluentExpr,
    Forall,
    Formula,
    Imply,
    Negate,
    Not,
    Number,
    NumExpr,
    ObjectRef,
    Or,
    Parameter,
    TimeRef,
    Variable,
)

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


def term_text(t: object, binding: Binding | None = None) -> str:
    if isinstance(t, Variable):
        if binding is not None and t.name in binding:
            return binding[t.name]
        return t.name
    if isinstance(t, ObjectRef):
        return t.name
    return str(t)


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else repr(float(v))


def expr_text(e: NumExpr, binding: Binding | None = None, duration: float | None = None) -> str:
    if isinstance(e, Number):
        return _num(e.value)
    if isinstance(e, FluentExpr):
        return "(" + " ".join([e.name, *(term_text(a, binding) for a in e.args)]) + ")"
    if isinstance(e, BinaryOp):
        return f"({e.op} {expr_text(e.left, binding, duration)} {expr_text(e.right, binding, duration)})"
    if isinstance(e, Negate):
        return f"(- {expr_text(e.arg, binding, duration)})"
    if isinstance(e, DurationRef):
        return "?duration" if duration is None else _num(duration)
    if isinstance(e, TimeRef):
        return "#t"
    raise TypeError(f"not a numeric expression: {e!r}")


def _params_text(params: tuple[Parameter, ...]) -> str:
    parts = []
    for p in params:
        if len(p.types) == 1:
            parts.append(f"{p.name} - {p.types[0]}")
        else:
            parts.append(f"{p.name} - (either {' '.join(p.types)})")
    return " ".join(parts)


def formula_text(f: Formula, binding: Binding | None = None, duration: float | None = None) -> str:
    """PDDL text of ``f`` with the variables in ``binding`` replaced by objects."""
    if isinstance(f, Atom):
        return "(" + " ".join([f.predicate, *(term_text(a, binding) for a in f.args)]) + ")"
    if isinstance(f, Equals):
        return f"(= {term_text(f.left, binding)} {term_text(f.right, binding)})"
    if isinstance(f, Compare):
        return f"({f.op} {expr_text(f.left, binding, duration)} {expr_text(f.right, binding, duration)})"
    if isinstance(f, Not):
        return f"(not {formula_text(f.arg, binding, duration)})"
    if isinstance(f, And):
        return "(and" + "".join(" " + formula_text(a, binding, duration) for a in f.args) + ")"
    if isinstance(f, Or):
        return "(or" + "".join(" " + formula_text(a, binding, duration) for a in f.args) + ")"
    if isinstance(f, Imply):
        return f"(imply {formula_text(f.antecedent, binding, duration)} {formula_text(f.consequent, binding, duration)})"
    if isinstance(f, (Exists, Forall)):
        word = "exists" if isinstance(f, Exists) else "forall"
        inner = dict(binding or {})
        for p in f.params:  # bound variables shadow outer bindings
            inner.pop(p.name, None)
        return f"({word} ({_params_text(f.params)}) {formula_text(f.body, inner, duration)})"
    raise TypeError(f"not a formula: {f!r}")


def _sub_term(t, binding: Binding):
    if isinstance(t, Variable) and t.name in binding:
        return ObjectRef(binding[t.name])
    return t


def substitute_expr(e: NumExpr, binding: Binding) -> NumExpr:
    if isinstance(e, FluentExpr):
        return FluentExpr(e.name, tuple(_sub_term(a, binding) for a in e.args))
    if isinstance(e, BinaryOp):
        return BinaryOp(e.op, substitute_expr(e.left, binding), substitute_expr(e.right, binding))
    if isinstance(e, Negate):
        return Negate(substitute_expr(e.arg, binding))
    return e


def substitute(f: Formula, binding: Binding) -> Formula:
    """Replace bound variables by :class:`ObjectRef` (quantified variables shadow)."""
    if isinstance(f, Atom):
        return Atom(f.predicate, tuple(_sub_term(a, binding) for a in f.args))
    if isinstance(f, Equals):
        return Equals(_sub_term(f.left, binding), _sub_term(f.right, binding))
    if isinstance(f, Compare):
        return Compare(f.op, substitute_expr(f.left, binding), substitute_expr(f.right, binding))
    if isinstance(f, Not):
        return Not(substitute(f.arg, binding))
    if isinstance(f, And):
        return And(tuple(substitute(a, binding) for a in f.args))
    if isinstance(f, Or):
        return Or(tuple(substitute(a, binding) for a in f.args))
    if isinstance(f, Imply):
        return Imply(substitute(f.antecedent, binding), substitute(f.consequent, binding))
    if isinstance(f, (Exists, Forall)):
        inner = {k: v for k, v in binding.items() if k not in {p.name for p in f.params}}
        return type(f)(f.params, substitute(f.body, inner))
    raise TypeError(f"not a formula: {f!r}")


def _expr_mentions(e: NumExpr, name: str) -> bool:
    if isinstance(e, FluentExpr):
        return any(isinstance(a, ObjectRef) and a.name == name for a in e.args)
    if isinstance(e, BinaryOp):
        return _expr_mentions(e.left, name) or _expr_mentions(e.right, name)
    if isinstance(e, Negate):
        return _expr_mentions(e.arg, name)
    return False


def mentions(f: Formula, name: str) -> bool:
    """Does the formula name object ``name`` anywhere?"""
    if isinstance(f, Atom):
        return any(isinstance(a, ObjectRef) and a.name == name for a in f.args)
    if isinstance(f, Equals):
        return any(isinstance(a, ObjectRef) and a.name == name for a in (f.left, f.right))
    if isinstance(f, Compare):
        return _expr_mentions(f.left, name) or _expr_mentions(f.right, name)
    if isinstance(f, Not):
        return mentions(f.arg, name)
    if isinstance(f, (And, Or)):
        return any(mentions(a, name) for a in f.args)
    if isinstance(f, Imply):
        return mentions(f.antecedent, name) or mentions(f.consequent, name)
    if isinstance(f, (Exists, Forall)):
        return mentions(f.body, name)
    return False


def conjuncts(f: Formula) -> tuple[Formula, ...]:
    """Top-level conjuncts, nested ``and`` flattened (``(and)`` has none)."""
    if isinstance(f, And):
        out: list[Formula] = []
        for a in f.args:
            out.extend(conjuncts(a))
        return tuple(out)
    return (f,)
