"""DomainExpert: the merged domain, its queries, and grounded actions.

Why it exists: PlanSys2's domain expert is the one place a program asks what the domain
declares (types, predicates, actions) and grounds actions. The compiled view of an
action (conditions split by time, effects, durations) is the semantics'
(:mod:`plansys.semantics.actions`); the expert merges the domain sources, answers the
queries and grounds actions against the knowledge base's objects it is bound to.

Standard library only at import time (the reader is imported on construction).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from plansys.errors import PDDLSemanticError
from plansys.pddl.model import OBJECT, ActionDecl, Domain, DurativeActionDecl, Formula
from plansys.semantics.actions import (
    ActionLibrary,
    CompiledAction,
    GroundAction,
    GroundCondition,
    GroundEffects,
    type_parents_of,
)
from plansys.semantics.derived import DerivedPredicates
from plansys.semantics.evaluator import Condition
from plansys.semantics.state import Universe


def _load_domain(source, strict: bool = False) -> Domain:
    from plansys.pddl.reader import is_pddl_text, parse_domain, read_domain

    if isinstance(source, Domain):
        if strict and source.warnings:  # read leniently before: refuse its first quirk now
            raise refused_in_strict_mode(source.warnings[0])
        return source
    if isinstance(source, os.PathLike):
        return read_domain(source, strict=strict)
    if isinstance(source, str):
        return (
            parse_domain(source, strict=strict)
            if is_pddl_text(source)
            else read_domain(Path(source), strict=strict)
        )
    raise TypeError(f"a domain source is a path, PDDL text or a Domain, not {type(source).__name__}")


def refused_in_strict_mode(warning) -> PDDLSemanticError:
    """The error strict reading gives for a quirk a lenient read only warned about."""
    from plansys.errors import SourceLocation

    loc = SourceLocation(warning.file, warning.line, warning.column or 1) if warning.line else None
    return PDDLSemanticError(f"{warning.message} (refused in strict mode)", loc, warning.code)


class DomainExpert:
    """The (merged) domain and its queries. ``DomainExpert(*sources)``: each source is a
    path, PDDL text, or an already parsed :class:`Domain`; several are merged with
    :func:`plansys.pddl.merge_domains`.

    ``universe`` holds the domain constants; a :class:`~plansys.problem_expert.ProblemExpert`
    binds its own (constants + instances) with :meth:`bind_universe`, which ``ground``
    then uses for type checks unless another universe is passed.
    """

    def __init__(self, *sources, strict: bool = False) -> None:
        flat: list = []
        for s in sources:
            flat.extend(s if isinstance(s, (list, tuple)) else [s])
        if not flat:
            raise PDDLSemanticError("DomainExpert needs at least one domain")
        domains = [_load_domain(s, strict) for s in flat]
        #: the quirks the sources were read with (reader warnings), every source's
        self.warnings: tuple = tuple(w for d in domains for w in d.warnings)
        if len(domains) == 1:
            self.domain = domains[0]
        else:
            from plansys.pddl import merge_domains

            self.domain = merge_domains(domains)
        d = self.domain
        self.type_parents = type_parents_of(d)
        self.universe = Universe(self.type_parents, {c.name: c.type_key for c in d.constants.values()})
        self._bound = self.universe
        self.derived = DerivedPredicates(d.derived, self.universe) if d.derived else None
        self.library = ActionLibrary(d, self.universe, self.derived)

    # -- queries -------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.domain.name

    def types(self) -> list[str]:
        """Declared types (``object`` excluded), in declaration order."""
        return [t for t in self.domain.types if t != OBJECT]

    def subtypes(self, t: str) -> list[str]:
        """Transitive subtypes of ``t``, ``t`` itself excluded."""
        t = t.lower()
        return [x for x in self.universe.subtypes(t) if x != t]

    def constants(self) -> dict[str, str]:
        """Constant name -> type."""
        return {c.name: c.type for c in self.domain.constants.values()}

    def predicates(self) -> list[str]:
        return list(self.domain.predicates)

    def functions(self) -> list[str]:
        return list(self.domain.functions)

    def actions(self) -> list[str]:
        """Instantaneous action names."""
        return list(self.domain.actions)

    def durative_actions(self) -> list[str]:
        return list(self.domain.durative_actions)

    def derived_predicates(self) -> list[str]:
        return list(self.domain.derived)

    def get_action(self, name: str) -> ActionDecl | DurativeActionDecl:
        """The declaration (case-insensitive); :class:`PDDLSemanticError` if unknown."""
        return self.library.decl(name)

    def get_predicate(self, name: str):
        return self.domain.predicates.get(name.lower())

    def get_function(self, name: str):
        return self.domain.functions.get(name.lower())

    def is_derived(self, predicate: str) -> bool:
        return predicate in self.domain.derived

    # -- grounding ------------------------------------------------------------
    def bind_universe(self, universe: Universe) -> None:
        """Make ``universe`` (a knowledge base's objects) the default for ``ground``."""
        self._bound = universe

    def compiled(self, name: str) -> CompiledAction:
        return self.library.compiled(name)

    def ground(self, name: str, args: Iterable[str] = (), universe: Universe | None = None) -> GroundAction:
        """Bind ``args`` to the action's parameters after checking arity and types
        against ``universe`` (default: the bound knowledge base's, else the constants)."""
        return self.library.ground(name, args, universe if universe is not None else self._bound)

    def checked(self, name: str, args: Iterable[str], universe: Universe) -> CompiledAction:
        """:meth:`ground`'s checks without the grounding (see ``ActionLibrary.checked``)."""
        return self.library.checked(name, args, universe)

    def ground_each(
        self, calls: Iterable[tuple[str, Sequence[str]]], universe: Universe
    ) -> Iterator[GroundAction]:
        """:meth:`ground` of each ``(name, args)`` against ``universe`` (the validator's bulk form)."""
        return self.library.ground_each(calls, universe)

    def compile(self, formula: Formula, param_names: Iterable[str] = ()) -> Condition:
        """Compile any formula (e.g. a goal) with this domain's derived predicates."""
        return self.library.compile(formula, param_names)

    def __repr__(self) -> str:
        return f"DomainExpert({self.name})"


__all__ = ["DomainExpert", "GroundAction", "GroundCondition", "GroundEffects"]
