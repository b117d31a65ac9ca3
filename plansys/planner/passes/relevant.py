"""The static facts and fluents a plan's actions read: all a validator needs of the static part.

A static fact or fluent (:mod:`.statics`: no effect changes it) has the same value in every
state of every plan, so a plan's verdict reads only those its ground actions mention:
conditions (under a negation too), effect conditions and values, durations. A mention under
a quantifier, or of an unknown kind, pins no ground key: its predicate or function is then
kept whole.

Why: Kairos's validator takes time in proportion to the plan's happenings times the size of
the state, and most of a large problem's state is static (a road trip's roads and their
distances); the decomposition's check of the merged plan is judged on the problem without
the static facts none of its actions reads (see
:meth:`plansys.planner.strategies.decompose._Agenda._validation_problem`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from plansys.pddl import model as m
from plansys.planner.passes.statics import Statics, actions


@dataclass(slots=True)
class StaticReads:
    """Ground keys (``(name, *args)``) of the static facts and fluents read, and the static
    predicates and functions kept whole (a mention that pins no key)."""

    facts: set[tuple] = field(default_factory=set)
    fluents: set[tuple] = field(default_factory=set)
    whole_predicates: set[str] = field(default_factory=set)
    whole_functions: set[str] = field(default_factory=set)

    def keeps_fact(self, key: tuple) -> bool:
        return key in self.facts or key[0] in self.whole_predicates

    def keeps_fluent(self, key: tuple) -> bool:
        return key in self.fluents or key[0] in self.whole_functions


class _Templates:
    """One schema's static mentions: ``(name, terms)`` lists for facts and fluents."""

    def __init__(self, params: tuple[m.Parameter, ...], st: Statics, out: StaticReads) -> None:
        self.names = [p.name for p in params]
        self.params = set(self.names)
        self.st, self.out = st, out
        self.facts: list[tuple[str, tuple]] = []
        self.fluents: list[tuple[str, tuple]] = []

    def _pinned(self, args: tuple) -> bool:
        return all(not isinstance(t, m.Variable) or t.name in self.params for t in args)

    def num(self, e) -> None:
        if isinstance(e, m.FluentExpr):
            if e.name in self.st.static_functions:
                if self._pinned(e.args):
                    self.fluents.append((e.name, e.args))
                else:
                    self.out.whole_functions.add(e.name)
        elif isinstance(e, m.BinaryOp):
            self.num(e.left)
            self.num(e.right)
        elif isinstance(e, m.Negate):
            self.num(e.arg)
        elif not isinstance(e, (m.Number, m.DurationRef, m.TimeRef)):
            self.out.whole_functions.update(self.st.static_functions)

    def formula(self, f) -> None:
        if isinstance(f, m.Atom):
            if f.predicate in self.st.static_predicates:
                if self._pinned(f.args):
                    self.facts.append((f.predicate, f.args))
                else:
                    self.out.whole_predicates.add(f.predicate)
        elif isinstance(f, m.Compare):
            self.num(f.left)
            self.num(f.right)
        elif isinstance(f, m.Not):
            self.formula(f.arg)
        elif isinstance(f, (m.And, m.Or)):
            for a in f.args:
                self.formula(a)
        elif isinstance(f, m.Imply):
            self.formula(f.antecedent)
            self.formula(f.consequent)
        elif isinstance(f, (m.Exists, m.Forall)):
            outer = self.params  # the bound variables pin nothing: those names are kept whole
            self.params = outer - {p.name for p in f.params}
            self.formula(f.body)
            self.params = outer
        elif not isinstance(f, m.Equals):
            self.out.whole_predicates.update(self.st.static_predicates)
            self.out.whole_functions.update(self.st.static_functions)

    def effects(self, effs) -> None:
        for e in effs:
            if isinstance(e, m.NumericEffect):
                self.num(e.value)
            elif isinstance(e, m.ConditionalEffect):
                self.formula(e.condition)
                self.effects(e.effects)
            elif isinstance(e, m.ForallEffect):
                outer = self.params
                self.params = outer - {p.name for p in e.params}
                self.effects(e.effects)
                self.params = outer


def static_reads(domain: m.Domain, st: Statics, items) -> StaticReads:
    """The static facts and fluents the plan items (name, args) read (see the module docstring)."""
    out = StaticReads()
    templates: dict[str, _Templates] = {}
    for a in actions(domain):
        t = _Templates(a.params, st, out)
        if isinstance(a, m.DurativeActionDecl):
            for f in (a.condition_start, a.condition_overall, a.condition_end):
                t.formula(f)
            for dc in a.duration:
                t.num(dc.value)
            t.effects(a.effects_start)
            t.effects(a.effects_end)
        else:
            t.formula(a.precondition)
            t.effects(a.effects)
        templates[a.name] = t
    seen: set[tuple] = set()
    for it in items:
        sig = (it.name, *it.args)
        if sig in seen:
            continue
        seen.add(sig)
        t = templates.get(it.name)
        if t is None:  # not the domain's action: nothing can be left out
            out.whole_predicates.update(st.static_predicates)
            out.whole_functions.update(st.static_functions)
            return out
        sub = dict(zip(t.names, it.args))
        for name, args in t.facts:
            out.facts.add((name, *(sub[x.name] if isinstance(x, m.Variable) else x.name for x in args)))
        for name, args in t.fluents:
            out.fluents.add((name, *(sub[x.name] if isinstance(x, m.Variable) else x.name for x in args)))
    return out
