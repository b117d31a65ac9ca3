"""Walking and rebuilding model formulas: the one visitor every layer uses.

Why here, on the model: the reader, the semantics, the knowledge base and the planner
conversion all need to look at every sub-formula (which atoms, which terms, which
objects), or to rebuild a formula with its terms replaced (grounding). Written once,
each of those is a few lines; written per caller, each grew its own ``isinstance``
chain with its own notion of quantifier scope.

* :func:`walk` / :func:`walk_scoped` yield every sub-formula (with the variables bound
  by enclosing quantifiers); :func:`expr_nodes` every node of a numeric expression;
  :func:`terms`, :func:`atoms`, :func:`signed_atoms` the leaves of interest.
* :class:`FormulaMap` rebuilds a formula bottom-up; subclasses override the leaves
  (``atom``, ``equals``, ``compare``) or ``quantified``. :func:`substitute` is one.

Iterative walks (no recursion limit for deep ``and`` chains). Standard library only.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from plansys.pddl.model import (
    And,
    Atom,
    BinaryOp,
    Compare,
    Equals,
    Exists,
    FluentExpr,
    Forall,
    Formula,
    Imply,
    Negate,
    Not,
    NumExpr,
    ObjectRef,
    Or,
    Term,
    Variable,
)

__all__ = [
    "sub_formulas",
    "walk",
    "walk_scoped",
    "expr_nodes",
    "terms",
    "free_variables",
    "atoms",
    "signed_atoms",
    "mentions",
    "FormulaMap",
    "substitute",
    "substitute_expr",
]

_QUANTIFIERS = (Exists, Forall)


def sub_formulas(f: Formula) -> tuple[Formula, ...]:
    """The direct sub-formulas of ``f`` (none for atoms, equalities and comparisons)."""
    t = type(f)
    if t is And or t is Or:
        return f.args
    if t is Not:
        return (f.arg,)
    if t is Imply:
        return (f.antecedent, f.consequent)
    if t is Exists or t is Forall:
        return (f.body,)
    return ()


def walk(f: Formula) -> Iterator[Formula]:
    """Every sub-formula of ``f``, ``f`` first (pre-order, left to right)."""
    stack = [f]
    while stack:
        g = stack.pop()
        yield g
        kids = sub_formulas(g)
        if kids:
            stack.extend(reversed(kids))


def walk_scoped(f: Formula, bound: frozenset[str] = frozenset()) -> Iterator[tuple[Formula, frozenset[str]]]:
    """Like :func:`walk`, with the variables bound at each sub-formula (a quantifier's
    own variables count as bound in its body, not at the quantifier itself)."""
    stack = [(f, bound)]
    while stack:
        g, b = stack.pop()
        yield g, b
        if isinstance(g, _QUANTIFIERS):
            stack.append((g.body, b | {p.name for p in g.params}))
        else:
            stack.extend((k, b) for k in reversed(sub_formulas(g)))


def expr_nodes(e: NumExpr) -> Iterator[NumExpr]:
    """Every node of a numeric expression, ``e`` first."""
    stack = [e]
    while stack:
        x = stack.pop()
        yield x
        t = type(x)
        if t is BinaryOp:
            stack += (x.right, x.left)
        elif t is Negate:
            stack.append(x.arg)


def _leaf_terms(f: Formula) -> Iterator[Term]:
    t = type(f)
    if t is Atom:
        yield from f.args
    elif t is Equals:
        yield f.left
        yield f.right
    elif t is Compare:
        for side in (f.left, f.right):
            for x in expr_nodes(side):
                if type(x) is FluentExpr:
                    yield from x.args


def terms(f: Formula) -> Iterator[Term]:
    """Every term of ``f``: atom and equality arguments, function arguments in comparisons."""
    for g in walk(f):
        yield from _leaf_terms(g)


def free_variables(f: Formula, bound: frozenset[str] = frozenset()) -> set[str]:
    """The names of the variables of ``f`` that no quantifier inside it (nor ``bound``) binds."""
    return {
        t.name
        for g, b in walk_scoped(f, bound)
        for t in _leaf_terms(g)
        if isinstance(t, Variable) and t.name not in b
    }


def atoms(f: Formula) -> Iterator[Atom]:
    """Every atom of ``f`` (predicate applications), in order."""
    return (g for g in walk(f) if type(g) is Atom)


def signed_atoms(f: Formula) -> Iterator[tuple[Atom, bool]]:
    """Every atom with its polarity: ``False`` under an odd number of negations (the
    antecedent of ``imply`` counts as one)."""
    stack: list[tuple[Formula, bool]] = [(f, True)]
    while stack:
        g, pos = stack.pop()
        t = type(g)
        if t is Atom:
            yield g, pos
        elif t is Not:
            stack.append((g.arg, not pos))
        elif t is Imply:
            stack += ((g.consequent, pos), (g.antecedent, not pos))
        else:
            stack.extend((k, pos) for k in reversed(sub_formulas(g)))


def mentions(f: Formula, name: str) -> bool:
    """Does the formula name object ``name`` anywhere (cascade removal of an instance)?"""
    return any(type(t) is ObjectRef and t.name == name for t in terms(f))


class FormulaMap:
    """Rebuild a formula bottom-up. By default every node is copied unchanged; override
    :meth:`term` (every term), a leaf (:meth:`atom`, :meth:`equals`, :meth:`compare`,
    :meth:`expr`) or :meth:`quantified` (e.g. to change scope)."""

    def __call__(self, f: Formula) -> Formula:
        t = type(f)
        if t is Atom:
            return self.atom(f)
        if t is And:
            return And(tuple(self(a) for a in f.args))
        if t is Not:
            return Not(self(f.arg))
        if t is Equals:
            return self.equals(f)
        if t is Compare:
            return self.compare(f)
        if t is Or:
            return Or(tuple(self(a) for a in f.args))
        if t is Imply:
            return Imply(self(f.antecedent), self(f.consequent))
        if t is Exists or t is Forall:
            return self.quantified(f)
        raise TypeError(f"not a formula: {f!r}")

    def term(self, t: Term) -> Term:
        return t

    def atom(self, f: Atom) -> Formula:
        return Atom(f.predicate, tuple(self.term(a) for a in f.args))

    def equals(self, f: Equals) -> Formula:
        return Equals(self.term(f.left), self.term(f.right))

    def compare(self, f: Compare) -> Formula:
        return Compare(f.op, self.expr(f.left), self.expr(f.right))

    def expr(self, e: NumExpr) -> NumExpr:
        t = type(e)
        if t is FluentExpr:
            return FluentExpr(e.name, tuple(self.term(a) for a in e.args))
        if t is BinaryOp:
            return BinaryOp(e.op, self.expr(e.left), self.expr(e.right))
        if t is Negate:
            return Negate(self.expr(e.arg))
        return e

    def quantified(self, f: Exists | Forall) -> Formula:
        return type(f)(f.params, self(f.body))


class _Substitute(FormulaMap):
    __slots__ = ("binding",)

    def __init__(self, binding: Mapping[str, Term]) -> None:
        self.binding = binding

    def term(self, t: Term) -> Term:
        if type(t) is Variable:
            return self.binding.get(t.name, t)
        return t

    def quantified(self, f: Exists | Forall) -> Formula:
        names = {p.name for p in f.params}
        if not names & self.binding.keys():
            return type(f)(f.params, self(f.body))
        inner = _Substitute({k: v for k, v in self.binding.items() if k not in names})
        return type(f)(f.params, inner(f.body))


def _as_terms(binding: Mapping[str, str | Term]) -> dict[str, Term]:
    return {k: ObjectRef(v) if isinstance(v, str) else v for k, v in binding.items()}


def substitute(f: Formula, binding: Mapping[str, str | Term]) -> Formula:
    """Replace the variables in ``binding`` (``"?r"`` -> an object name or any term);
    variables bound by an inner quantifier shadow the binding."""
    return _Substitute(_as_terms(binding))(f)


def substitute_expr(e: NumExpr, binding: Mapping[str, str | Term]) -> NumExpr:
    """:func:`substitute` for a numeric expression."""
    return _Substitute(_as_terms(binding)).expr(e)
