"""Planning: Kairos, the in-process search and unified-planning engines behind one wrapper,
and the ``auto`` portfolio (:mod:`plansys.planner.portfolio` says what it does and why).

Public API::

    from plansys.planner import Planner, plan_problem
    with Planner(planner="auto", timeout=10.0) as p:
        result = p.solve(domain, problem)      # PlanResult, plan always validated
        best = p.solve(domain, problem, anytime=True, quality_budget=5.0, on_plan=print)

Import-light: nothing here imports kairos, unified-planning (or pydantic) until it is used.
"""

from __future__ import annotations

from typing import Any

__all__ = ["Planner", "plan_problem", "available_engines"]


def __getattr__(name: str) -> Any:
    if name in ("Planner", "plan_problem"):
        from plansys.planner import portfolio

        return getattr(portfolio, name)
    if name == "available_engines":
        from plansys.planner.engines import available_engines

        return available_engines
    raise AttributeError(f"module 'plansys.planner' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
