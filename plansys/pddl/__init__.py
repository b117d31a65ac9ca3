"""The PDDL front-end: lexer, reader, writer, domain merge and type hierarchy.

Why the lazy re-exports: ``plansys --help`` and every CLI command import this package,
so it must stay standard-library only and cheap; the submodules load on first use.

Public API: :func:`parse_domain`, :func:`parse_problem`, :func:`read_domain`,
:func:`read_problem`, :func:`write_domain`, :func:`write_problem`,
:func:`merge_domains`, :class:`TypeHierarchy`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from plansys._lazy import lazy_getattr

__all__ = [
    "parse_domain",
    "parse_problem",
    "read_domain",
    "read_problem",
    "write_domain",
    "write_problem",
    "merge_domains",
    "TypeHierarchy",
]

_WHERE = {
    "parse_domain": "reader",
    "parse_problem": "reader",
    "read_domain": "reader",
    "read_problem": "reader",
    "write_domain": "writer",
    "write_problem": "writer",
    "merge_domains": "merge",
    "TypeHierarchy": "types",
}

if TYPE_CHECKING:  # pragma: no cover
    from plansys.pddl.merge import merge_domains
    from plansys.pddl.reader import parse_domain, parse_problem, read_domain, read_problem
    from plansys.pddl.types import TypeHierarchy
    from plansys.pddl.writer import write_domain, write_problem


__getattr__ = lazy_getattr(__name__, _WHERE, globals())


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
