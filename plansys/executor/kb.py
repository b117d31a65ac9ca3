"""The executor's only door to the knowledge base (ProblemExpert) and the grounder.

Why a thin adapter: the engine needs a handful of operations (read the live state, apply an
effect's changes atomically, set facts back, listen to changes, test the goal). Keeping
every call to the other team's API in this one module makes the engine testable with small
fakes and keeps a contract change a one-file fix.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

__all__ = ["KB", "Footprint", "footprint", "duration_bounds"]


class KB:
    """Operations of a ProblemExpert the engine uses (see docs/architecture.md)."""

    def __init__(self, pe: Any) -> None:
        self.pe = pe

    @property
    def state(self):
        return self.pe.state

    @property
    def version(self) -> int:
        return self.pe.state.version

    def apply_changes(self, changes: Any) -> None:
        """Apply an effect's computed changes as one transaction."""
        apply = getattr(self.pe, "apply_changes", None)
        if apply is not None:
            apply(changes)
        else:  # pragma: no cover - older knowledge bases
            with self.pe.transaction():
                changes.apply(self.pe.state)

    def set_values(self, facts: dict[tuple, bool], fluents: dict[tuple, float | None] | None = None) -> None:
        """Make each fact key true/false and each fluent take its value, all-or-nothing."""
        pe = self.pe
        st = pe.state
        with pe.transaction():
            for key, val in facts.items():
                if val and key not in st.facts:
                    pe.add_fact(key)
                elif not val and key in st.facts:
                    pe.remove_fact(key)
            for key, v in (fluents or {}).items():
                if st.fluents.get(key) != v:
                    if v is None:
                        unset = getattr(pe, "unset_fluent", None)
                        if unset is not None:
                            unset(key)
                    else:
                        pe.set_fluent(key, v)

    def subscribe(self, callback: Callable[..., None]) -> Callable[[], None]:
        unsub = self.pe.subscribe(callback)
        return unsub if callable(unsub) else (lambda: None)

    def goal_satisfied(self) -> bool:
        return bool(self.pe.is_goal_satisfied())

    def goal_text(self) -> str:
        for attr in ("goal_text", "goal_pddl"):
            f = getattr(self.pe, attr, None)
            if callable(f):
                try:
                    return str(f())
                except Exception:
                    pass
        return "the goal"

    def unmet_goal(self) -> str | None:
        f = getattr(self.pe, "explain_goal", None)
        if callable(f):
            try:
                return f()
            except Exception:
                return None
        return None


class Footprint:
    """What a ground action reads and writes, extracted once per plan action."""

    __slots__ = (
        "reads_start",
        "reads_overall",
        "reads_end",
        "writes_start",
        "writes_end",
        "strict_start",
        "strict_overall",
        "strict_end",
        "overall_keys",
        "overall_unindexed",
        "overall_self_supported",
    )

    def __init__(self) -> None:
        self.reads_start: tuple = ()
        self.reads_overall: tuple = ()
        self.reads_end: tuple = ()
        self.writes_start: tuple = ()
        self.writes_end: tuple = ()
        self.strict_start: frozenset = frozenset()
        self.strict_overall: frozenset = frozenset()
        self.strict_end: frozenset = frozenset()
        self.overall_keys: frozenset = frozenset()
        self.overall_unindexed = False
        self.overall_self_supported = False
        """True when the action's own at-start effects write a key its over-all condition
        reads (then the over-all condition can only be judged after the start)."""
        """True when the over-all condition reads derived predicates or quantifies over
        objects: then any change may affect it, so it is re-checked on every change."""


def _reads(cond: Any, derived: frozenset = frozenset()) -> tuple[tuple, frozenset]:
    """(accesses, strict keys) of a ground condition."""
    if cond is None:
        return (), frozenset()
    lits: list = []
    try:
        lits = list(cond.literals())
    except Exception:
        lits = []
    acc: list[tuple[tuple, bool | None]] = []
    for item in lits:
        if isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], tuple):
            acc.append((item[0], bool(item[1])))
        elif isinstance(item, tuple):
            acc.append((item, True))
    fl = getattr(cond, "fluents_read", None)
    if callable(fl):
        try:
            acc.extend((k, None) for k in fl())
        except Exception:
            pass
    strict = frozenset(k for k, _ in _top_literals(cond, derived))
    return tuple(acc), strict


def _top_literals(cond: Any, derived: frozenset) -> list[tuple[tuple, bool]]:
    """The literals of the top-level conjunction of a condition's NNF: these must hold
    exactly, so a plan that does not establish them can be rejected up front. Literals
    under ``or``/quantifiers and derived atoms are not included (they only order)."""
    c = getattr(cond, "condition", None)
    f = getattr(c, "nnf", None)
    if f is None:
        return []
    from plansys.pddl.model import And, Atom, Not, Variable

    binding = dict(zip(getattr(c, "param_names", ()), getattr(cond, "args", ())))
    out: list[tuple[tuple, bool]] = []

    def key(a: Atom) -> tuple | None:
        vals = []
        for t in a.args:
            if isinstance(t, Variable):
                if t.name not in binding:
                    return None
                vals.append(binding[t.name])
            else:
                vals.append(t.name)
        return (a.predicate, *vals)

    stack = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, And):
            stack.extend(g.args)
        elif isinstance(g, Atom) and g.predicate not in derived:
            k = key(g)
            if k is not None:
                out.append((k, True))
        elif isinstance(g, Not) and isinstance(g.arg, Atom) and g.arg.predicate not in derived:
            k = key(g.arg)
            if k is not None:
                out.append((k, False))
    return out


def _writes(eff: Any) -> tuple:
    if eff is None:
        return ()
    out: list[tuple[tuple, bool | None]] = []
    for meth, val in (("deletes", False), ("adds", True)):
        f = getattr(eff, meth, None)
        if callable(f):
            out.extend((tuple(k), val) for k in f())
    f = getattr(eff, "fluents_written", None)
    if callable(f):
        out.extend((tuple(k), None) for k in f())
    # an add and a delete of the same key in one effect: PDDL says the add wins
    seen: dict[tuple, bool | None] = {}
    for k, v in out:  # deletes first, then adds: a later add overrides
        seen[k] = v
    return tuple(seen.items())


def _quantified(cond: Any) -> bool:
    f = getattr(getattr(cond, "condition", None), "nnf", None)
    if f is None:
        return cond is not None and not hasattr(cond, "literals")
    from plansys.pddl.model import And, Exists, Forall, Imply, Not, Or

    stack = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, (Exists, Forall)):
            return True
        if isinstance(g, (And, Or)):
            stack.extend(g.args)
        elif isinstance(g, Not):
            stack.append(g.arg)
        elif isinstance(g, Imply):
            stack.extend((g.antecedent, g.consequent))
    return False


def footprint(ground: Any, derived: frozenset = frozenset()) -> Footprint:
    """Reads and writes of a GroundAction (at_start/over_all/at_end, effects_start/end).
    ``derived``: names of derived predicates (never required literally)."""
    fp = Footprint()
    fp.reads_start, fp.strict_start = _reads(getattr(ground, "at_start", None), derived)
    fp.reads_overall, fp.strict_overall = _reads(getattr(ground, "over_all", None), derived)
    fp.reads_end, fp.strict_end = _reads(getattr(ground, "at_end", None), derived)
    fp.writes_start = _writes(getattr(ground, "effects_start", None))
    fp.writes_end = _writes(getattr(ground, "effects_end", None))
    fp.overall_keys = frozenset(k for k, _ in fp.reads_overall)
    fp.overall_self_supported = bool(fp.overall_keys & {k for k, _ in fp.writes_start})
    fp.overall_unindexed = any(k and k[0] in derived for k in fp.overall_keys) or _quantified(
        getattr(ground, "over_all", None)
    )
    return fp


def prior_values(state: Any, writes: Iterable[tuple]) -> tuple[dict, dict]:
    """The values the keys written by an effect have now (to roll the effect back)."""
    facts: dict[tuple, bool] = {}
    fluents: dict[tuple, float | None] = {}
    for key, val in writes:
        if val is None:
            fluents[key] = state.fluents.get(key)
        else:
            facts[key] = key in state.facts
    return facts, fluents


def _is_number(text: str) -> bool:
    try:
        float(text)
    except (TypeError, ValueError):
        return False
    return True


def duration_bounds(ground: Any, state: Any, planned: float) -> tuple[float, float]:
    """``(dmin, dmax)`` of a ground action for the plan's STN: its ``:duration`` constraints
    evaluated in ``state`` (``dmax`` may be ``inf``); ``(0, 0)`` for an instantaneous action.
    A constraint over fluents may evaluate differently when the action really starts, so
    the interval is then widened to include the ``planned`` duration; one that cannot be
    evaluated (or a ground action without duration constraints API) gives
    ``(planned, planned)``."""
    if not getattr(ground, "durative", True):
        return (0.0, 0.0)
    fb = getattr(ground, "duration_bounds", None)
    if not callable(fb):
        return (planned, planned)
    try:
        lo, _lo_strict, hi, _hi_strict = fb(state)
        texts = [t for _, t in ground.duration_constraints]
    except Exception:
        return (planned, planned)
    if not all(_is_number(t) for t in texts):
        lo, hi = min(lo, planned), max(hi, planned)
    return (float(lo), float(hi))
