"""Compile effect lists once; compute their changes against the state *before* them.

PDDL (and unified-planning's simulator and validators) evaluate every right-hand side
and every ``when`` condition in the state before the action's effects; only then are
the changes applied. So :meth:`EffectProgram.changes` returns a :class:`Changes`
(adds, deletes, new fluent values) and :meth:`Changes.apply` performs it: deletes first,
then adds, so an action that deletes and adds the same atom leaves it *true* (UP's
"add-after-delete" rule in ``SequentialSimulator._evaluate_effect`` and the
time-triggered validator). Numeric effects follow UP too: several ``increase`` /
``decrease`` of one fluent accumulate; two ``assign`` with different values, or an
``assign`` mixed with an ``increase`` on one fluent, are a conflict
(:class:`ConflictingEffectsError`). Reading an undefined fluent or dividing by zero in
an effect is an :class:`EffectError` (UP raises as well). ``scale-up`` / ``scale-down``
multiply / divide (UP's PDDL reader turns them into an assignment; we count them as one).

Standard library only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from itertools import product

from plansys.errors import PlansysError
from plansys.pddl.model import (
    AddEffect,
    ConditionalEffect,
    DeleteEffect,
    Effect,
    ForallEffect,
    NumericEffect,
)
from plansys.semantics.evaluator import (
    EvaluationError,
    _div,
    _dur,
    _read_fluent,
    _Scope,
    compile_condition,
    expr_src,
    key_src,
)
from plansys.semantics.state import State, Universe


class EffectError(PlansysError):
    """An effect could not be computed (undefined fluent, division by zero, no duration)."""


class ConflictingEffectsError(EffectError):
    """Two effects give one fact or fluent different values at the same moment."""


@dataclass(slots=True)
class Changes:
    """What a set of effects does: ``adds``, ``deletes`` (applied first), and
    ``fluents`` (new absolute values). ``increments`` holds, for fluents changed only by
    ``increase``/``decrease``, the summed delta: simultaneous increments from different
    actions accumulate when merged (UP's validator does the same)."""

    adds: set = field(default_factory=set)
    deletes: set = field(default_factory=set)
    fluents: dict = field(default_factory=dict)
    increments: dict = field(default_factory=dict)

    def is_empty(self) -> bool:
        return not (self.adds or self.deletes or self.fluents)

    def apply(self, state: State) -> None:
        """Apply to ``state`` in place: deletes, then adds, then fluent values."""
        adds = self.adds
        for k in self.deletes:
            if k not in adds:
                state.remove_fact(k)
        for k in adds:
            state.add_fact(k)
        for k, v in self.fluents.items():
            state.set_fluent(k, v)

    def net(self, state: State) -> Changes:
        """Only what really changes ``state`` (facts already true/false, equal values dropped)."""
        return Changes(
            adds={k for k in self.adds if k not in state.facts},
            deletes={k for k in self.deletes if k in state.facts and k not in self.adds},
            fluents={k: v for k, v in self.fluents.items() if state.fluents.get(k) != v},
            increments={},
        )

    def merge(self, other: Changes, base: State) -> Changes:
        """Combine two *simultaneous* change sets of different sources (two actions' happenings at one
        time), as UP's time-triggered validator does: writing the same fact twice, or
        assigning the same fluent twice, is a conflict; increments of one fluent add up
        (both were computed from ``base``)."""
        out = Changes(set(self.adds), set(self.deletes), dict(self.fluents), dict(self.increments))
        facts_here = self.adds | self.deletes
        for k in other.adds | other.deletes:
            if k in facts_here:
                raise ConflictingEffectsError(f"two simultaneous effects change ({' '.join(k)})")
        out.adds |= other.adds
        out.deletes |= other.deletes
        for k, v in other.fluents.items():
            if k not in out.fluents:
                out.fluents[k] = v
                if k in other.increments:
                    out.increments[k] = other.increments[k]
                continue
            if k in out.increments and k in other.increments:
                delta = out.increments[k] + other.increments[k]
                out.increments[k] = delta
                out.fluents[k] = base.fluents[k] + delta
            else:
                raise ConflictingEffectsError(f"two simultaneous effects assign ({' '.join(k)})")
        return out


class _Item:
    __slots__ = ("kind", "key", "op", "value", "cond", "cond_time", "children", "types")

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.key: Callable | None = None
        self.op = ""
        self.value: Callable | None = None
        self.cond = None
        self.cond_time: str | None = None
        self.children: list[_Item] = []
        self.types: tuple[tuple[str, ...], ...] = ()


_NS = {"_f": _read_fluent, "_div": _div, "_dur": _dur}


def _lambda(args: str, src: str) -> Callable:
    return eval(compile(f"lambda {args}: {src}", "<plansys-effect>", "eval"), dict(_NS))  # noqa: S307


def _names_by_index(scope: _Scope) -> tuple[str, ...]:
    names = [""] * scope.size
    for n, i in scope.index.items():
        names[i] = n
    return tuple(n or f"?_shadowed{i}" for i, n in enumerate(names))


def _reads_start(items) -> bool:
    return any(
        (it.kind == "when" and it.cond_time == "start") or _reads_start(it.children or ()) for it in items
    )


class EffectProgram:
    """Compiled effects over parameters ``param_names``.

    ``changes(state, args, duration=None, start_state=None)`` -> :class:`Changes`;
    ``start_state`` is the state at the action's start, used by at-end ``when``
    conditions written ``(when (at start c) ...)``. Static views for causal analysis:
    ``adds(args)``, ``deletes(args)``, ``fluents_written(args)`` (``forall`` expanded
    over the universe, conditional effects included as *possible* changes).
    """

    def __init__(
        self,
        effects: tuple[Effect, ...],
        param_names: tuple[str, ...],
        universe: Universe | None,
        derived=None,
    ) -> None:
        self.effects = tuple(effects)
        self.param_names = param_names
        self.universe = universe
        self._derived = derived
        self._items = [self._compile(e, _Scope(param_names)) for e in self.effects]
        #: does ``changes`` read ``start_state`` (an at-end ``(when (at start c) ...)``)?
        self.reads_start_state = _reads_start(self._items)

    def _compile(self, e: Effect, scope: _Scope) -> _Item:
        if isinstance(e, (AddEffect, DeleteEffect)):
            it = _Item("add" if isinstance(e, AddEffect) else "del")
            it.key = _lambda("e", key_src(e.atom.predicate, e.atom.args, scope))
            return it
        if isinstance(e, NumericEffect):
            it = _Item("num")
            it.op = e.op
            it.key = _lambda("e", key_src(e.fluent.name, e.fluent.args, scope))
            it.value = _lambda("s, e, d", expr_src(e.value, scope))
            return it
        if isinstance(e, ConditionalEffect):
            it = _Item("when")
            it.cond = compile_condition(e.condition, _names_by_index(scope), self.universe, self._derived)
            it.cond_time = e.condition_time
            it.children = [self._compile(c, scope) for c in e.effects]
            return it
        if isinstance(e, ForallEffect):
            it = _Item("forall")
            it.types = tuple(tuple(p.types) for p in e.params)
            inner = scope.extend(p.name for p in e.params)
            it.children = [self._compile(c, inner) for c in e.effects]
            return it
        raise TypeError(f"not an effect: {e!r}")

    # -- dynamic ---------------------------------------------------------------
    def changes(
        self, state: State, args: tuple = (), duration: float | None = None, start_state: State | None = None
    ) -> Changes:
        ch = Changes()
        assigned: set = set()
        try:
            self._run(self._items, state, tuple(args), duration, start_state, ch, assigned)
        except EvaluationError as err:
            raise EffectError(f"cannot compute effect: {err}") from None
        return ch

    def _objects(self, state: State, types) -> list[tuple[str, ...]]:
        u = state.universe if state.universe is not None else self.universe
        return [u.objects_of_type(t) if u is not None else () for t in types]

    def _run(self, items, s: State, env: tuple, d, start_state, ch: Changes, assigned: set) -> None:
        for it in items:
            kind = it.kind
            if kind == "add":
                ch.adds.add(it.key(env))
            elif kind == "del":
                ch.deletes.add(it.key(env))
            elif kind == "num":
                self._numeric(it, s, env, d, ch, assigned)
            elif kind == "when":
                where = start_state if (it.cond_time == "start" and start_state is not None) else s
                if it.cond.holds(where, env, d):
                    self._run(it.children, s, env, d, start_state, ch, assigned)
            else:  # forall
                for combo in product(*self._objects(s, it.types)):
                    self._run(it.children, s, env + combo, d, start_state, ch, assigned)

    @staticmethod
    def _numeric(it: _Item, s: State, env: tuple, d, ch: Changes, assigned: set) -> None:
        key = it.key(env)
        v = float(it.value(s, env, d))
        op = it.op
        if op == "assign":
            if key in assigned:
                if ch.fluents[key] != v:
                    raise ConflictingEffectsError(
                        f"({' '.join(key)}) is assigned two different values by one action"
                    )
                return
            if key in ch.increments:
                raise ConflictingEffectsError(
                    f"({' '.join(key)}) is both assigned and increased/decreased by one action"
                )
            assigned.add(key)
            ch.fluents[key] = v
            return
        if key in assigned:
            raise ConflictingEffectsError(
                f"({' '.join(key)}) is both assigned and increased/decreased by one action"
            )
        cur = ch.fluents[key] if key in ch.fluents else s.fluents.get(key)
        if cur is None:
            raise EvaluationError("(" + " ".join(key) + ") is undefined")
        if op == "increase":
            ch.fluents[key] = cur + v
            ch.increments[key] = ch.increments.get(key, 0.0) + v
        elif op == "decrease":
            ch.fluents[key] = cur - v
            ch.increments[key] = ch.increments.get(key, 0.0) - v
        elif op in ("scale-up", "scale-down"):
            if key in ch.increments:
                raise ConflictingEffectsError(f"({' '.join(key)}) is scaled and increased by one action")
            ch.fluents[key] = cur * v if op == "scale-up" else _div(cur, v)
            assigned.add(key)
        else:
            raise EffectError(f"unknown numeric effect {op!r}")

    # -- static views ------------------------------------------------------------
    def _static(self, want: str, args: tuple, universe: Universe | None) -> list[tuple]:
        u = universe or self.universe
        out: dict[tuple, None] = {}

        def walk(items, env):
            for it in items:
                if it.kind == want or (want == "num" and it.kind == "num"):
                    out[it.key(env)] = None
                elif it.kind == "when":
                    walk(it.children, env)
                elif it.kind == "forall":
                    doms = [u.objects_of_type(t) if u is not None else () for t in it.types]
                    for combo in product(*doms):
                        walk(it.children, env + combo)

        walk(self._items, tuple(args))
        return list(out)

    def adds(self, args: tuple = (), universe: Universe | None = None) -> list[tuple]:
        return self._static("add", args, universe)

    def deletes(self, args: tuple = (), universe: Universe | None = None) -> list[tuple]:
        return self._static("del", args, universe)

    def fluents_written(self, args: tuple = (), universe: Universe | None = None) -> list[tuple]:
        return self._static("num", args, universe)

    def is_empty(self) -> bool:
        return not self._items


def compile_effects(
    effects: Iterable[Effect], param_names: Iterable[str] = (), universe: Universe | None = None, derived=None
) -> EffectProgram:
    """Compile ``effects`` with the variables ``param_names`` bound, in order, to the args."""
    names = tuple(n.lower() if n.startswith("?") else "?" + n.lower() for n in param_names)
    return EffectProgram(tuple(effects), names, universe, derived)
