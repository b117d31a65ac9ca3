"""The type hierarchy of a domain: ancestors, transitive subtypes, ``either`` matching.

Why a class and not a few dict look-ups: argument type checks happen for every fact of
a problem and for every knowledge-base update, so ancestor sets are computed once here
and every query is a set membership test.

Conventions: ``object`` is the implicit root; it is never stored in
``Domain.types`` but every hierarchy knows it. ``is_subtype`` is reflexive.
"""

from __future__ import annotations

from collections.abc import Iterable

from plansys.errors import PDDLSemanticError
from plansys.pddl.model import OBJECT, Domain, TypeDecl

__all__ = ["TypeHierarchy"]


class TypeHierarchy:
    """Queries over a domain's types (all names lower-case).

    Accepts a :class:`Domain` or a mapping ``name -> TypeDecl`` (the reader uses the
    latter while the domain is still being built). A type may have several parents
    (multiple inheritance); it is then a subtype of each. An object's type may be a
    tuple of types (an object declared with several): it matches what any of them does.
    """

    __slots__ = ("_parents", "_ancestors", "_children")

    def __init__(self, domain: Domain | dict[str, TypeDecl]) -> None:
        types = domain.types if isinstance(domain, Domain) else domain
        parents: dict[str, tuple[str, ...]] = {OBJECT: ()}
        for name, decl in types.items():
            if name != OBJECT:
                parents[name] = decl.parents or (OBJECT,)
        self._parents = parents
        self._ancestors: dict[str, tuple[str, ...]] = {}
        children: dict[str, list[str]] = {t: [] for t in parents}
        for name in parents:
            self._ancestors[name] = self._closure(name, types)
            for pp in parents[name]:
                children.setdefault(pp, []).append(name)
        self._children = children

    def _closure(self, name: str, types) -> tuple[str, ...]:
        """Strict ancestors, nearest first, ``object`` last. A type that reaches itself is
        on a cycle: an error. Single inheritance (the usual case) walks the chain."""
        parents = self._parents
        chain: list[str] = []
        t = name
        while t != OBJECT:
            ps = parents.get(t, (OBJECT,))
            if len(ps) != 1:
                return self._closure_bfs(name, types)
            t = ps[0]
            if t == name or t in chain:
                self._cycle(name, types)
            chain.append(t)
        return tuple(chain)

    @staticmethod
    def _cycle(name: str, types) -> None:
        raise PDDLSemanticError(
            f"the type hierarchy has a cycle through type '{name}'",
            types[name].loc if name in types else None,
            "semantic.type_cycle",
        )

    def _closure_bfs(self, name: str, types) -> tuple[str, ...]:
        """:meth:`_closure` under multiple inheritance: breadth first over every parent."""
        parents = self._parents
        order: list[str] = []
        queue = list(parents[name])
        i = 0
        while i < len(queue):
            t = queue[i]
            i += 1
            if t == name:
                self._cycle(name, types)
            if t not in order:
                order.append(t)
                queue.extend(parents.get(t, (OBJECT,)) if t != OBJECT else ())
        if OBJECT in order:
            order.remove(OBJECT)
        if name != OBJECT:
            order.append(OBJECT)
        return tuple(order)

    # ------------------------------------------------------------------ queries
    def __contains__(self, type_name: str) -> bool:
        return type_name in self._parents

    def types(self) -> tuple[str, ...]:
        """Every known type, ``object`` first, then in declaration order."""
        return tuple(self._parents)

    def parent(self, type_name: str) -> str | None:
        """The first declared parent (``None`` for ``object``)."""
        self._require(type_name)
        ps = self._parents[type_name]
        return ps[0] if ps else None

    def parents(self, type_name: str) -> tuple[str, ...]:
        """Every direct parent (several under multiple inheritance)."""
        self._require(type_name)
        return self._parents[type_name]

    def ancestors(self, type_name: str) -> tuple[str, ...]:
        """Strict ancestors, nearest first, ending with ``object`` (empty for ``object``)."""
        self._require(type_name)
        return self._ancestors[type_name]

    def subtypes(self, type_name: str, include_self: bool = False) -> tuple[str, ...]:
        """Transitive subtypes of ``type_name`` (breadth first, each once); excludes the
        type itself unless ``include_self`` (then it comes first)."""
        self._require(type_name)
        out: list[str] = [type_name] if include_self else []
        seen = {type_name}
        queue = list(self._children.get(type_name, ()))
        i = 0
        while i < len(queue):
            t = queue[i]
            i += 1
            if t in seen:
                continue
            seen.add(t)
            out.append(t)
            queue.extend(self._children.get(t, ()))
        return tuple(out)

    def is_subtype(self, sub: str, sup: str) -> bool:
        """True when ``sub`` is ``sup`` or a descendant of it. Unknown types: False."""
        if sub == sup:
            return sub in self._parents
        anc = self._ancestors.get(sub)
        return anc is not None and sup in anc

    def matches(self, obj_type: str | tuple[str, ...], param_types: Iterable[str] | str) -> bool:
        """Can an object of ``obj_type`` (a type, or the types of a multi-typed object)
        fill a parameter typed ``param_types`` (a type tuple, several meaning ``either``,
        or one name)?"""
        if not isinstance(obj_type, str):
            return any(self.matches(t, param_types) for t in obj_type)
        if isinstance(param_types, str):
            return self.is_subtype(obj_type, param_types)
        return any(self.is_subtype(obj_type, p) for p in param_types)

    def _require(self, type_name: str) -> None:
        if type_name not in self._parents:
            raise PDDLSemanticError(f"unknown type '{type_name}'", code="semantic.unknown_type")
