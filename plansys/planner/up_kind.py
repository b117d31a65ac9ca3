"""``problem.kind`` of a unified-planning problem, computed once per problem instance.

Why a module of its own: the engines (:mod:`plansys.planner.engines`) and UP's validator
wrapper (:mod:`plansys.planner.up_validate`) both need it, and neither should import the
other for it (that was an import cycle).
"""

from __future__ import annotations

from typing import Any

_PATCHED: set[type] = set()


def memo_kind(problem: Any) -> Any:
    """Make ``problem.kind`` compute once for this instance (returns ``problem``).

    Only for problems plansys owns and never mutates after this call (the cached UP
    conversion and the compilers' results). The problem's class keeps its identity
    (aries' protobuf writer dispatches on the exact class): its ``kind`` property is
    wrapped once so that instances marked here store their first kind; every other
    instance computes it as before. ``clone()`` makes an unmarked problem.
    """
    cls = type(problem)
    if cls not in _PATCHED:
        prop = getattr(cls, "kind", None)
        if not isinstance(prop, property) or not hasattr(problem, "__dict__"):
            return problem
        base = prop.fget

        def kind(self, _base=base):
            d = self.__dict__
            if d.get("_plansys_memo_kind"):
                k = d.get("_plansys_kind")
                if k is None:
                    k = d["_plansys_kind"] = _base(self)
                return k
            return _base(self)

        cls.kind = property(kind, doc=prop.__doc__)
        _PATCHED.add(cls)
    problem.__dict__["_plansys_memo_kind"] = True
    return problem
