"""The one result type every engine family returns: :class:`Outcome`.

Kairos (:mod:`plansys.planner.kairos_engine`), the in-process search
(:mod:`plansys.planner.native_search`), a UP engine in a warm worker
(:func:`plansys.planner.engines.solve_in_process`) and every strategy built on them
(:mod:`plansys.planner.strategies`) answer with an :class:`Outcome`; the portfolio reads
nothing else, and :attr:`plansys.planner.plan.PlanResult.attempts` is the list of them.

Why one type (unified-planning's ``PlanGenerationResult`` is the model): the portfolio's
fall-through rules read the same typed fields whoever answered, and an engine's own
counters stay in :attr:`Outcome.stats`, which no rule reads.

A dataclass, not a pydantic model: it is made on every warm solve (a few microseconds
matter there) and pickled between a worker and its parent.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Literal

if TYPE_CHECKING:
    from plansys.planner.plan import Plan

Status = Literal["solved", "unsolvable", "timeout", "memout", "unsupported", "error", "cancelled", "not-run"]
# the statuses an answer (a PlanResult) may have; "cancelled" and "not-run" only describe attempts
ANSWER_STATUSES = ("solved", "unsolvable", "timeout", "memout", "unsupported", "error")


@dataclass(slots=True)
class Outcome:
    """How one engine's (or one strategy's) try at a problem ended.

    ``status``: solved / unsolvable / timeout / memout / unsupported / error, or, for an
    attempt a race stopped or never started, cancelled / not-run. ``engine``: who answered
    (``kairos``, ``native``, ``aries``, ... or ``auto`` for a summary of several).
    ``plan``: the plan (validated once a strategy returns it). ``proved``: an
    ``unsolvable`` that is a proof (not "no plan found"). ``self_overlap_caveat``: the
    proof assumes no durative action overlaps itself (Kairos, as POPF). ``searched``: the
    status is the engine's own answer after its search ran to its end (False when it
    refused the input or its plan was rejected: then the status is plansys's, and the
    portfolio prefers the other strategies' words). ``time_s``: wall time of the attempt
    (None: it never ran, or was stopped before it answered). ``steps``: the compilations
    applied (UP engines). ``validated_by`` / ``validators_disagree``: which validators
    accepted the plan, and what each said when they differed. ``rejected_plans``: why
    plans the engine found were rejected. ``stats``: the engine's own counters and flags
    (Kairos: ``ground_ms``, ``search_ms``, ``expanded``, ``plans``, ``shifted``,
    ``partner`` (``lama`` or ``refused``), ``partner_found``, ``partner_decision``,
    ``first_plan_after_budget``; native: ``expanded``; UP:
    ``engine_time_s``, ``worker_time_s``), for people and benchmarks, never for the policy.
    ``explain``: what the strategy did, a line each (the technique, the task's size before and
    after each pass; ``plansys plan --explain`` prints them).
    """

    status: Status
    engine: str
    plan: Plan | None = None
    message: str = ""
    time_s: float | None = 0.0
    proved: bool = False
    self_overlap_caveat: bool = False
    searched: bool = True
    peak_memory_mb: float | None = None
    peak_concurrency: int | None = None
    steps: tuple[str, ...] = ()
    validated_by: tuple[str, ...] = ()
    validators_disagree: dict | None = None
    rejected_plans: list[str] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)
    explain: list[str] = field(default_factory=list)

    @property
    def solved(self) -> bool:
        return self.status == "solved" and self.plan is not None

    def to_dict(self) -> dict:
        """A plain dict (for JSON and logs); the plan as its list of actions."""
        out = asdict(self)
        out["plan"] = self.plan.actions_json() if self.plan is not None else None
        return out


def summarise(attempts: list[Outcome], engine: str) -> Outcome:
    """One answer for attempts none of which solved the problem, named ``engine``.

    Its status: timeout when any timed out, else memout, else unsolvable, else unsupported
    when every attempt was unsupported or never ran, else error (the in-process search's
    attempts count only in the message: its budget is a fraction of the limit). Its
    message lists every attempt with its words."""
    statuses = [a.status for a in attempts if a.engine != "native"]
    message = "; ".join(
        f"{a.engine}: {a.status}" + (f" ({a.message})" if a.message else "") for a in attempts
    )
    if "timeout" in statuses:
        status = "timeout"
    elif "memout" in statuses:  # a worker hit its memory limit (planner.worker)
        status = "memout"
    elif "unsolvable" in statuses:
        status = "unsolvable"
    elif statuses and all(s in ("unsupported", "not-run") for s in statuses):
        status = "unsupported"
    else:
        status = "error"
    return Outcome(status, engine, message=message, time_s=None)
