"""Model -> PDDL text, such that reading the text back gives an equal model.

Why the care about canonical forms: the knowledge base regenerates problems
(``ProblemExpert.to_pddl``) and the planner layer hands written PDDL to external
engines, so ``parse(write(x)) == x`` is the contract. The writer therefore mirrors the
reader's normalisations: durative conditions are written as one ``(at ...)`` per
conjunct, conditional/quantified durative effects push their time inside, numbers are
written in plain decimal notation, and names use the user's spelling.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from decimal import Decimal
from typing import Any

from plansys.errors import PDDLSyntaxError
from plansys.pddl.model import (
    OBJECT,
    ActionDecl,
    AddEffect,
    And,
    Atom,
    BinaryOp,
    Compare,
    ConditionalEffect,
    DeleteEffect,
    Domain,
    DurationRef,
    DurativeActionDecl,
    Effect,
    Equals,
    Exists,
    FluentExpr,
    Forall,
    ForallEffect,
    Formula,
    GroundAtom,
    Imply,
    Negate,
    Not,
    Number,
    NumericEffect,
    NumExpr,
    ObjectDecl,
    Or,
    Parameter,
    Problem,
    Term,
    TimedLiteral,
    TimeRef,
    Variable,
)

__all__ = [
    "ProblemOrder",
    "write_domain",
    "write_problem",
    "format_number",
    "write_formula",
    "write_effect",
    "write_expr",
]


@dataclass(frozen=True, slots=True)
class ProblemOrder:
    """The order :func:`write_problem` lists a problem's parts in, as sort keys (None: the
    default, objects as declared, facts and fluents by name, the goal as it is).

    ``objects``: a key of an :class:`~plansys.pddl.model.ObjectDecl`; ``facts``: of a
    :class:`~plansys.pddl.model.GroundAtom`; ``fluents``: of a ``(function, *args)`` key;
    ``goal``: of each top-level conjunct of the goal; ``timed_literals``: of a
    :class:`~plansys.pddl.model.TimedLiteral` (None: as the problem lists them). Why: an engine's search may break ties
    in the order of the text (Kairos does), so a caller that wants one text per problem,
    whatever order its parts were added in, chooses the order here."""

    objects: Callable[[ObjectDecl], Any] | None = None
    facts: Callable[[GroundAtom], Any] | None = None
    fluents: Callable[[tuple[str, ...]], Any] | None = None
    goal: Callable[[Formula], Any] | None = None
    timed_literals: Callable[[TimedLiteral], Any] | None = None


def format_number(v: float) -> str:
    """Plain decimal text (``5``, ``0.5``, ``0.00001``) that reads back to the same float."""
    if math.isnan(v) or math.isinf(v):
        raise PDDLSyntaxError(f"the number {v} cannot be written in PDDL")
    v = float(v)
    if v.is_integer() and abs(v) < 1e16:
        return str(int(v))
    text = repr(float(v))
    if "e" in text or "E" in text:
        text = format(Decimal(text), "f")
    return text


class _Writer:
    """Holds the spelling maps; each method returns the text of one construct.

    ``binding`` (variable -> object) and ``duration`` make it print *ground* PDDL: the
    evaluator's explanations and ground conditions use the same printer as files do.
    """

    def __init__(
        self,
        *spellings: dict[str, str],
        binding: Mapping[str, str] | None = None,
        duration: float | None = None,
    ) -> None:
        self.spellings = spellings
        self.binding = binding or {}
        self.duration = duration

    def d(self, name: str) -> str:
        for sp in self.spellings:
            s = sp.get(name)
            if s is not None:
                return s
        return name

    # ------------------------------------------------------------------ pieces
    def term(self, t: Term) -> str:
        if isinstance(t, Variable):
            return self.binding.get(t.name, t.name)
        return self.d(t.name)

    def app(self, name: str, args) -> str:
        if not args:
            return f"({self.d(name)})"
        return "(" + self.d(name) + " " + " ".join(self.term(a) for a in args) + ")"

    def typed(self, pairs: list[tuple[str, str]]) -> str:
        """``a b - t c - u`` keeping order, grouping consecutive names of one type."""
        out: list[str] = []
        i = 0
        while i < len(pairs):
            j = i
            while j < len(pairs) and pairs[j][1] == pairs[i][1]:
                j += 1
            out.append(" ".join(p[0] for p in pairs[i:j]) + " - " + pairs[i][1])
            i = j
        return " ".join(out)

    @staticmethod
    def nary(word: str, parts: list[str]) -> str:
        """``(word p1 p2 ...)``, or ``(word)`` with no parts (an empty ``and`` / ``or``)."""
        return "(" + word + " " + " ".join(parts) + ")" if parts else f"({word})"

    def type_text(self, types: tuple[str, ...]) -> str:
        if len(types) == 1:
            return self.d(types[0])
        return "(either " + " ".join(self.d(t) for t in types) + ")"

    def params(self, ps: tuple[Parameter, ...]) -> str:
        return self.typed([(p.name, self.type_text(p.types)) for p in ps])

    def expr(self, e: NumExpr) -> str:
        if isinstance(e, Number):
            return format_number(e.value)
        if isinstance(e, FluentExpr):
            return self.app(e.name, e.args)
        if isinstance(e, BinaryOp):
            return f"({e.op} {self.expr(e.left)} {self.expr(e.right)})"
        if isinstance(e, Negate):
            return f"(- {self.expr(e.arg)})"
        if isinstance(e, DurationRef):
            return "?duration" if self.duration is None else format_number(self.duration)
        if isinstance(e, TimeRef):
            return "#t"
        raise TypeError(f"not a numeric expression: {e!r}")

    def formula(self, f: Formula) -> str:
        if isinstance(f, Atom):
            return self.app(f.predicate, f.args)
        if isinstance(f, (And, Or)):
            return self.nary("and" if isinstance(f, And) else "or", [self.formula(a) for a in f.args])
        if isinstance(f, Not):
            return f"(not {self.formula(f.arg)})"
        if isinstance(f, Equals):
            return f"(= {self.term(f.left)} {self.term(f.right)})"
        if isinstance(f, Compare):
            return f"({f.op} {self.expr(f.left)} {self.expr(f.right)})"
        if isinstance(f, Imply):
            return f"(imply {self.formula(f.antecedent)} {self.formula(f.consequent)})"
        if isinstance(f, (Exists, Forall)):
            word = "exists" if isinstance(f, Exists) else "forall"
            outer = self.binding
            if outer:  # bound variables shadow the binding
                self.binding = {k: v for k, v in outer.items() if k not in {p.name for p in f.params}}
            try:
                return f"({word} ({self.params(f.params)}) {self.formula(f.body)})"
            finally:
                self.binding = outer
        raise TypeError(f"not a formula: {f!r}")

    def effects(self, effs) -> str:
        if len(effs) == 1:
            return self.effect(effs[0])
        return self.nary("and", [self.effect(e) for e in effs])

    def effect(self, e: Effect) -> str:
        if isinstance(e, AddEffect):
            return self.formula(e.atom)
        if isinstance(e, DeleteEffect):
            return f"(not {self.formula(e.atom)})"
        if isinstance(e, NumericEffect):
            return f"({e.op} {self.expr(e.fluent)} {self.expr(e.value)})"
        if isinstance(e, ConditionalEffect):
            if e.condition_time is not None:
                raise PDDLSyntaxError(
                    "a timed conditional effect can only be written inside a durative action"
                )
            return f"(when {self.formula(e.condition)} {self.effects(e.effects)})"
        if isinstance(e, ForallEffect):
            return f"(forall ({self.params(e.params)}) {self.effects(e.effects)})"
        raise TypeError(f"not an effect: {e!r}")

    def timed_effect(self, e: Effect, when: str) -> str:
        """One effect of a durative action at ``when`` (``start``/``end``)."""
        if isinstance(e, ForallEffect):
            inner = " ".join(self.timed_effect(x, when) for x in e.effects)
            return f"(forall ({self.params(e.params)}) (and {inner}))"
        if isinstance(e, ConditionalEffect) and e.condition_time is not None:
            return f"(when (at {e.condition_time} {self.formula(e.condition)}) (at {when} {self.effects(e.effects)}))"
        return f"(at {when} {self.effect(e)})"

    @staticmethod
    def conjuncts(f: Formula) -> tuple[Formula, ...]:
        if isinstance(f, And):
            return f.args
        return (f,)

    # ------------------------------------------------------------------ domain
    def domain(self, dom: Domain) -> str:
        L = [f"(define (domain {self.d(dom.name)})"]
        if dom.requirements:
            L.append("  (:requirements " + " ".join(dom.requirements) + ")")
        if dom.types:
            L.append("  (:types")
            pairs = [
                (self.d(t.name), self.d(p))
                for t in dom.types.values()
                if t.name != OBJECT
                for p in (t.parents or (OBJECT,))
            ]
            L += [f"    {self.typed([p])}" for p in pairs]
            L.append("  )")
        if dom.constants:
            L.append("  (:constants")
            L += [f"    {self.d(c.name)} - {self.d(t)}" for c in dom.constants.values() for t in c.types]
            L.append("  )")
        L.append("  (:predicates")
        for p in dom.predicates.values():
            L.append(f"    ({self.d(p.name)}{' ' + self.params(p.params) if p.params else ''})")
        L.append("  )")
        if dom.functions:
            L.append("  (:functions")
            for f in dom.functions.values():
                L.append(
                    f"    ({self.d(f.name)}{' ' + self.params(f.params) if f.params else ''}) - {self.d(f.type)}"
                )
            L.append("  )")
        for rules in dom.derived.values():
            for r in rules:
                head = f"({self.d(r.predicate.name)}{' ' + self.params(r.predicate.params) if r.predicate.params else ''})"
                L.append(f"  (:derived {head}\n    {self.formula(r.body)})")
        for a in dom.actions.values():
            L.append(self.action(a))
        for a in dom.durative_actions.values():
            L.append(self.durative(a))
        L.append(")")
        return "\n".join(L) + "\n"

    def action(self, a: ActionDecl) -> str:
        return (
            f"  (:action {self.d(a.name)}\n"
            f"    :parameters ({self.params(a.params)})\n"
            f"    :precondition {self.formula(a.precondition)}\n"
            f"    :effect {self.effects(a.effects) if a.effects else '(and)'}\n"
            "  )"
        )

    def durative(self, a: DurativeActionDecl) -> str:
        cons = []
        for c in a.duration:
            text = f"({c.op} ?duration {self.expr(c.value)})"
            cons.append(f"(at {c.time} {text})" if c.time else text)
        duration = cons[0] if len(cons) == 1 else "(and " + " ".join(cons) + ")"
        conds = []
        for when, f in (
            ("at start", a.condition_start),
            ("over all", a.condition_overall),
            ("at end", a.condition_end),
        ):
            conds += [f"({when} {self.formula(c)})" for c in self.conjuncts(f)]
        effs = [self.timed_effect(e, "start") for e in a.effects_start]
        effs += [self.timed_effect(e, "end") for e in a.effects_end]
        nl = "\n      "
        return (
            f"  (:durative-action {self.d(a.name)}\n"
            f"    :parameters ({self.params(a.params)})\n"
            f"    :duration {duration}\n"
            f"    :condition (and{nl if conds else ''}{nl.join(conds)})\n"
            f"    :effect (and{nl if effs else ''}{nl.join(effs)})\n"
            "  )"
        )

    # ------------------------------------------------------------------ problem
    def problem(self, prob: Problem, domain: Domain | None, order: ProblemOrder | None = None) -> str:
        order = order or ProblemOrder()
        L = [f"(define (problem {self.d(prob.name)})", f"  (:domain {self.d(prob.domain_name)})"]
        if prob.requirements:
            L.append("  (:requirements " + " ".join(prob.requirements) + ")")
        constants = domain.constants if domain is not None else {}
        objs = [o for o in prob.objects.values() if o.name not in constants]
        if order.objects is not None:
            objs.sort(key=order.objects)
        if objs:
            L.append("  (:objects")
            L += [f"    {self.d(o.name)} - {self.d(t)}" for o in objs for t in o.types]
            L.append("  )")
        L.append("  (:init")
        for fact in sorted(prob.init_facts, key=order.facts or GroundAtom.key):
            L.append("    (" + " ".join([self.d(fact.predicate), *(self.d(a) for a in fact.args)]) + ")")
        fluents = sorted(
            prob.init_fluents.items(), key=None if order.fluents is None else lambda kv: order.fluents(kv[0])
        )
        for key, value in fluents:
            L.append(f"    (= ({' '.join(self.d(k) for k in key)}) {format_number(value)})")
        tils = prob.timed_literals
        if order.timed_literals is not None:
            tils = sorted(tils, key=order.timed_literals)
        for til in tils:
            e = til.effect
            if isinstance(e, NumericEffect) and e.op == "assign":
                body = f"(= {self.expr(e.fluent)} {self.expr(e.value)})"
            elif isinstance(e, (AddEffect, DeleteEffect)):
                body = self.effect(e)
            else:
                raise PDDLSyntaxError(f"a timed initial literal cannot be the effect {e!r}")
            L.append(f"    (at {format_number(til.time)} {body})")
        L.append("  )")
        goal = prob.goal
        if order.goal is not None and isinstance(goal, And):
            goal = And(tuple(sorted(goal.args, key=order.goal)))
        L.append(f"  (:goal {self.formula(goal)})")
        if prob.metric is not None:
            m = prob.metric
            L.append(f"  (:metric {m.direction} {'(total-time)' if m.expr is None else self.expr(m.expr)})")
        L.append(")")
        return "\n".join(L) + "\n"


def write_domain(domain: Domain) -> str:
    """PDDL text of ``domain`` (user spelling); ``parse_domain`` of it equals ``domain``."""
    try:
        return _Writer(domain.spelling).domain(domain)
    except RecursionError:
        raise PDDLSyntaxError("nesting too deep to write this domain") from None


def write_problem(problem: Problem, domain: Domain | None = None, order: ProblemOrder | None = None) -> str:
    """PDDL text of ``problem``; with ``domain``, its constants are not repeated in
    ``:objects`` and its spelling is used for predicates, functions and types. ``order``:
    how objects, facts, fluents and the goal's conjuncts are listed (:class:`ProblemOrder`)."""
    spellings = (problem.spelling, domain.spelling) if domain is not None else (problem.spelling,)
    try:
        return _Writer(*spellings).problem(problem, domain, order)
    except RecursionError:
        raise PDDLSyntaxError("nesting too deep to write this problem") from None


def write_formula(
    formula: Formula,
    spelling: dict[str, str] | None = None,
    binding: Mapping[str, str] | None = None,
    duration: float | None = None,
) -> str:
    """One formula as PDDL text (for messages such as the evaluator's ``explain``), with
    the variables in ``binding`` replaced by objects and ``?duration`` by ``duration``."""
    return _Writer(spelling or {}, binding=binding, duration=duration).formula(formula)


def write_effect(
    effect: Effect, spelling: dict[str, str] | None = None, binding: Mapping[str, str] | None = None
) -> str:
    """One effect as PDDL text, the variables in ``binding`` replaced by objects."""
    return _Writer(spelling or {}, binding=binding).effect(effect)


def write_expr(
    expr: NumExpr,
    spelling: dict[str, str] | None = None,
    binding: Mapping[str, str] | None = None,
    duration: float | None = None,
) -> str:
    """One numeric expression as PDDL text (``binding`` and ``duration`` as in :func:`write_formula`)."""
    return _Writer(spelling or {}, binding=binding, duration=duration).expr(expr)
