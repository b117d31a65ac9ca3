"""The PDDL model: immutable, hashable dataclasses shared by every layer.

Why one model: the reader produces it, the writer prints it, the knowledge base stores
ground instances of it, the evaluator compiles it and the planner converts it to
unified-planning. Keeping a single representation is what gives plansys one semantics.

Conventions
-----------
* Every name is stored lower-cased (PDDL is case-insensitive); the user's spelling is
  kept in ``spelling`` maps for display only.
* Variables keep their leading ``?`` (``"?r"``); objects and constants do not.
* ``loc`` fields are :class:`~plansys.errors.SourceLocation` or ``None`` and are excluded
  from equality, so a model read back from written PDDL compares equal.
* Ground facts in the knowledge base are plain tuples ``("robot_at", "r2d2", "kitchen")``
  and ground fluents are keys of the same shape mapped to floats (see
  :mod:`plansys.semantics.state`). This module also offers helpers to build those.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from plansys.errors import SourceLocation

OBJECT = "object"
NUMBER = "number"


def _loc() -> SourceLocation | None:  # pragma: no cover - default factory helper
    return None


# ---------------------------------------------------------------------------
# Terms
# ---------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Variable:
    """A variable such as ``?r``; name includes the ``?``."""

    name: str


@dataclass(frozen=True, slots=True)
class ObjectRef:
    """A reference to an object or domain constant by (lower-case) name."""

    name: str


Term = Variable | ObjectRef


@dataclass(frozen=True, slots=True)
class Parameter:
    """A typed variable: ``?r - robot`` or ``?x - (either a b)`` (several types)."""

    name: str  # with "?"
    types: tuple[str, ...] = (OBJECT,)


# ---------------------------------------------------------------------------
# Numeric expressions
# ---------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Number:
    value: float


@dataclass(frozen=True, slots=True)
class FluentExpr:
    """A numeric function application ``(battery_level ?r)``."""

    name: str
    args: tuple[Term, ...] = ()


@dataclass(frozen=True, slots=True)
class BinaryOp:
    """``(+ a b)``, ``(- a b)``, ``(* a b)``, ``(/ a b)``. n-ary ``+``/``*`` are folded left."""

    op: str
    left: NumExpr
    right: NumExpr


@dataclass(frozen=True, slots=True)
class Negate:
    """Unary minus ``(- a)``."""

    arg: NumExpr


@dataclass(frozen=True, slots=True)
class DurationRef:
    """``?duration`` inside a durative action's conditions or effects."""


@dataclass(frozen=True, slots=True)
class TimeRef:
    """``#t`` (continuous effects); read and written, not planned with."""


NumExpr = Number | FluentExpr | BinaryOp | Negate | DurationRef | TimeRef


# ---------------------------------------------------------------------------
# Conditions (formulas)
# ---------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Atom:
    """A predicate applied to terms: ``(robot_at ?r ?ro)``."""

    predicate: str
    args: tuple[Term, ...] = ()


@dataclass(frozen=True, slots=True)
class Equals:
    """Object equality ``(= ?a ?b)`` (numeric equality is :class:`Compare`)."""

    left: Term
    right: Term


@dataclass(frozen=True, slots=True)
class Compare:
    """Numeric comparison; ``op`` is one of ``< <= = >= >``."""

    op: str
    left: NumExpr
    right: NumExpr


@dataclass(frozen=True, slots=True)
class Not:
    arg: Formula


@dataclass(frozen=True, slots=True)
class And:
    """Conjunction; ``And(())`` is *true* (the empty ``(and)``)."""

    args: tuple[Formula, ...] = ()


@dataclass(frozen=True, slots=True)
class Or:
    """Disjunction; ``Or(())`` is *false*."""

    args: tuple[Formula, ...] = ()


@dataclass(frozen=True, slots=True)
class Imply:
    antecedent: Formula
    consequent: Formula


@dataclass(frozen=True, slots=True)
class Exists:
    params: tuple[Parameter, ...]
    body: Formula


@dataclass(frozen=True, slots=True)
class Forall:
    params: tuple[Parameter, ...]
    body: Formula


Formula = Atom | Equals | Compare | Not | And | Or | Imply | Exists | Forall
TRUE = And(())
FALSE = Or(())


# ---------------------------------------------------------------------------
# Effects
# ---------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class AddEffect:
    atom: Atom


@dataclass(frozen=True, slots=True)
class DeleteEffect:
    atom: Atom


@dataclass(frozen=True, slots=True)
class NumericEffect:
    """``op`` is one of ``assign increase decrease scale-up scale-down``."""

    op: str
    fluent: FluentExpr
    value: NumExpr


@dataclass(frozen=True, slots=True)
class ConditionalEffect:
    """``(when condition effects)``. In durative actions the condition is evaluated at the
    time of the effect unless ``condition_time`` names another (``"start"`` / ``"end"``)."""

    condition: Formula
    effects: tuple[Effect, ...]
    condition_time: str | None = None


@dataclass(frozen=True, slots=True)
class ForallEffect:
    params: tuple[Parameter, ...]
    effects: tuple[Effect, ...]


Effect = AddEffect | DeleteEffect | NumericEffect | ConditionalEffect | ForallEffect


# ---------------------------------------------------------------------------
# Declarations
# ---------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class TypeDecl:
    """A type and its direct parent (``object`` for top-level types; ``None`` for object).

    ``more_parents``: further direct parents of a type declared under several
    (``area - object`` and ``area - surface``, IPC storage): multiple inheritance, read as
    VAL and Kairos do (the type is a subtype of every parent)."""

    name: str
    parent: str | None = OBJECT
    loc: SourceLocation | None = field(default=None, compare=False, hash=False)
    more_parents: tuple[str, ...] = ()

    @property
    def parents(self) -> tuple[str, ...]:
        """Every direct parent, the first declared first (empty for ``object``)."""
        return ((self.parent,) if self.parent is not None else ()) + self.more_parents


@dataclass(frozen=True, slots=True)
class ObjectDecl:
    """An object (problem) or constant (domain) with its type.

    ``more_types``: further types of an object declared with several (``kiln0 - kiln8``
    and ``kiln0 - kiln20``, IPC temporal-machine-shop): the object has all of them."""

    name: str
    type: str = OBJECT
    loc: SourceLocation | None = field(default=None, compare=False, hash=False)
    more_types: tuple[str, ...] = ()

    @property
    def types(self) -> tuple[str, ...]:
        """Every declared type, the first declared first."""
        return (self.type, *self.more_types)

    @property
    def type_key(self) -> str | tuple[str, ...]:
        """The type as the semantics stores it: the name, or the tuple of names of a
        multi-typed object (see :class:`~plansys.semantics.state.Universe`)."""
        return self.type if not self.more_types else (self.type, *self.more_types)


@dataclass(frozen=True, slots=True)
class PredicateDecl:
    name: str
    params: tuple[Parameter, ...] = ()
    loc: SourceLocation | None = field(default=None, compare=False, hash=False)

    @property
    def arity(self) -> int:
        return len(self.params)


@dataclass(frozen=True, slots=True)
class FunctionDecl:
    name: str
    params: tuple[Parameter, ...] = ()
    type: str = NUMBER
    loc: SourceLocation | None = field(default=None, compare=False, hash=False)

    @property
    def arity(self) -> int:
        return len(self.params)


@dataclass(frozen=True, slots=True)
class DerivedDecl:
    """One ``(:derived (head ?x - t) body)`` rule; a predicate may have several rules."""

    predicate: PredicateDecl
    body: Formula
    loc: SourceLocation | None = field(default=None, compare=False, hash=False)


@dataclass(frozen=True, slots=True)
class ActionDecl:
    """An instantaneous ``(:action ...)``."""

    name: str
    params: tuple[Parameter, ...]
    precondition: Formula = TRUE
    effects: tuple[Effect, ...] = ()
    loc: SourceLocation | None = field(default=None, compare=False, hash=False)


@dataclass(frozen=True, slots=True)
class DurationConstraint:
    """``(op ?duration expr)`` with op in ``= <= >= < >``; ``time`` is ``None`` or
    ``"start"``/``"end"`` for the rare ``(at start (<= ?duration ...))`` form."""

    op: str
    value: NumExpr
    time: str | None = None


@dataclass(frozen=True, slots=True)
class DurativeActionDecl:
    """A ``(:durative-action ...)``: conditions split by time, effects split by time."""

    name: str
    params: tuple[Parameter, ...]
    duration: tuple[DurationConstraint, ...]
    condition_start: Formula = TRUE
    condition_overall: Formula = TRUE
    condition_end: Formula = TRUE
    effects_start: tuple[Effect, ...] = ()
    effects_end: tuple[Effect, ...] = ()
    loc: SourceLocation | None = field(default=None, compare=False, hash=False)


@dataclass(frozen=True, slots=True)
class Metric:
    direction: str  # "minimize" | "maximize"
    expr: NumExpr | None  # None means total-time
    uses_total_time: bool = False


@dataclass(frozen=True, slots=True)
class GroundAtom:
    """A ground predicate instance as it appears in a problem's ``:init``."""

    predicate: str
    args: tuple[str, ...] = ()

    def key(self) -> tuple[str, ...]:
        return (self.predicate, *self.args)


@dataclass(frozen=True, slots=True)
class TimedLiteral:
    """``(at 10 (available r1))`` or ``(at 10 (not ...))`` / ``(at 10 (= (f) 3))``."""

    time: float
    effect: Effect


@dataclass(eq=True, slots=True)
class Domain:
    """A parsed (possibly merged) domain. Dicts are keyed by lower-case name."""

    name: str
    requirements: tuple[str, ...] = ()
    types: dict[str, TypeDecl] = field(default_factory=dict)
    constants: dict[str, ObjectDecl] = field(default_factory=dict)
    predicates: dict[str, PredicateDecl] = field(default_factory=dict)
    functions: dict[str, FunctionDecl] = field(default_factory=dict)
    actions: dict[str, ActionDecl] = field(default_factory=dict)
    durative_actions: dict[str, DurativeActionDecl] = field(default_factory=dict)
    derived: dict[str, tuple[DerivedDecl, ...]] = field(default_factory=dict)
    spelling: dict[str, str] = field(default_factory=dict, compare=False)
    source: str | None = field(default=None, compare=False)
    #: Quirks read anyway (:class:`~plansys.pddl.diagnostic.Diagnostic` warnings).
    warnings: tuple = field(default=(), compare=False)

    def display(self, name: str) -> str:
        """The user's spelling of ``name`` (falls back to the canonical name)."""
        return self.spelling.get(name, name)


@dataclass(eq=True, slots=True)
class Problem:
    """A parsed problem. ``init_fluents`` maps ``(fname, *args)`` to a value."""

    name: str
    domain_name: str
    requirements: tuple[str, ...] = ()
    objects: dict[str, ObjectDecl] = field(default_factory=dict)
    init_facts: frozenset[GroundAtom] = frozenset()
    init_fluents: dict[tuple[str, ...], float] = field(default_factory=dict)
    timed_literals: tuple[TimedLiteral, ...] = ()
    goal: Formula = TRUE
    metric: Metric | None = None
    spelling: dict[str, str] = field(default_factory=dict, compare=False)
    source: str | None = field(default=None, compare=False)
    goal_loc: SourceLocation | None = field(default=None, compare=False)
    #: Quirks read anyway (:class:`~plansys.pddl.diagnostic.Diagnostic` warnings).
    warnings: tuple = field(default=(), compare=False)

    def display(self, name: str) -> str:
        return self.spelling.get(name, name)


AnyAction = ActionDecl | DurativeActionDecl
