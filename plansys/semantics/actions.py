"""Compiled actions of a domain and their ground views (the semantics of one action).

Why in the semantics and not in the domain expert: the plan validator, the knowledge
base and the executor all need the same compiled view of an action (conditions split by
time, effects, duration constraints); the validator must not depend on the experts
(they build on the semantics), so the compiled view lives here and
:class:`~plansys.domain_expert.DomainExpert` only caches and serves it.

An instantaneous ``(:action ...)`` is exposed uniformly as a durative action of
duration 0: its precondition is ``at_start``, its effects are ``effects_end`` (they come
when it ends: at the same instant in a plan, when its executor succeeds in execution);
``over_all`` and ``at_end`` are true, ``effects_start`` is empty.

Standard library only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from plansys.errors import PDDLSemanticError
from plansys.pddl.argument_types import first_argument_mismatch
from plansys.pddl.model import TRUE, ActionDecl, Domain, DurativeActionDecl, Formula
from plansys.semantics.derived import DerivedPredicates
from plansys.semantics.effects import Changes, EffectProgram, compile_effects
from plansys.semantics.evaluator import Condition, EvaluationError, compile_condition, compile_expression
from plansys.semantics.grounding import expr_text, substitute
from plansys.semantics.state import State, Universe

__all__ = [
    "ActionLibrary",
    "CompiledAction",
    "GroundAction",
    "GroundCondition",
    "GroundEffects",
    "SetView",
    "type_parents_of",
]


def type_parents_of(domain: Domain) -> dict[str, tuple[str, ...]]:
    """Each declared type -> its direct parents (several under multiple inheritance)."""
    return {t: decl.parents for t, decl in domain.types.items()}


class GroundCondition:
    """One condition of a ground action: ``holds(state, duration=None)``,
    ``explain(state, duration=None)``, ``formula`` (the ground model formula),
    ``lifted`` (the action's formula), ``text`` (ground PDDL), ``literals()``."""

    __slots__ = ("condition", "args", "universe", "_text", "_formula")

    def __init__(self, condition: Condition, args: tuple[str, ...], universe: Universe | None) -> None:
        self.condition = condition
        self.args = args
        self.universe = universe
        self._text: str | None = None
        self._formula: Formula | None = None

    def holds(self, state: State, duration: float | None = None) -> bool:
        return self.condition.holds(state, self.args, duration)

    def explain(self, state: State, duration: float | None = None) -> str | None:
        return self.condition.explain(state, self.args, duration)

    @property
    def lifted(self) -> Formula:
        return self.condition.formula

    @property
    def formula(self) -> Formula:
        if self._formula is None:
            self._formula = substitute(
                self.condition.formula, dict(zip(self.condition.param_names, self.args))
            )
        return self._formula

    @property
    def text(self) -> str:
        if self._text is None:
            self._text = self.condition.text(self.args)
        return self._text

    def is_trivial(self) -> bool:
        """True for the empty ``(and)``."""
        return self.condition.formula == TRUE

    def literals(self) -> list[tuple[tuple, bool]]:
        """Ground atoms read, as ``(fact_key, polarity)``: ``(("robot_at","r2d2","k"), True)``
        means the fact must be present, ``False`` absent (negation normal form, so
        ``(not (and a b))`` yields ``(a, False), (b, False)``). Quantifiers are expanded
        over the universe's current objects. Numeric reads: :meth:`fluents_read`."""
        return self.condition.literals(self.args, self.universe)

    def fluents_read(self) -> list[tuple]:
        return self.condition.fluents_read(self.args, self.universe)

    def __repr__(self) -> str:
        return f"GroundCondition({self.text})"


class GroundEffects:
    """Effects of a ground action at one time: ``changes(state, duration=None,
    start_state=None)`` plus static ``adds()``, ``deletes()``, ``fluents_written()``."""

    __slots__ = ("program", "args", "universe")

    def __init__(self, program: EffectProgram, args: tuple[str, ...], universe: Universe | None) -> None:
        self.program = program
        self.args = args
        self.universe = universe

    def changes(
        self, state: State, duration: float | None = None, start_state: State | None = None
    ) -> Changes:
        return self.program.changes(state, self.args, duration, start_state)

    def adds(self) -> list[tuple]:
        return self.program.adds(self.args, self.universe)

    def deletes(self) -> list[tuple]:
        return self.program.deletes(self.args, self.universe)

    def fluents_written(self) -> list[tuple]:
        return self.program.fluents_written(self.args, self.universe)

    def is_empty(self) -> bool:
        return self.program.is_empty()


class SetView:
    """A plain-STRIPS ground action as frozen sets (see :meth:`GroundAction.set_view`).

    Why: validating a long plan is mostly checking and applying a handful of facts per
    happening; set operations (``pos <= facts``, ``facts.isdisjoint(neg)``) do it in C, on
    sets built once per grounding and shared by every plan that uses it. Each condition is
    ``(pos, neg)``; a phase's :class:`~plansys.semantics.effects.Changes`, which only the
    general path needs, is built when asked for."""

    __slots__ = ("over_all", "start_phase", "end_phase", "instant_phase", "fixed_duration", "masks")

    def __init__(
        self,
        at_start: tuple[frozenset, frozenset],
        over_all: tuple[frozenset, frozenset],
        at_end: tuple[frozenset, frozenset],
        start_effects: tuple[frozenset, frozenset],
        end_effects: tuple[frozenset, frozenset],
        fixed_duration: float | None = None,
        instant: bool = False,
    ) -> None:
        """Conditions as ``(pos, neg)``, effects as ``(adds, deletes)``; ``instant``: the view
        of an instantaneous action (its precondition is ``at_start``, its effects are
        ``end_effects``, as :class:`GroundAction` has them). Only what the walk
        reads is kept (a long plan's first validation keeps one per step, and every object
        kept is one more for the garbage collector to walk); the rest is derived on use."""
        self.over_all = over_all
        # each phase, as the validator walks it: (facts that must hold, facts that must not,
        # facts it removes, facts it adds, facts it writes); a delete and an add of one atom
        # leave it true (Changes.apply), so an added atom is never among the removed
        self.start_phase = (*at_start, *_apply_sets(*start_effects))
        self.end_phase = (*at_end, *_apply_sets(*end_effects))
        # an instantaneous action is one happening: its precondition checked, then its effects
        # (its end's) applied; None for a durative action (two happenings)
        self.instant_phase = (*at_start, *self.end_phase[2:]) if instant else None
        # the value of the action's only duration constraint when it is (= ?duration NUMBER)
        self.fixed_duration = fixed_duration
        # the same as bit masks, made by the validator's bit walk (plansys.semantics.bit_walk)
        self.masks: tuple | None = None

    @property
    def at_start(self) -> tuple[frozenset, frozenset]:
        return self.start_phase[0], self.start_phase[1]

    @property
    def at_end(self) -> tuple[frozenset, frozenset]:
        return self.end_phase[0], self.end_phase[1]

    @property
    def start_changes(self) -> Changes:
        return _phase_changes(self.start_phase)

    @property
    def end_changes(self) -> Changes:
        return _phase_changes(self.end_phase)


_EMPTY: frozenset = frozenset()


def _apply_sets(adds: frozenset, deletes: frozenset) -> tuple[frozenset, frozenset, frozenset]:
    """(removed, added, written) of a phase's adds and deletes, sharing the sets it can."""
    adds = frozenset(adds) if adds else _EMPTY
    deletes = frozenset(deletes) if deletes else _EMPTY
    removes = deletes - adds if adds and deletes else deletes
    written = adds | deletes if adds and deletes else (adds or deletes)
    return removes or _EMPTY, adds, written or _EMPTY


def _phase_changes(phase: tuple) -> Changes:
    """A phase's effects as a :class:`Changes`: its adds, and as deletes its writes that are
    not adds (an atom both deleted and added ends up true either way, see Changes.apply)."""
    adds, written = phase[3], phase[4]
    return Changes(set(adds), set(written - adds), {}, {})


def _fixed_duration(c: CompiledAction) -> float | None:
    from plansys.pddl.model import Number

    if len(c.durations) != 1:
        return None
    constraint = c.durations[0][0]
    if constraint.op != "=" or constraint.time is not None or not isinstance(constraint.value, Number):
        return None
    return float(constraint.value.value)


GROUND_MEMO_SIZE = 16384  # ground actions memoised per action library (up to ~6 KB each, with their views)


class _NotPlain(Exception):
    """A lifted action is not plain STRIPS: no set template."""


def _set_maker(
    c: CompiledAction, derived: DerivedPredicates | None
) -> Callable[[tuple], tuple | None] | None:
    """A function of a grounding's arguments giving its set view's parts, generated once per
    lifted action, or None when the action is not plain STRIPS as written.

    Why: grounding every condition's formula and walking it (how set views were first built) was
    ~35 us per condition, most of validating a long plan of new groundings (patrol at
    2,000 objects: 0.7 s of 1.2 s for 5,078 actions); the generated function builds the
    same fact tuples directly. It returns ``(at_start, over_all, at_end, start (adds,
    deletes), end (adds, deletes))``, or None for a grounding whose object (in)equality
    never holds (the general path says why)."""
    from plansys.pddl.model import AddEffect, And, Atom, DeleteEffect, Equals, Not, ObjectRef, Variable

    decl = c.decl
    if c.durative:
        conds = (decl.condition_start, decl.condition_overall, decl.condition_end)
        effs = (decl.effects_start, decl.effects_end)
    else:
        conds, effs = (decl.precondition, TRUE, TRUE), ((), decl.effects)  # effects at its end
    index = {p: i for i, p in enumerate(c.params)}

    def term(t) -> str:
        if type(t) is Variable and t.name in index:
            return f"a[{index[t.name]}]"
        if type(t) is ObjectRef:
            return repr(t.name)
        raise _NotPlain

    def key(atom) -> str:
        if derived is not None and derived.is_derived(atom.predicate):
            raise _NotPlain
        return "(" + repr(atom.predicate) + "".join(", " + term(x) for x in atom.args) + ",)"

    def fs(keys: list[str]) -> str:
        return "frozenset((" + "".join(k + ", " for k in keys) + "))" if keys else "_E"

    checks: list[str] = []
    parts: list[str] = []
    try:
        for cond in conds:
            pos: list[str] = []
            neg: list[str] = []
            todo = [cond]
            while todo:
                f = todo.pop()
                if isinstance(f, And):
                    todo.extend(f.args)
                    continue
                want = True
                if isinstance(f, Not):
                    f, want = f.arg, False
                if isinstance(f, Equals):
                    checks.append(f"({term(f.left)} {'==' if want else '!='} {term(f.right)})")
                elif isinstance(f, Atom):
                    (pos if want else neg).append(key(f))
                else:
                    raise _NotPlain
            parts.append(f"({fs(pos)}, {fs(neg)})")
        for eff in effs:
            adds = [key(e.atom) for e in eff if isinstance(e, AddEffect)]
            dels = [key(e.atom) for e in eff if isinstance(e, DeleteEffect)]
            if len(adds) + len(dels) != len(eff):
                raise _NotPlain
            parts.append(f"({fs(adds)}, {fs(dels)})")
    except _NotPlain:
        return None
    body = "(" + ", ".join(parts) + ")"
    if checks:
        body = f"{body} if {' and '.join(checks)} else None"
    return eval(compile(f"lambda a: {body}", "<plansys-set-view>", "eval"), {"_E": _EMPTY})  # noqa: S307


def _set_view(ga: GroundAction) -> SetView | None:
    c = ga._c
    maker = c.set_maker()
    made = None if maker is None else maker(ga.args)
    return None if made is None else SetView(*made, c.fixed_duration, instant=not c.durative)


class CompiledAction:
    """Per-action compiled pieces (shared by all groundings): conditions, effects and the
    duration constraints as ``(constraint, value_fn)`` pairs (see
    :func:`~plansys.semantics.evaluator.compile_expression`)."""

    __slots__ = (
        "decl",
        "durative",
        "params",
        "at_start",
        "over_all",
        "at_end",
        "eff_start",
        "eff_end",
        "durations",
        "param_types",
        "_derived",
        "_set_maker",
        "fixed_duration",
    )

    def __init__(self, decl: ActionDecl | DurativeActionDecl, universe: Universe | None, derived) -> None:
        self.decl = decl
        self.durative = isinstance(decl, DurativeActionDecl)
        self.params = tuple(p.name for p in decl.params)
        self.param_types = tuple(tuple(p.types) for p in decl.params)
        self._derived = derived
        self._set_maker: Any = False  # not made yet
        cc = lambda f: compile_condition(f, self.params, universe, derived)  # noqa: E731
        ce = lambda e: compile_effects(e, self.params, universe, derived)  # noqa: E731
        if self.durative:
            self.at_start, self.over_all, self.at_end = (
                cc(decl.condition_start),
                cc(decl.condition_overall),
                cc(decl.condition_end),
            )
            self.eff_start, self.eff_end = ce(decl.effects_start), ce(decl.effects_end)
            self.durations = [(c, compile_expression(c.value, self.params)) for c in decl.duration]
        else:
            self.at_start, self.over_all, self.at_end = cc(decl.precondition), cc(TRUE), cc(TRUE)
            self.eff_start, self.eff_end = ce(()), ce(decl.effects)  # its effects come when it ends
            self.durations = []
        # the value of the only duration constraint when it is (= ?duration NUMBER), else None
        self.fixed_duration = _fixed_duration(self)

    def set_maker(self) -> Callable[[tuple], tuple | None] | None:
        """The generated builder of this action's set views (:func:`_set_maker`), made on
        first use; None when the action is not plain STRIPS."""
        if self._set_maker is False:
            self._set_maker = _set_maker(self, self._derived)
        return self._set_maker


class GroundAction:
    """An action bound to arguments.

    ``at_start`` / ``over_all`` / ``at_end`` are :class:`GroundCondition`;
    ``effects_start`` / ``effects_end`` are :class:`GroundEffects`;
    ``duration(state)`` evaluates the duration constraint (see there);
    ``duration_constraints`` lists ``(op, ground_value_text)``.
    """

    __slots__ = (
        "name",
        "args",
        "decl",
        "durative",
        "at_start",
        "over_all",
        "at_end",
        "effects_start",
        "effects_end",
        "_c",
        "_sets",
    )

    def __init__(self, compiled: CompiledAction, args: tuple[str, ...], universe: Universe | None) -> None:
        self._c = compiled
        self.decl = compiled.decl
        self.name = compiled.decl.name
        self.args = args
        self.durative = compiled.durative
        self.at_start = GroundCondition(compiled.at_start, args, universe)
        self.over_all = GroundCondition(compiled.over_all, args, universe)
        self.at_end = GroundCondition(compiled.at_end, args, universe)
        self.effects_start = GroundEffects(compiled.eff_start, args, universe)
        self.effects_end = GroundEffects(compiled.eff_end, args, universe)
        self._sets: SetView | None | bool = False  # not computed yet

    def set_view(self) -> SetView | None:
        """The action as sets of ground facts when it is plain STRIPS (conditions: conjunctions
        of facts, negated facts and object equalities; effects: adds and deletes), else None.
        Computed once per grounding; what the validator's fast path uses."""
        if self._sets is False:
            self._sets = _set_view(self)
        return self._sets  # type: ignore[return-value]

    @property
    def signature(self) -> str:
        return "(" + " ".join([self.name, *self.args]) + ")"

    @property
    def duration_constraints(self) -> list[tuple[str, str]]:
        binding = dict(zip(self._c.params, self.args))
        return [(c.op, expr_text(c.value, binding)) for c, _ in self._c.durations]

    def duration_bounds(self, state: State) -> tuple[float, bool, float, bool]:
        """``(low, low_strict, high, high_strict)`` from the constraints evaluated in
        ``state`` (``low`` starts at 0, ``high`` at infinity). Raises
        :class:`~plansys.errors.PDDLSemanticError` when a constraint cannot be evaluated."""
        lo, lo_s, hi, hi_s = 0.0, False, float("inf"), False
        for c, fn in self._c.durations:
            try:
                v = float(fn(state, self.args, None))
            except EvaluationError as err:
                raise PDDLSemanticError(f"duration of {self.signature} cannot be computed: {err}") from None
            if c.op in ("=", ">=", ">"):
                if v > lo or (v == lo and c.op == ">"):
                    lo, lo_s = v, c.op == ">"
            if c.op in ("=", "<=", "<"):
                if v < hi or (v == hi and c.op == "<"):
                    hi, hi_s = v, c.op == "<"
        return lo, lo_s, hi, hi_s

    def duration(self, state: State) -> float:
        """The duration to use: the ``=`` value when there is one; otherwise the lower
        bound (for a strict ``>`` bound, the point 0.001 above it, or the midpoint when the
        interval is narrower); with only upper bounds, the upper bound itself (or just
        below a strict one). 0 for instantaneous actions."""
        if not self.durative:
            return 0.0
        lo, lo_s, hi, hi_s = self.duration_bounds(state)
        if hi == float("inf"):
            return lo + 0.001 if lo_s else lo
        if not any(c.op in (">=", ">", "=") for c, _ in self._c.durations):
            return hi - min(0.001, hi / 2) if hi_s else hi
        if not lo_s:
            return lo
        return min(lo + 0.001, (lo + hi) / 2)

    def duration_violation(self, state: State, d: float, tol: float = 1e-6) -> str | None:
        """``None`` if duration ``d`` satisfies every constraint in ``state``, else the
        first violated constraint as ground PDDL text."""
        for c, fn in self._c.durations:
            try:
                v = float(fn(state, self.args, None))
            except EvaluationError as err:
                return f"(duration constraint: {err})"
            op = c.op  # checked once per start of every durative action a validated plan has
            if op == "=":
                ok = abs(d - v) <= tol
            elif op == "<=":
                ok = d <= v + tol
            elif op == ">=":
                ok = d >= v - tol
            else:
                ok = d < v if op == "<" else d > v
            if not ok:
                binding = dict(zip(self._c.params, self.args))
                return f"({op} ?duration {expr_text(c.value, binding)}) (= {v:g})"
        return None

    def __repr__(self) -> str:
        return f"GroundAction{self.signature}"


class ActionLibrary:
    """The compiled actions of one domain, compiled on first use and grounded on demand.

    ``universe`` holds at least the domain constants (the fallback object table of
    quantifiers); ``ground`` checks arity and argument types against the universe it is
    given (a knowledge base's objects) and memoises per universe version.
    """

    def __init__(self, domain: Domain, universe: Universe | None = None, derived=None) -> None:
        self.domain = domain
        if universe is None:
            universe = Universe(
                type_parents_of(domain), {c.name: c.type_key for c in domain.constants.values()}
            )
        self.universe = universe
        if derived is None and domain.derived:
            derived = DerivedPredicates(domain.derived, universe)
        self.derived = derived
        self._compiled: dict[str, CompiledAction] = {}
        self._grounded: dict[tuple, GroundAction] = {}
        # compiled formulas (goals) by formula: compiling generates and compiles Python source,
        # ~0.1 ms per literal, the largest part of validating a short plan for a fixed goal
        self._conditions: dict[tuple, Condition] = {}

    def decl(self, name: str) -> ActionDecl | DurativeActionDecl:
        """The declaration (case-insensitive); :class:`PDDLSemanticError` if unknown."""
        n = name.lower()
        d = self.domain
        decl = d.actions.get(n) or d.durative_actions.get(n)
        if decl is None:
            known = ", ".join(sorted([*d.actions, *d.durative_actions])) or "none"
            raise PDDLSemanticError(f"unknown action '{name}' in domain {d.name} (actions: {known})")
        return decl

    def compiled(self, name: str) -> CompiledAction:
        n = name.lower()
        c = self._compiled.get(n)
        if c is None:
            c = CompiledAction(self.decl(n), self.universe, self.derived)
            self._compiled[n] = c
        return c

    def ground(self, name: str, args: Iterable[str], universe: Universe) -> GroundAction:
        """Bind ``args`` to the action's parameters after checking arity and types."""
        args = tuple(map(str.lower, args))
        memo = (name, args, id(universe), universe.version)
        hit = self._grounded.get(memo)
        if hit is not None and hit.at_start.universe is universe:
            return hit
        ga = GroundAction(self._checked(name, args, universe), args, universe)
        # a bounded memo (grounding is cheap, just not free), big enough for the plans plansys
        # validates again and again (anytime, rescheduling): at 4,096 a 5,078-action plan
        # was grounded afresh by every validation (0.25 s each instead of 0.1 s)
        if len(self._grounded) > GROUND_MEMO_SIZE:
            self._grounded.clear()
        self._grounded[memo] = ga
        return ga

    def checked(self, name: str, args: Iterable[str], universe: Universe) -> CompiledAction:
        """The compiled action ``(name args)`` would ground from, after the checks
        :meth:`ground` makes (raising the same errors), without grounding it: for a caller
        that grounds each step later and only needs to know now that it will."""
        return self._checked(name, tuple(map(str.lower, args)), universe)

    def _checked(self, name: str, args: tuple[str, ...], universe: Universe) -> CompiledAction:
        c = self.compiled(name)
        if len(args) != len(c.params):
            raise PDDLSemanticError(
                f"action {c.decl.name} takes {len(c.params)} argument(s) ({' '.join(c.params) or 'none'}), got {len(args)}: "
                f"({' '.join([c.decl.name, *args])})"
            )
        bad = first_argument_mismatch(args, c.param_types, universe.type_of, universe.matches)
        if bad is not None:
            raise PDDLSemanticError(
                f"{bad.reason()} for parameter {c.params[bad.index]} of action {c.decl.name}"
            )
        return c

    def forget_ground(self) -> None:
        """Drop the memo of ground actions (with their set views: up to ~30 MB when full),
        for a caller done validating a long plan."""
        self._grounded.clear()

    def ground_each(
        self, calls: Iterable[tuple[str, Sequence[str]]], universe: Universe
    ) -> Iterator[GroundAction]:
        """:meth:`ground` of each ``(name, args)`` in turn (a failing call raises when reached).

        Why: a validated plan grounds every step, nearly always a memo hit; looking the memo
        up here saves two calls and a lower-casing per step (the memo lookups were ~0.4 ms
        of a 237-action plan's 1.9 ms validation, profiled). Names and arguments not already
        in lower case simply miss the memo and go through :meth:`ground`."""
        memo_get = self._grounded.get
        uid, version = id(universe), universe.version
        for name, args in calls:
            hit = memo_get((name, tuple(args), uid, version))
            yield (
                hit
                if hit is not None and hit.at_start.universe is universe
                else self.ground(name, args, universe)
            )

    def compile(self, formula: Formula, param_names: Iterable[str] = ()) -> Condition:
        """Compile any formula (e.g. a goal) with this domain's derived predicates."""
        key = (formula, tuple(param_names))
        try:
            got = self._conditions.get(key)
        except TypeError:  # an unhashable formula (not from the reader): compile it each time
            return compile_condition(formula, key[1], self.universe, self.derived)
        if got is None:
            got = compile_condition(formula, key[1], self.universe, self.derived)
            if len(self._conditions) > 256:  # bounded: a knowledge base's goals change over time
                self._conditions.clear()
            self._conditions[key] = got
        return got
