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
    latter while the domain is still being built).
    """

    __slots__ = ("_parent", "_ancestors", "_children")

    def __init__(self, domain: Domain | dict[str, TypeDecl]) -> None:
        types = domain.types if isinstance(domain, Domain) else domain
        parent: dict[str, str | None] = {OBJECT: None}
        for name, decl in types.items():
            if name != OBJECT:
                parent[name] = decl.parent if decl.parent is not None else OBJECT
        self._parent = parent
        self._ancestors: dict[str, tuple[str, ...]] = {}
        children: dict[str, list[str]] = {t: [] for t in parent}
        for name in parent:
            chain: list[str] = []
            seen = {name}
            p = parent[name]
            while p is not None:
                if p in seen:
                    raise PDDLSemanticError(
                        f"the type hierarchy has a cycle through type '{name}'",
                        types[name].loc if name in types else None,
                    )
                seen.add(p)
                chain.append(p)
                p = parent.get(p, OBJECT) if p != OBJECT else None
            self._ancestors[name] = tuple(chain)
            pp = parent[name]
            if pp is not None:
                children.setdefault(pp, []).append(name)
        self._children = children

    # ------------------------------------------------------------------ queries
    def __contains__(self, type_name: str) -> bool:
        return type_name in self._parent

    def types(self) -> tuple[str, ...]:
        """Every known type, ``object`` first, then in declaration order."""
        return tuple(self._parent)

    def parent(self, type_name: str) -> str | None:
        self._require(type_name)
        return self._parent[type_name]

    def ancestors(self, type_name: str) -> tuple[str, ...]:
        """Strict ancestors, nearest first, ending with ``object`` (empty for ``object``)."""
        self._require(type_name)
        return self._ancestors[type_name]

    def subtypes(self, type_name: str, include_self: bool = False) -> tuple[str, ...]:
        """Transitive subtypes of ``type_name`` (breadth first); excludes the type itself
        unless ``include_self`` (then it comes first)."""
        self._require(type_name)
        out: list[str] = [type_name] if include_self else []
        queue = list(self._children.get(type_name, ()))
        i = 0
        while i < len(queue):
            t = queue[i]
            i += 1
            out.append(t)
            queue.extend(self._children.get(t, ()))
        return tuple(out)

    def is_subtype(self, sub: str, sup: str) -> bool:
        """True when ``sub`` is ``sup`` or a descendant of it. Unknown types: False."""
        if sub == sup:
            return sub in self._parent
        anc = self._ancestors.get(sub)
        return anc is not None and sup in anc

    def matches(self, obj_type: str, param_types: Iterable[str] | str) -> bool:
        """Can an object of ``obj_type`` fill a parameter typed ``param_types``?

        ``param_types`` is a parameter's type tuple (several means ``either``) or one name.
        """
        if isinstance(param_types, str):
            return self.is_subtype(obj_type, param_types)
        return any(self.is_subtype(obj_type, p) for p in param_types)

    def _require(self, type_name: str) -> None:
        if type_name not in self._parent:
            raise PDDLSemanticError(f"unknown type '{type_name}'")
