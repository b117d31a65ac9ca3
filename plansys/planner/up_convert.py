"""Convert plansys' PDDL model straight into a unified-planning problem, and plans back.

Why no PDDL text round trip: writing PDDL and letting UP's reader parse it costs time on
every solve, loses our source locations and re-opens every disagreement between two
parsers. Building the UP objects from :mod:`plansys.pddl.model` keeps one semantics.

Everything UP cannot express raises :class:`UnsupportedFeature` (a one-line reason);
callers turn it into a ``PlanResult(status="unsupported")``.

UP is imported inside the functions only: this module is imported by the portfolio,
which must stay light when the in-process strategy already solved the problem.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from plansys.pddl import model as m


class UnsupportedFeature(Exception):
    """The model uses something UP 1.3 (or this converter) cannot express."""


@dataclass
class NameMap:
    """Which UP name stands for which plansys name (UP needs globally unique names)."""

    actions: dict[str, str] = field(default_factory=dict)  # up name -> our name
    objects: dict[str, str] = field(default_factory=dict)  # up name -> our name
    fluents: dict[str, str] = field(default_factory=dict)  # up name -> our name
    types: dict[str, str] = field(default_factory=dict)  # up name -> our name

    def action(self, up_name: str) -> str:
        return self.actions.get(up_name, up_name)

    def obj(self, up_name: str) -> str:
        return self.objects.get(up_name, up_name)


# ---------------------------------------------------------------------------
# Derived predicates: UP 1.3 has none, so rule bodies are inlined into conditions.
# ---------------------------------------------------------------------------
def _formula_atoms(f: m.Formula, out: set[str]) -> None:
    if isinstance(f, m.Atom):
        out.add(f.predicate)
    elif isinstance(f, m.Not):
        _formula_atoms(f.arg, out)
    elif isinstance(f, (m.And, m.Or)):
        for a in f.args:
            _formula_atoms(a, out)
    elif isinstance(f, m.Imply):
        _formula_atoms(f.antecedent, out)
        _formula_atoms(f.consequent, out)
    elif isinstance(f, (m.Exists, m.Forall)):
        _formula_atoms(f.body, out)


def recursive_derived(domain: m.Domain) -> list[str]:
    """Derived predicates that depend on themselves (directly or through others)."""
    deps: dict[str, set[str]] = {}
    for name, rules in domain.derived.items():
        used: set[str] = set()
        for r in rules:
            _formula_atoms(r.body, used)
        deps[name] = {u for u in used if u in domain.derived}
    bad: list[str] = []
    for start in deps:
        stack, seen = list(deps[start]), set()
        while stack:
            n = stack.pop()
            if n == start:
                bad.append(start)
                break
            if n in seen:
                continue
            seen.add(n)
            stack.extend(deps.get(n, ()))
    return sorted(bad)


# The one substitute of the model (variables -> terms, quantified variables shadow).
from plansys.pddl.visit import free_variables, substitute  # noqa: E402


def inline_derived(f: m.Formula, domain: m.Domain, _depth: int = 0) -> m.Formula:
    """Replace every derived atom by the disjunction of its (instantiated) rule bodies.

    Body variables that are not head parameters would need a type to become an
    existential; PDDL gives none, so such rules are reported unsupported.
    """
    if not domain.derived:
        return f
    if _depth > 50:
        raise UnsupportedFeature("derived predicates nest too deeply to inline")
    rec = lambda g: inline_derived(g, domain, _depth + 1)  # noqa: E731
    if isinstance(f, m.Atom):
        rules = domain.derived.get(f.predicate)
        if not rules:
            return f
        bodies = []
        for r in rules:
            heads = [p.name for p in r.predicate.params]
            sub = dict(zip(heads, f.args))
            free = free_variables(r.body)
            if free - set(heads):
                raise UnsupportedFeature(
                    f"derived predicate {f.predicate}: body uses variables {sorted(free - set(heads))} not in its head"
                )
            bodies.append(rec(substitute(r.body, sub)))
        return bodies[0] if len(bodies) == 1 else m.Or(tuple(bodies))
    if isinstance(f, m.Not):
        return m.Not(rec(f.arg))
    if isinstance(f, m.And):
        return m.And(tuple(rec(a) for a in f.args))
    if isinstance(f, m.Or):
        return m.Or(tuple(rec(a) for a in f.args))
    if isinstance(f, m.Imply):
        return m.Imply(rec(f.antecedent), rec(f.consequent))
    if isinstance(f, (m.Exists, m.Forall)):
        return type(f)(f.params, rec(f.body))
    return f


# ---------------------------------------------------------------------------
# Conversion
# ---------------------------------------------------------------------------
class _Converter:
    def __init__(self, domain: m.Domain, problem: m.Problem, flat_types: bool = False) -> None:
        import unified_planning.model as upm
        from unified_planning.shortcuts import get_environment

        self.d, self.p = domain, problem
        self.upm = upm
        self.env = get_environment()
        self.env.credits_stream = None
        self.em = self.env.expression_manager
        self.tm = self.env.type_manager
        self.names = NameMap()
        self.used: set[str] = set()
        self.types: dict[str, Any] = {}
        self.fluents: dict[str, Any] = {}
        self.objects: dict[str, Any] = {}
        # flat_types: one UP type, membership as static fluents (engines without
        # hierarchical typing, e.g. tamer, can then still plan multi-level hierarchies)
        self.flat = flat_types
        self._obj_root: bool | None = None  # computed on first need (_object_has_instances)
        self.member: dict[str, Any] = {}
        self._hierarchy = None  # TypeHierarchy, made on first need (_member_types)
        # objects, facts, fluents and the goal's conjuncts reach UP in one order whatever order
        # the knowledge base was filled in (an engine's ties follow its input's order)
        from plansys.planner.canonical import canonical_order

        self.order = canonical_order(domain)

    # -- names --------------------------------------------------------------
    def _unique(self, name: str, kind: dict[str, str]) -> str:
        cand = name
        i = 1
        while cand in self.used:
            cand = f"{name}_{i}"
            i += 1
        self.used.add(cand)
        kind[cand] = name
        return cand

    # -- declarations -------------------------------------------------------
    def _type(self, name: str):
        if self.flat:
            name = m.OBJECT
            if m.OBJECT not in self.types:
                self.types[m.OBJECT] = self.tm.UserType(self._unique("object", self.names.types))
            return self.types[m.OBJECT]
        if name == m.OBJECT:
            if m.OBJECT not in self.types:
                # Untyped PDDL (or explicit 'object' params): UP needs one user type.
                self.types[m.OBJECT] = self.tm.UserType(self._unique("object", self.names.types))
            return self.types[m.OBJECT]
        if name in self.types:
            return self.types[name]
        decl = self.d.types.get(name)
        if decl is None:
            raise UnsupportedFeature(f"unknown type {name!r}")
        parent = None
        if decl.parent is not None and decl.parent != m.OBJECT:
            parent = self._type(decl.parent)
        elif decl.parent == m.OBJECT and self._object_has_instances():
            parent = self._type(m.OBJECT)
        t = self.tm.UserType(self._unique(name, self.names.types), parent)
        self.types[name] = t
        return t

    def _object_has_instances(self) -> bool:
        """When objects are declared of type 'object' itself, 'object' must be the root type."""
        if self._obj_root is None:
            decls = list(self.d.constants.values()) + list(self.p.objects.values())
            params = (
                [
                    p
                    for a in list(self.d.actions.values()) + list(self.d.durative_actions.values())
                    for p in a.params
                ]
                + [p for pr in self.d.predicates.values() for p in pr.params]
                + [p for fn in self.d.functions.values() for p in fn.params]
            )
            self._obj_root = any(o.type == m.OBJECT for o in decls) or any(
                m.OBJECT in p.types for p in params
            )
        return self._obj_root

    def _param_type(self, p: m.Parameter):
        if self.flat:
            return self._type(m.OBJECT)  # 'either' too: the guard says which types fit
        if len(p.types) != 1:
            raise UnsupportedFeature(
                f"parameter {p.name} has an 'either' type {p.types}; UP has no union types"
            )
        return self._type(p.types[0])

    def _params(self, params: tuple[m.Parameter, ...]) -> dict[str, Any]:
        from collections import OrderedDict

        out = OrderedDict()
        for p in params:
            out[p.name.lstrip("?")] = self._param_type(p)
        return out

    def declare(self) -> Any:
        upm = self.upm
        prob = upm.Problem(self.p.name or "problem", environment=self.env)
        self.prob = prob
        for t in self.d.types:
            if t != m.OBJECT:
                prob._add_user_type(self._type(t))
        if self.flat:
            for t in self.d.types:
                if t != m.OBJECT:
                    f = upm.Fluent(
                        self._unique(f"is_{t}", self.names.fluents),
                        self.tm.BoolType(),
                        self._params((m.Parameter("?x", (m.OBJECT,)),)),
                        self.env,
                    )
                    self.member[t] = f
                    prob.add_fluent(f, default_initial_value=False)
        for name, pr in self.d.predicates.items():
            if name in self.d.derived:
                continue
            f = upm.Fluent(
                self._unique(name, self.names.fluents), self.tm.BoolType(), self._params(pr.params), self.env
            )
            self.fluents[name] = f
            prob.add_fluent(f, default_initial_value=False)
        used = _used_functions(self.d, self.p)
        for name, fn in self.d.functions.items():
            if name not in used:
                # declared but never read or written: leaving it out keeps the problem kind
                # small (aries refuses any real fluent, even an unused one)
                continue
            if fn.type != m.NUMBER:
                raise UnsupportedFeature(f"object-valued function {name} is not supported")
            f = upm.Fluent(
                self._unique(name, self.names.fluents), self.tm.RealType(), self._params(fn.params), self.env
            )
            self.fluents[name] = f
            # PDDL leaves unset fluents undefined; UP needs a value: 0 is the conventional default.
            prob.add_fluent(f, default_initial_value=0)
        objects = sorted(self.p.objects.values(), key=self.order.objects)
        for decl in list(self.d.constants.values()) + objects:
            if decl.name in self.objects:
                continue
            o = upm.Object(self._unique(decl.name, self.names.objects), self._type(decl.type), self.env)
            self.objects[decl.name] = o
            prob.add_object(o)
            if self.flat:
                for t in self._member_types(decl):
                    prob.set_initial_value(self.member[t](o), True)
        return prob

    def _member_types(self, decl: m.ObjectDecl) -> list[str]:
        """Every type an object has: each declared type and all their ancestors (every
        parent, not just the first), ``object`` left out (it needs no guard)."""
        if self._hierarchy is None:
            from plansys.pddl.types import TypeHierarchy

            self._hierarchy = TypeHierarchy(self.d)
        out: list[str] = []
        for t in decl.types:
            for u in (t, *self._hierarchy.ancestors(t)):
                if u != m.OBJECT and u not in out:
                    out.append(u)
        return out

    def guard(self, params: tuple[m.Parameter, ...], scope: dict[str, Any]):
        """Membership conditions of typed parameters (flat mode only; TRUE otherwise)."""
        em = self.em
        if not self.flat:
            return em.TRUE()
        parts = []
        for p in params:
            if m.OBJECT in p.types:
                continue  # every object fits
            for t in p.types:
                if t not in self.member:
                    raise UnsupportedFeature(f"unknown type {t!r}")
            # (either a b): the object has one of the types
            fits = [self.member[t](scope[p.name]) for t in p.types]
            parts.append(fits[0] if len(fits) == 1 else em.Or(*fits))
        return em.And(*parts) if parts else em.TRUE()

    # -- expressions ----------------------------------------------------------
    def term(self, t: m.Term, scope: dict[str, Any]):
        if isinstance(t, m.Variable):
            if t.name not in scope:
                raise UnsupportedFeature(f"free variable {t.name}")
            return scope[t.name]
        if t.name not in self.objects:
            raise UnsupportedFeature(f"unknown object {t.name}")
        return self.em.ObjectExp(self.objects[t.name])

    def num(self, e: m.NumExpr, scope: dict[str, Any]):
        em = self.em
        if isinstance(e, m.Number):
            v = e.value
            return em.Int(int(v)) if float(v).is_integer() else em.Real(_fraction(v))
        if isinstance(e, m.FluentExpr):
            if e.name not in self.fluents:
                raise UnsupportedFeature(f"unknown function {e.name}")
            return self.fluents[e.name](*[self.term(a, scope) for a in e.args])
        if isinstance(e, m.BinaryOp):
            a, b = self.num(e.left, scope), self.num(e.right, scope)
            return {"+": em.Plus, "-": em.Minus, "*": em.Times, "/": em.Div}[e.op](a, b)
        if isinstance(e, m.Negate):
            return em.Minus(em.Int(0), self.num(e.arg, scope))
        if isinstance(e, m.DurationRef):
            if "?duration" not in scope:
                raise UnsupportedFeature(
                    "?duration is only supported when the duration is fixed (= ?duration expr)"
                )
            return scope["?duration"]
        raise UnsupportedFeature(f"numeric expression {e!r} (#t / continuous effects) is not supported")

    def cond(self, f: m.Formula, scope: dict[str, Any]):
        em = self.em
        if isinstance(f, m.Atom):
            if f.predicate in self.d.derived:
                return self.cond(inline_derived(f, self.d), scope)
            if f.predicate not in self.fluents:
                raise UnsupportedFeature(f"unknown predicate {f.predicate}")
            return self.fluents[f.predicate](*[self.term(a, scope) for a in f.args])
        if isinstance(f, m.Equals):
            return em.Equals(self.term(f.left, scope), self.term(f.right, scope))
        if isinstance(f, m.Compare):
            a, b = self.num(f.left, scope), self.num(f.right, scope)
            return {"<": em.LT, "<=": em.LE, "=": em.Equals, ">=": em.GE, ">": em.GT}[f.op](a, b)
        if isinstance(f, m.Not):
            return em.Not(self.cond(f.arg, scope))
        if isinstance(f, m.And):
            return em.And(*[self.cond(a, scope) for a in f.args]) if f.args else em.TRUE()
        if isinstance(f, m.Or):
            return em.Or(*[self.cond(a, scope) for a in f.args]) if f.args else em.FALSE()
        if isinstance(f, m.Imply):
            return em.Implies(self.cond(f.antecedent, scope), self.cond(f.consequent, scope))
        if isinstance(f, (m.Exists, m.Forall)):
            vs = [
                self.upm.Variable(p.name.lstrip("?") + "_q", self._param_type(p), self.env) for p in f.params
            ]
            inner = dict(scope)
            for p, v in zip(f.params, vs):
                inner[p.name] = em.VariableExp(v)
            body = self.cond(f.body, inner)
            g = self.guard(f.params, inner)
            if isinstance(f, m.Exists):
                return em.Exists(body if g.is_true() else em.And(g, body), *vs)
            return em.Forall(body if g.is_true() else em.Implies(g, body), *vs)
        raise UnsupportedFeature(f"formula {f!r}")

    # -- effects --------------------------------------------------------------
    def effects(self, effs, scope, add, condition=None, forall=(), when=None):
        """Flatten effects into ``add(kind, fluent, value, condition, forall)`` calls.

        ``when`` is the time of these effects in a durative action (``"start"``/``"end"``);
        UP evaluates an effect's condition at the effect's time, so a ``when`` condition
        written for the other end of the action cannot be expressed."""
        em = self.em
        cnd = condition if condition is not None else em.TRUE()
        for e in effs:
            if isinstance(e, (m.AddEffect, m.DeleteEffect)):
                if e.atom.predicate not in self.fluents:
                    raise UnsupportedFeature(f"effect on unknown or derived predicate {e.atom.predicate}")
                fl = self.fluents[e.atom.predicate](*[self.term(a, scope) for a in e.atom.args])
                add("assign", fl, em.TRUE() if isinstance(e, m.AddEffect) else em.FALSE(), cnd, forall)
            elif isinstance(e, m.NumericEffect):
                fl = self.num(e.fluent, scope)
                val = self.num(e.value, scope)
                if e.op == "assign":
                    add("assign", fl, val, cnd, forall)
                elif e.op == "increase":
                    add("increase", fl, val, cnd, forall)
                elif e.op == "decrease":
                    add("decrease", fl, val, cnd, forall)
                elif e.op == "scale-up":
                    add("assign", fl, em.Times(fl, val), cnd, forall)
                elif e.op == "scale-down":
                    add("assign", fl, em.Div(fl, val), cnd, forall)
                else:
                    raise UnsupportedFeature(f"numeric effect {e.op}")
            elif isinstance(e, m.ConditionalEffect):
                if e.condition_time is not None and when is not None and e.condition_time != when:
                    raise UnsupportedFeature(
                        f"an at-{when} conditional effect whose condition is evaluated at {e.condition_time} "
                        "cannot be expressed in UP"
                    )
                c = self.cond(e.condition, scope)
                self.effects(
                    e.effects, scope, add, em.And(cnd, c) if condition is not None else c, forall, when
                )
            elif isinstance(e, m.ForallEffect):
                vs = [
                    self.upm.Variable(p.name.lstrip("?") + "_f", self._param_type(p), self.env)
                    for p in e.params
                ]
                inner = dict(scope)
                for p, v in zip(e.params, vs):
                    inner[p.name] = self.em.VariableExp(v)
                g = self.guard(e.params, inner)
                c2 = condition if g.is_true() else (g if condition is None else em.And(condition, g))
                self.effects(e.effects, inner, add, c2, tuple(forall) + tuple(vs), when)
            else:
                raise UnsupportedFeature(f"effect {e!r}")

    # -- actions --------------------------------------------------------------
    def instantaneous(self, a: m.ActionDecl):
        act = self.upm.InstantaneousAction(
            self._unique(a.name, self.names.actions), self._params(a.params), self.env
        )
        scope = {p.name: act.parameter(p.name.lstrip("?")) for p in a.params}
        pre = self.em.And(self.guard(a.params, scope), self.cond(a.precondition, scope)).simplify()
        if not pre.is_true():
            act.add_precondition(pre)

        def add(kind, fl, val, c, fa):
            if kind == "assign":
                act.add_effect(fl, val, c, forall=fa)
            elif kind == "increase":
                act.add_increase_effect(fl, val, c, forall=fa)
            else:
                act.add_decrease_effect(fl, val, c, forall=fa)

        self.effects(a.effects, scope, add)
        self.prob.add_action(act)

    def durative(self, a: m.DurativeActionDecl):
        from unified_planning.model.timing import ClosedTimeInterval, DurationInterval, EndTiming, StartTiming

        act = self.upm.DurativeAction(
            self._unique(a.name, self.names.actions), self._params(a.params), self.env
        )
        scope: dict[str, Any] = {p.name: act.parameter(p.name.lstrip("?")) for p in a.params}
        lower = upper = None
        lopen = ropen = False
        for dc in a.duration:
            if dc.time is not None:
                raise UnsupportedFeature(f"action {a.name}: timed duration constraints are not supported")
            v = self.num(dc.value, scope)
            if dc.op == "=":
                lower = upper = v
                scope["?duration"] = v
            elif dc.op in (">=", ">"):
                lower, lopen = v, dc.op == ">"
            elif dc.op in ("<=", "<"):
                upper, ropen = v, dc.op == "<"
            else:
                raise UnsupportedFeature(f"action {a.name}: duration constraint {dc.op}")
        if lower is None and upper is None:
            raise UnsupportedFeature(f"action {a.name}: no duration constraint")
        if lower is None:
            lower = self.em.Int(0)
        if upper is None:
            raise UnsupportedFeature(f"action {a.name}: unbounded duration (no upper bound) is not supported")
        if lower is upper:
            act.set_fixed_duration(lower)
        else:
            act.set_duration_constraint(DurationInterval(lower, upper, lopen, ropen))
        for k, (timing, f) in enumerate(
            (
                (StartTiming(), a.condition_start),
                (ClosedTimeInterval(StartTiming(), EndTiming()), a.condition_overall),
                (EndTiming(), a.condition_end),
            )
        ):
            c = self.cond(f, scope)
            if k == 0:
                c = self.em.And(self.guard(a.params, scope), c).simplify()
            if not c.is_true():
                act.add_condition(timing, c)
        for when, timing, effs in (
            ("start", StartTiming(), a.effects_start),
            ("end", EndTiming(), a.effects_end),
        ):

            def add(kind, fl, val, c, fa, _t=timing):
                if kind == "assign":
                    act.add_effect(_t, fl, val, c, forall=fa)
                elif kind == "increase":
                    act.add_increase_effect(_t, fl, val, c, forall=fa)
                else:
                    act.add_decrease_effect(_t, fl, val, c, forall=fa)

            self.effects(effs, scope, add, when=when)
        self.prob.add_action(act)

    # -- problem --------------------------------------------------------------
    def initial_and_goal(self):
        from unified_planning.model.timing import GlobalStartTiming

        em, prob = self.em, self.prob
        order = self.order
        for ga in sorted(self.p.init_facts, key=order.facts):
            if ga.predicate not in self.fluents:
                raise UnsupportedFeature(f"init fact on unknown or derived predicate {ga.predicate}")
            prob.set_initial_value(self.fluents[ga.predicate](*[self._obj(x) for x in ga.args]), em.TRUE())
        for key, val in sorted(self.p.init_fluents.items(), key=lambda kv: order.fluents(kv[0])):
            name, *args = key
            if name in self.d.functions and name not in self.fluents:
                continue  # an unused function (see declare)
            if name not in self.fluents:
                raise UnsupportedFeature(f"init value of unknown function {name}")
            prob.set_initial_value(
                self.fluents[name](*[self._obj(x) for x in args]), self.num(m.Number(val), {})
            )
        for tl in sorted(self.p.timed_literals, key=order.timed_literals):
            t = GlobalStartTiming(_fraction(tl.time))

            def add(kind, fl, val, c, fa, _t=t):
                if fa or not c.is_true():
                    raise UnsupportedFeature("timed initial literals with conditions or forall")
                if kind == "assign":
                    prob.add_timed_effect(_t, fl, val)
                elif kind == "increase":
                    prob.add_increase_effect(_t, fl, val)
                else:
                    prob.add_decrease_effect(_t, fl, val)

            self.effects((tl.effect,), {}, add)
        from plansys.planner.canonical import canonical_goal

        g = self.cond(canonical_goal(order, self.p.goal), {})
        if not g.is_true():
            prob.add_goal(g)
        met = self.p.metric
        if met is not None:
            from unified_planning.model.metrics import (
                MaximizeExpressionOnFinalState,
                MinimizeExpressionOnFinalState,
                MinimizeMakespan,
            )

            if met.expr is None:
                if met.direction != "minimize":
                    raise UnsupportedFeature("maximize total-time is not a meaningful metric")
                prob.add_quality_metric(MinimizeMakespan(self.env))
            elif met.uses_total_time:
                raise UnsupportedFeature("metrics mixing total-time with other terms are not supported")
            else:
                e = self.num(met.expr, {})
                cls = (
                    MinimizeExpressionOnFinalState
                    if met.direction == "minimize"
                    else MaximizeExpressionOnFinalState
                )
                prob.add_quality_metric(cls(e, self.env))

    def _obj(self, name: str):
        if name not in self.objects:
            raise UnsupportedFeature(f"unknown object {name}")
        return self.em.ObjectExp(self.objects[name])


def _used_functions(domain: m.Domain, problem: m.Problem) -> set[str]:
    """Names of functions that actions, derived rules, goal, metric or TILs mention."""
    import dataclasses

    out: set[str] = set()

    def walk(x) -> None:
        if isinstance(x, m.FluentExpr):
            out.add(x.name)
            for a in x.args:
                walk(a)
        elif isinstance(x, (tuple, list)):
            for y in x:
                walk(y)
        elif dataclasses.is_dataclass(x) and not isinstance(x, type):
            for f in dataclasses.fields(x):
                if f.name != "loc":
                    walk(getattr(x, f.name))

    walk(tuple(domain.actions.values()))
    walk(tuple(domain.durative_actions.values()))
    walk(tuple(domain.derived.values()))
    walk(problem.goal)
    walk(problem.metric)
    walk(problem.timed_literals)
    return out


def _fraction(v: float):
    from fractions import Fraction

    return Fraction(str(v)) if not float(v).is_integer() else Fraction(int(v))


def precheck(domain: m.Domain, problem: m.Problem) -> str | None:
    """Why :func:`to_up` would refuse this model, found without importing UP (or None).

    Lets the portfolio answer ``unsupported`` at once instead of starting a UP worker
    just to hear it. Covers recursive derived predicates, object-valued functions and
    ``#t`` (``either`` types are converted in the flat form, see :func:`to_up`); :func:`to_up` remains the authority.
    """
    rec = recursive_derived(domain)
    if rec:
        return f"recursive derived predicates {', '.join(rec)} cannot be inlined (UP 1.3 has no axioms)"
    for fn in domain.functions.values():
        if fn.type != m.NUMBER:
            return f"object-valued function {fn.name} is not supported"
    acts = list(domain.actions.values()) + list(domain.durative_actions.values())
    if "TimeRef" in repr(acts):
        return "#t (continuous effects) is not supported"
    return None


def needs_flat_types(domain: m.Domain, problem: m.Problem) -> bool:
    """True when UP's types cannot say what the model's types say.

    UP's user types form a tree (one father each) and a UP object has one type. A type
    declared under two parents (IPC storage) or an object declared with two types (IPC
    temporal-machine-shop) has no faithful tree form; the flat form (static ``is_<type>``
    fluents true for every type an object has, ancestors through every parent) keeps the
    semantics plansys's reader, validator and Kairos give them."""
    if any(t.more_parents for t in domain.types.values()):
        return True
    return any(o.more_types for o in domain.constants.values()) or any(
        o.more_types for o in problem.objects.values()
    )


def to_up(domain: m.Domain, problem: m.Problem, flat_types: bool = False) -> tuple[Any, NameMap]:
    """Build ``(unified_planning.model.Problem, NameMap)`` from our model.

    Raises :class:`UnsupportedFeature` when something cannot be expressed in UP 1.3
    (recursive derived predicates, object fluents, ``#t``, ...).
    ``flat_types=True`` declares a single UP type and expresses the hierarchy with static
    ``is_<type>`` fluents guarding parameters and quantified variables (for engines
    without hierarchical typing); plans are the same in both forms. The flat form is
    also used, whatever ``flat_types`` says, when the model has multiple inheritance or
    multi-typed objects (:func:`needs_flat_types`): a tree of UP types would lose them;
    and for ``either`` types (UP has no union types): ``is_a(x) or is_b(x)``.
    """
    if not flat_types and needs_flat_types(domain, problem):
        flat_types = True
    rec = recursive_derived(domain)
    if rec:
        raise UnsupportedFeature(
            f"recursive derived predicates {', '.join(rec)} cannot be inlined (UP 1.3 has no axioms)"
        )
    from unified_planning.exceptions import UPException

    try:
        return _convert(domain, problem, flat_types)
    except UnsupportedFeature as exc:
        if flat_types or "'either' type" not in str(exc):
            raise
        # UP has no union types; the flat form states (either a b) as is_a(x) or is_b(x)
        return _convert(domain, problem, True)
    except UPException as exc:
        if flat_types:
            raise UnsupportedFeature(f"unified-planning rejects the model: {exc}") from None
        # PDDL planners tolerate e.g. a quantified '?x - object' passed where a subtype is
        # expected; UP's type checker does not. With one flat type it type-checks.
        try:
            return _convert(domain, problem, True)
        except UPException:
            raise UnsupportedFeature(f"unified-planning rejects the model: {exc}") from None


def _convert(domain: m.Domain, problem: m.Problem, flat_types: bool) -> tuple[Any, NameMap]:
    c = _Converter(domain, problem, flat_types)
    c.declare()
    for a in domain.actions.values():
        c.instantaneous(a)
    for a in domain.durative_actions.values():
        c.durative(a)
    c.initial_and_goal()
    return c.prob, c.names


def from_up_plan(up_plan: Any, names: NameMap):
    """Our :class:`~plansys.planner.plan.Plan` from a UP sequential or time-triggered plan.

    Sequential plans get start times 0, 1, 2, ... (the convention of ``parse_plan_text``).
    """
    from unified_planning.plans import SequentialPlan, TimeTriggeredPlan

    from plansys.planner.plan import Plan, PlanItem

    items: list[PlanItem] = []
    if isinstance(up_plan, SequentialPlan):
        for i, ai in enumerate(up_plan.actions):
            items.append(
                PlanItem(
                    start=float(i), name=names.action(ai.action.name), args=_args(ai, names), duration=0.0
                )
            )
    elif isinstance(up_plan, TimeTriggeredPlan):
        for start, ai, dur in up_plan.timed_actions:
            items.append(
                PlanItem(
                    start=float(start),
                    name=names.action(ai.action.name),
                    args=_args(ai, names),
                    duration=float(dur) if dur is not None else 0.0,
                )
            )
    else:
        raise UnsupportedFeature(f"plan kind {type(up_plan).__name__} is not supported")
    items.sort(key=lambda it: it.start)
    return Plan(items=items)


def _args(ai, names: NameMap) -> list[str]:
    return [names.obj(p.object().name) for p in ai.actual_parameters]


def exact_fraction(x: float):
    """The simplest fraction whose nearest float is ``x`` (``10/3`` for 3.3333333333333335).

    Why: UP's validators compute durations as exact fractions (``distance / speed`` is
    ``Fraction(10, 3)``); the float a planner or a plan file gives is only the nearest
    double, so ``Fraction(x)`` never equals it, and rounding (to 6 decimals) does not
    either. A plan rounded before it reached us stays rounded (3.333333 -> 3333333/10^6)."""
    from fractions import Fraction

    exact = Fraction(x)
    for limit in (10, 1_000, 100_000, 10_000_000, 1_000_000_000):
        f = exact.limit_denominator(limit)
        if float(f) == x:
            return f
    return exact


def to_up_plan(plan, up_problem: Any, names: NameMap, temporal: bool):
    """Our Plan as a UP plan over ``up_problem`` (for UP's validators)."""

    from unified_planning.plans import ActionInstance, SequentialPlan, TimeTriggeredPlan

    rev_a = {ours: up for up, ours in names.actions.items()}
    rev_o = {ours: up for up, ours in names.objects.items()}
    ais = []
    for it in plan.items:
        try:
            act = up_problem.action(rev_a.get(it.name, it.name))
            objs = [up_problem.object(rev_o.get(x, x)) for x in it.args]
        except Exception as exc:  # UP raises UPValueError for unknown names
            raise UnsupportedFeature(
                f"plan mentions unknown action or object in {it.signature()}: {exc}"
            ) from None
        ais.append((it, ActionInstance(act, objs)))
    if not temporal:
        return SequentialPlan([ai for _, ai in ais], up_problem.environment)
    return TimeTriggeredPlan(
        [
            (
                exact_fraction(it.start),
                ai,
                exact_fraction(it.duration) if hasattr(ai.action, "duration") else None,
            )
            for it, ai in ais
        ],
        up_problem.environment,
    )
