"""The plan's JSON boundary: pydantic models of what ``plansys plan --json`` writes and what
``plansys run --plan`` / ``validate`` / the shell's ``run plan-file`` read.

Why a module of its own: :mod:`plansys.planner.plan` keeps plain dataclasses because it is on
the cold path of every ``plansys plan`` (pydantic's import and schema building were a third of
that command's start-up); this module is imported only when JSON crosses the boundary, so the
schema checks (types, required fields, one of the statuses) are pydantic's, with its error
paths (``actions.3.start``), and the text form never pays for them.
"""

from __future__ import annotations

import json
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from plansys.errors import PlanFormatError, SourceLocation


class PlanActionJSON(BaseModel):
    """One action of a JSON plan: start and duration as exact floats (shortest repr)."""

    model_config = ConfigDict(extra="ignore")

    start: float = 0.0
    name: str = Field(min_length=1)
    args: list[str] = Field(default_factory=list)
    duration: float = Field(default=0.0, ge=0.0)


class PlanResultJSON(BaseModel):
    """The object ``plansys plan --json`` prints (and ``plansys run --plan`` reads back)."""

    model_config = ConfigDict(extra="ignore")

    status: Literal["solved", "unsolvable", "timeout", "memout", "unsupported", "error"] = "solved"
    planner: str = ""
    engine: str = ""
    plan_time_s: float = 0.0
    makespan: float | None = None
    peak_concurrency: int | None = None
    peak_memory_mb: float | None = None
    actions: list[PlanActionJSON] = Field(default_factory=list)
    message: str = ""


def result_to_json(result: Any) -> dict:
    """``result`` (a :class:`plansys.planner.plan.PlanResult`; not imported here, which
    imports this module) as the JSON object of ``plansys plan --json``, checked by the
    schema."""
    doc = PlanResultJSON(
        status=result.status,
        planner=result.planner,
        engine=result.engine,
        plan_time_s=result.plan_time_s,
        makespan=result.makespan,
        peak_concurrency=result.peak_concurrency,
        peak_memory_mb=result.peak_memory_mb,
        actions=[PlanActionJSON(**a) for a in result.plan.actions_json()] if result.plan else [],
        message=result.message,
    )
    return doc.model_dump(mode="json")


def _where(error: dict) -> str:
    return ".".join(str(p) for p in error["loc"]) or "plan"


def actions_from_json(text: str, file: str | None = None) -> list[PlanActionJSON]:
    """The actions of a plan's JSON form: the ``plansys plan --json`` object or a bare list
    of actions (``plan.parse_plan_text`` makes the plan of them).

    Raises :class:`PlanFormatError` naming the file and, for a JSON syntax error, its line and
    column; for a schema error, the field's path (``actions.2.start: ...``)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanFormatError(
            f"plan is not valid JSON: {exc.msg}", SourceLocation(file, exc.lineno, exc.colno)
        ) from None
    if isinstance(data, list):
        data = {"actions": data}
    if not isinstance(data, dict) or not isinstance(data.get("actions"), list):
        raise PlanFormatError(
            "JSON plan must be an object with an 'actions' list (the form 'plansys plan --json' prints)",
            SourceLocation(file, 1, 1),
        )
    try:
        doc = PlanResultJSON.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        raise PlanFormatError(
            f"bad JSON plan: {_where(first)}: {first['msg']}{more}", SourceLocation(file, 1, 1)
        ) from None
    return doc.actions
