"""Compile a PDDL formula once, evaluate it in microseconds, explain why it fails.

How: the formula is put in negation normal form (:func:`~plansys.semantics.grounding.nnf`),
then every literal (and every ``and``/``or`` made only of literals) is turned into one
Python expression with the variables resolved to indices of the argument tuple, e.g.
``('robot_at', e[0], e[1]) in s.facts and not (('door_open', e[2]) in s.facts)``, and
compiled with :func:`compile`. Quantifiers become small closures that iterate the
:class:`~plansys.semantics.state.Universe` (the state's, else the one given at compile
time), extending the argument tuple with the bound objects.

Semantics (the same as unified-planning's ``StateEvaluator``, which the property tests
check):

* closed world: a fact not in ``state.facts`` is false;
* ``not`` applies to any formula; De Morgan is exact because of the NNF;
* ``(and)`` is true, ``(or)`` is false, ``imply`` is ``(or (not a) b)``;
* ``(= ?a ?b)`` on objects is identity; numeric ``=`` is exact float equality;
* reading an **undefined fluent**, **dividing by zero**, or using ``?duration`` when no
  duration is given is an evaluation error in UP (``UPUsageError`` /
  ``ZeroDivisionError``), which makes the whole condition unsatisfied. We do the same:
  the *whole* condition does not hold (also under ``not``, also when another disjunct is
  true). UP evaluates every child of ``and``/``or`` before combining them, so ours
  evaluate all children when a sub-formula reads numbers (purely propositional parts
  still short-circuit); UP's quantifiers stop at the first decisive instance (in object
  order), and so do ours.

Standard library only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from itertools import product

from plansys.errors import PDDLSemanticError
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
    Negate,
    Not,
    Number,
    NumExpr,
    ObjectRef,
    Or,
    TimeRef,
    Variable,
)
from plansys.pddl.visit import walk
from plansys.semantics.grounding import formula_text, nnf
from plansys.semantics.state import State, Universe

_PY_OP = {"<": "<", "<=": "<=", "=": "==", ">=": ">=", ">": ">"}


class EvaluationError(Exception):
    """An undefined value was read (fluent, ``?duration``) or a division by zero; the
    enclosing condition does not hold. Internal: never escapes ``holds``."""


def _read_fluent(s: State, key: tuple) -> float:
    v = s.fluents.get(key)
    if v is None:
        raise EvaluationError("(" + " ".join(key) + ") is undefined")
    return v


def _div(a: float, b: float) -> float:
    if b == 0:
        raise EvaluationError("division by zero")
    return a / b


def _dur(d: float | None) -> float:
    if d is None:
        raise EvaluationError("?duration is not known here")
    return d


class _Scope:
    """Variable name -> index into the evaluation tuple (action args + bound objects)."""

    __slots__ = ("index", "size")

    def __init__(self, names: Iterable[str]) -> None:
        self.index: dict[str, int] = {}
        self.size = 0
        for n in names:
            self.index[n.lower() if n.startswith("?") else "?" + n.lower()] = self.size
            self.size += 1

    def extend(self, names: Iterable[str]) -> _Scope:
        s = _Scope(())
        s.index = dict(self.index)
        s.size = self.size
        for n in names:
            s.index[n] = s.size
            s.size += 1
        return s

    def binding(self, env: tuple) -> dict[str, str]:
        return {name: env[i] for name, i in self.index.items() if i < len(env)}


def term_src(t: object, scope: _Scope) -> str:
    """Python source for a term: ``e[3]`` for a variable, a string literal for an object."""
    if isinstance(t, Variable):
        i = scope.index.get(t.name)
        if i is None:
            raise PDDLSemanticError(f"unknown variable {t.name} (not a parameter or bound by a quantifier)")
        return f"e[{i}]"
    if isinstance(t, ObjectRef):
        return repr(t.name)
    raise TypeError(f"not a term: {t!r}")


def key_src(name: str, args: tuple, scope: _Scope) -> str:
    return (
        "(" + ", ".join([repr(name), *(term_src(a, scope) for a in args)]) + ("," if not args else "") + ")"
    )


def expr_src(e: NumExpr, scope: _Scope) -> str:
    """Python source for a numeric expression (raises :class:`EvaluationError` at run time
    on undefined values and division by zero)."""
    if isinstance(e, Number):
        return repr(float(e.value))
    if isinstance(e, FluentExpr):
        return f"_f(s, {key_src(e.name, e.args, scope)})"
    if isinstance(e, BinaryOp):
        a, b = expr_src(e.left, scope), expr_src(e.right, scope)
        if e.op == "/":
            return f"_div({a}, {b})"
        if e.op in ("+", "-", "*"):
            return f"({a} {e.op} {b})"
        raise PDDLSemanticError(f"unknown arithmetic operator {e.op!r}")
    if isinstance(e, Negate):
        return f"(-{expr_src(e.arg, scope)})"
    if isinstance(e, DurationRef):
        return "_dur(d)"
    if isinstance(e, TimeRef):
        raise PDDLSemanticError("#t (continuous time) cannot be evaluated in a condition")
    raise TypeError(f"not a numeric expression: {e!r}")


def _reads_numbers(f: Formula) -> bool:
    return any(type(g) is Compare for g in walk(f))


# ---------------------------------------------------------------------------
# Compiled nodes
# ---------------------------------------------------------------------------
class _Node:
    """One NNF node: ``src`` (a Python expression, when codegen-able) or ``fn``."""

    __slots__ = ("kind", "formula", "scope", "children", "src", "fn", "strict", "params", "types")

    def __init__(self, kind: str, formula: Formula, scope: _Scope) -> None:
        self.kind = kind
        self.formula = formula
        self.scope = scope
        self.children: list[_Node] = []
        self.src: str | None = None
        self.fn: Callable | None = None
        self.strict = False
        self.params: tuple[str, ...] = ()
        self.types: tuple[tuple[str, ...], ...] = ()


class _Compiler:
    def __init__(self, universe: Universe | None, derived) -> None:
        self.universe = universe
        self.derived = derived
        self.ns: dict = {"_f": _read_fluent, "_div": _div, "_dur": _dur}
        if derived is not None:
            self.ns["_D"] = derived.facts

    def make_fn(self, src: str) -> Callable:
        return eval(compile("lambda s, e, d: " + src, "<plansys-condition>", "eval"), self.ns)  # noqa: S307

    def finish(self, node: _Node) -> _Node:
        if node.fn is None and node.src is not None:
            node.fn = self.make_fn(node.src)
        return node

    def literal_src(self, f: Formula, scope: _Scope) -> str:
        if isinstance(f, Atom):
            key = key_src(f.predicate, f.args, scope)
            if self.derived is not None and self.derived.is_derived(f.predicate):
                return f"({key} in _D(s, {f.predicate!r}))"
            return f"({key} in s.facts)"
        if isinstance(f, Equals):
            return f"({term_src(f.left, scope)} == {term_src(f.right, scope)})"
        if isinstance(f, Compare):
            op = _PY_OP.get(f.op)
            if op is None:
                raise PDDLSemanticError(f"unknown comparison {f.op!r}")
            return f"({expr_src(f.left, scope)} {op} {expr_src(f.right, scope)})"
        if isinstance(f, Not):
            return f"(not {self.literal_src(f.arg, scope)})"
        raise TypeError(f"not a literal: {f!r}")

    def node(self, f: Formula, scope: _Scope) -> _Node:
        if isinstance(f, (Atom, Equals, Compare, Not)):
            n = _Node("lit", f, scope)
            n.src = self.literal_src(f, scope)
            n.strict = _reads_numbers(f)
            return n
        if isinstance(f, (And, Or)):
            kind = "and" if isinstance(f, And) else "or"
            n = _Node(kind, f, scope)
            n.children = [self.node(a, scope) for a in f.args]
            n.strict = any(c.strict for c in n.children)
            if not n.children:
                n.src = "True" if kind == "and" else "False"
            elif all(c.src is not None for c in n.children):
                if len(n.children) == 1:
                    n.src = n.children[0].src
                elif n.strict:  # evaluate everything so undefined reads always surface
                    n.src = (
                        ("all((" if kind == "and" else "any((") + ", ".join(c.src for c in n.children) + "))"
                    )
                else:
                    n.src = "(" + f" {kind} ".join(c.src for c in n.children) + ")"
            else:
                fns = [self.finish(c).fn for c in n.children]
                n.fn = _and_fn(fns, n.strict) if kind == "and" else _or_fn(fns, n.strict)
            return n
        if isinstance(f, (Exists, Forall)):
            kind = "exists" if isinstance(f, Exists) else "forall"
            n = _Node(kind, f, scope)
            n.params = tuple(p.name for p in f.params)
            n.types = tuple(tuple(p.types) for p in f.params)
            inner = scope.extend(n.params)
            body = self.finish(self.node(f.body, inner))
            n.children = [body]
            n.strict = body.strict
            n.fn = _quant_fn(kind, body.fn, n.types, self.universe, n.strict)
            return n
        raise TypeError(f"not a formula: {f!r}")


def _and_fn(fns: list[Callable], strict: bool) -> Callable:
    if strict:

        def fn(s, e, d):
            ok = True
            for f in fns:
                if not f(s, e, d):
                    ok = False
            return ok
    else:

        def fn(s, e, d):
            for f in fns:
                if not f(s, e, d):
                    return False
            return True

    return fn


def _or_fn(fns: list[Callable], strict: bool) -> Callable:
    if strict:

        def fn(s, e, d):
            ok = False
            for f in fns:
                if f(s, e, d):
                    ok = True
            return ok
    else:

        def fn(s, e, d):
            for f in fns:
                if f(s, e, d):
                    return True
            return False

    return fn


def _domains(
    s: State, universe: Universe | None, types: tuple[tuple[str, ...], ...]
) -> list[tuple[str, ...]]:
    u = s.universe if s.universe is not None else universe
    if u is None:
        return [() for _ in types]
    return [u.objects_of_type(t) for t in types]


def _quant_fn(kind: str, body: Callable, types, universe: Universe | None, strict: bool) -> Callable:
    """Quantifiers iterate the objects in universe order and stop at the first decisive
    instance (``exists``: true, ``forall``: false) - exactly what UP's
    ``QuantifierSimplifier`` does, so an undefined read in a later instance does not
    matter (``strict`` is accepted for symmetry and deliberately not used)."""
    want = kind == "exists"  # exists stops at the first True, forall at the first False

    if len(types) == 1:
        t0 = types[0]

        def fn(s, e, d):
            u = s.universe if s.universe is not None else universe
            if u is not None:
                for o in u.objects_of_type(t0):
                    if bool(body(s, e + (o,), d)) is want:
                        return want
            return not want

        return fn

    def fn(s, e, d):
        for combo in product(*_domains(s, universe, types)):
            if bool(body(s, e + combo, d)) is want:
                return want
        return not want

    return fn


# ---------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------
class Condition:
    """A compiled formula over parameters ``param_names`` (in argument order).

    ``holds(state, args, duration=None)``: truth in ``state`` with ``args`` bound to the
    parameters; ``explain`` returns the first unmet literal as ground PDDL (or ``None``).
    """

    __slots__ = ("formula", "nnf", "param_names", "_root", "_fn", "_universe", "_derived")

    def __init__(
        self, formula: Formula, param_names: tuple[str, ...], root: _Node, universe: Universe | None, derived
    ) -> None:
        self.formula = formula
        self.nnf = root.formula
        self.param_names = param_names
        self._root = root
        self._fn = root.fn
        self._universe = universe
        self._derived = derived

    def holds(self, state: State, args: tuple = (), duration: float | None = None) -> bool:
        try:
            return bool(self._fn(state, args, duration))
        except EvaluationError:
            return False

    def explain(self, state: State, args: tuple = (), duration: float | None = None) -> str | None:
        """``None`` when the condition holds, else ground PDDL naming why: the first unmet
        literal of a conjunction (``(robot_at r2d2 kitchen)``, ``(not (door_open d1))``,
        ``(> (battery r2d2) 10)``), the first failing instance of a ``forall``, or the
        whole unmet ``or`` / ``exists`` (no single literal is to blame), printed in NNF.
        When an undefined value made it fail, the literal that read it is returned with
        a note: ``(> (battery r2d2) 10) [(battery r2d2) is undefined]``."""
        if self.holds(state, args, duration):
            return None
        return _explain(self._root, state, tuple(args), duration, self._universe)

    def text(self, args: tuple = (), duration: float | None = None) -> str:
        """The formula as ground PDDL (as written, not in NNF)."""
        binding = dict(zip(self.param_names, args))
        return formula_text(self.formula, binding, duration)

    def literals(self, args: tuple = (), universe: Universe | None = None) -> list[tuple[tuple, bool]]:
        """The ground atoms the condition reads, as ``(fact_key, polarity)`` pairs from the
        NNF (``polarity`` False means the atom must be *absent*); quantifiers are
        expanded over ``universe`` (or the compile-time one). Order of first appearance,
        no duplicates. Derived atoms appear with their derived predicate name."""
        out: dict[tuple[tuple, bool], None] = {}
        _collect(self.nnf, dict(zip(self.param_names, args)), universe or self._universe, out, None)
        return list(out)

    def fluents_read(self, args: tuple = (), universe: Universe | None = None) -> list[tuple]:
        """Ground fluent keys read by the numeric comparisons (quantifiers expanded)."""
        out: dict[tuple, None] = {}
        _collect(self.nnf, dict(zip(self.param_names, args)), universe or self._universe, None, out)
        return list(out)

    def __repr__(self) -> str:
        return f"Condition({formula_text(self.formula)})"


def compile_condition(
    formula: Formula, param_names: Iterable[str] = (), universe: Universe | None = None, derived=None
) -> Condition:
    """Compile ``formula`` with the variables ``param_names`` (``"?r"`` or ``"r"``) bound,
    in that order, to the ``args`` tuple passed to ``holds``.

    ``universe`` is the fallback object table for quantifiers when the state carries
    none; ``derived`` is a :class:`~plansys.semantics.derived.DerivedPredicates` (atoms
    over its predicates are looked up in its fixpoint instead of ``state.facts``).
    Raises :class:`~plansys.errors.PDDLSemanticError` for unknown variables.
    """
    names = tuple(n.lower() if n.startswith("?") else "?" + n.lower() for n in param_names)
    comp = _Compiler(universe, derived)
    root = comp.node(nnf(formula), _Scope(names))
    _finish_all(comp, root)
    return Condition(formula, names, root, universe, derived)


def compile_expression(
    expr: NumExpr, param_names: Iterable[str] = ()
) -> Callable[[State, tuple, float | None], float]:
    """Compile a numeric expression (e.g. a duration constraint's value) once into
    ``fn(state, args, duration) -> float``, with ``param_names`` bound in order to ``args``.

    Why public: durations, metrics and effects' right-hand sides are evaluated with the
    same rules as conditions. Reading an undefined fluent, dividing by zero or reading
    ``?duration`` when it is ``None`` raises :class:`EvaluationError`.
    """
    names = tuple(n.lower() if n.startswith("?") else "?" + n.lower() for n in param_names)
    src = expr_src(expr, _Scope(names))
    ns = {"_f": _read_fluent, "_div": _div, "_dur": _dur}
    return eval(compile("lambda s, e, d: " + src, "<plansys-expression>", "eval"), ns)  # noqa: S307


def _finish_all(comp: _Compiler, node: _Node) -> None:
    """Give every node a callable (``explain`` evaluates sub-formulas one by one)."""
    comp.finish(node)
    for c in node.children:
        _finish_all(comp, c)


def _safe(node: _Node, s: State, env: tuple, d) -> tuple[bool, str | None]:
    try:
        return bool(node.fn(s, env, d)), None
    except EvaluationError as err:
        return False, str(err)


def _explain(node: _Node, s: State, env: tuple, d, universe: Universe | None) -> str | None:
    ok, err = _safe(node, s, env, d)
    if ok:
        return None
    binding = node.scope.binding(env)
    if node.kind == "lit":
        text = formula_text(node.formula, binding, d)
        return text if err is None else f"{text} [{err}]"
    if node.kind == "and":
        for c in node.children:
            got = _explain(c, s, env, d, universe)
            if got is not None:
                return got
        return formula_text(node.formula, binding, d)
    if node.kind == "or":
        if err is not None:
            for c in node.children:
                if _safe(c, s, env, d)[1] is not None:
                    return _explain(c, s, env, d, universe)
        return formula_text(node.formula, binding, d)
    # quantifiers
    body = node.children[0]
    combos = product(*_domains(s, universe, node.types))
    if node.kind == "forall" or err is not None:
        for combo in combos:
            sub = env + combo
            bok, berr = _safe(body, s, sub, d)
            if (node.kind == "forall" and not bok) or berr is not None:
                got = _explain(body, s, sub, d, universe)
                if got is not None:
                    return got
    return formula_text(node.formula, binding, d)


def _term(t, binding: Mapping[str, str]) -> str:
    if isinstance(t, Variable):
        return binding.get(t.name, t.name)
    return t.name


def _expr_fluents(e: NumExpr, binding, out: dict | None) -> None:
    if out is None:
        return
    if isinstance(e, FluentExpr):
        out[(e.name, *(_term(a, binding) for a in e.args))] = None
    elif isinstance(e, BinaryOp):
        _expr_fluents(e.left, binding, out)
        _expr_fluents(e.right, binding, out)
    elif isinstance(e, Negate):
        _expr_fluents(e.arg, binding, out)


def _collect(
    f: Formula,
    binding: dict,
    universe: Universe | None,
    facts: dict | None,
    fluents: dict | None,
    positive: bool = True,
) -> None:
    if isinstance(f, Atom):
        if facts is not None:
            facts[((f.predicate, *(_term(a, binding) for a in f.args)), positive)] = None
    elif isinstance(f, Compare):
        _expr_fluents(f.left, binding, fluents)
        _expr_fluents(f.right, binding, fluents)
    elif isinstance(f, Not):
        _collect(f.arg, binding, universe, facts, fluents, not positive)
    elif isinstance(f, (And, Or)):
        for a in f.args:
            _collect(a, binding, universe, facts, fluents, positive)
    elif isinstance(f, (Exists, Forall)):
        doms = [universe.objects_of_type(tuple(p.types)) if universe is not None else () for p in f.params]
        for combo in product(*doms):
            inner = dict(binding)
            inner.update(zip((p.name for p in f.params), combo))
            _collect(f.body, inner, universe, facts, fluents, positive)
