"""Plan and planning-result models (pydantic: they cross the CLI / JSON boundary).

Text form, as PlanSys2 and POPF print it, one action per line::

    0.000: (move r2d2 bedroom living)  [5.000]

Instantaneous actions have duration 0 (``[0.000]`` may be omitted when reading).
"""

from __future__ import annotations

import json
import re
from typing import Literal

from pydantic import BaseModel, Field

from plansys.errors import PlanFormatError, SourceLocation

PlanStatus = Literal["solved", "unsolvable", "timeout", "unsupported", "error"]


class PlanItem(BaseModel):
    """One action occurrence: start time, lower-case action name, object args, duration."""

    start: float = 0.0
    name: str
    args: list[str] = Field(default_factory=list)
    duration: float = 0.0

    @property
    def end(self) -> float:
        return self.start + self.duration

    def signature(self) -> str:
        return "(" + " ".join([self.name, *self.args]) + ")"

    def to_text(self) -> str:
        return f"{self.start:.3f}: {self.signature()}  [{self.duration:.3f}]"


class Plan(BaseModel):
    """A (possibly temporal) plan, items sorted by start time."""

    items: list[PlanItem] = Field(default_factory=list)

    @property
    def makespan(self) -> float:
        return max((i.end for i in self.items), default=0.0)

    def __len__(self) -> int:
        return len(self.items)

    def to_text(self) -> str:
        return "\n".join(i.to_text() for i in self.items)

    def actions_json(self) -> list[dict]:
        return [
            {
                "start": round(i.start, 6),
                "name": i.name,
                "args": list(i.args),
                "duration": round(i.duration, 6),
            }
            for i in self.items
        ]


class PlanResult(BaseModel):
    """What a planner call returns: never raises for unsolvable / timeout / unsupported."""

    status: PlanStatus
    planner: str = Field(description="the engine or portfolio strategy that produced the result")
    plan_time_s: float = 0.0
    plan: Plan | None = None
    message: str = ""
    attempts: list[dict] = Field(default_factory=list, description="per-strategy outcomes (portfolio)")

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    def to_json_dict(self) -> dict:
        return {
            "status": self.status,
            "planner": self.planner,
            "plan_time_s": round(self.plan_time_s, 6),
            "makespan": round(self.plan.makespan, 6) if self.plan else None,
            "actions": self.plan.actions_json() if self.plan else [],
            "message": self.message,
        }


_LINE = re.compile(
    r"^\s*(?:(?P<start>[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*:)?\s*\(\s*(?P<body>[^()]*?)\s*\)\s*(?:\[\s*(?P<dur>[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*\])?\s*$"
)


def parse_plan_text(text: str, file: str | None = None) -> Plan:
    """Read the text form (``t: (name args)  [d]``) or the JSON form of ``plansys plan``.

    Lines starting with ``;`` and blank lines are ignored. A sequential plan without times
    (``(move a b)`` per line) gets start times 0, 1, 2, ...
    """
    stripped = text.strip()
    if stripped.startswith("{") or stripped.startswith("["):
        return _parse_plan_json(stripped, file)
    items: list[PlanItem] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        m = _LINE.match(line)
        if not m or not m.group("body").split():
            raise PlanFormatError(
                f"cannot read plan line {raw.strip()!r}; expected '0.000: (action arg ...)  [duration]'",
                SourceLocation(file, lineno, 1),
            )
        words = m.group("body").lower().split()
        start = float(m.group("start")) if m.group("start") is not None else float(len(items))
        dur = float(m.group("dur")) if m.group("dur") is not None else 0.0
        items.append(PlanItem(start=start, name=words[0], args=words[1:], duration=dur))
    items.sort(key=lambda i: i.start)
    return Plan(items=items)


def _parse_plan_json(text: str, file: str | None) -> Plan:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanFormatError(
            f"plan is not valid JSON: {exc.msg}", SourceLocation(file, exc.lineno, exc.colno)
        ) from None
    actions = data.get("actions") if isinstance(data, dict) else data
    if not isinstance(actions, list):
        raise PlanFormatError(
            "JSON plan must be an object with an 'actions' list (the form 'plansys plan --json' prints)",
            SourceLocation(file, 1, 1),
        )
    try:
        items = [
            PlanItem(
                start=float(a.get("start", 0.0)),
                name=str(a["name"]).lower(),
                args=[str(x).lower() for x in a.get("args", [])],
                duration=float(a.get("duration", 0.0)),
            )
            for a in actions
        ]
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise PlanFormatError(f"bad action entry in JSON plan: {exc}", SourceLocation(file, 1, 1)) from None
    items.sort(key=lambda i: i.start)
    return Plan(items=items)
