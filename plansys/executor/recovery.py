"""Recovery: what the engine does after a failure, an invalidating KB change or a missed goal.

Policy (PlanSys2 3.0 plus replanning, which PlanSys2 lacks):

1. the failed action's KB footprint is repaired by the engine before we get here (its
   at-start effects rolled back, or the facts its executor reported written);
2. ``on_failure="cancel"`` cancels every running action (each rolled back the same way);
   ``"keep"`` lets them finish but starts nothing new;
3. when no action runs any more, the planner is asked for a plan from the knowledge base
   as it is now, up to ``max_replans`` times; every attempt emits a ``replan`` event with
   its count. Without a planner or with the budget spent, the execution fails with the
   reason of the first failure.

The planner is either an object with ``solve(domain, problem) -> PlanResult`` (the team's
:class:`plansys.planner.Planner`) or a callable ``(domain_expert, problem_expert) -> Plan |
PlanResult | None``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from plansys.executor.graph import ActionSpec, PlanRejected, build_graph

if TYPE_CHECKING:  # pragma: no cover
    from plansys.executor.engine import Executor

__all__ = ["on_failure", "on_external_change", "on_goal_missed", "replan", "solve", "remaining_plan_problem"]


def _can_replan(ex: Executor) -> bool:
    return ex.planner is not None and ex.replans < ex.max_replans


def on_failure(ex: Executor, reason: str) -> None:
    """An action failed (its KB footprint is already repaired)."""
    if ex.done:
        return
    if ex._halted:  # already recovering: a second failure while waiting for "keep" runs
        if not ex._running:
            ex.clock.call_soon_threadsafe(lambda: replan(ex, ex._halt_reason))
        return
    if not _can_replan(ex):
        budget = (
            ""
            if ex.planner is None or ex.max_replans == 0
            else f" (replanning budget of {ex.max_replans} spent)"
        )
        ex._cancel_all(f"plan failed: {reason}")
        ex._finish("failed", reason + budget)
        return
    _halt(ex, reason)


def _halt(ex: Executor, reason: str) -> None:
    ex._halted = True
    ex._halt_reason = reason
    for r in ex._runs:
        if r.timer is not None:
            r.timer.cancel()
            r.timer = None
    ex._cond_wait.clear()
    if ex.on_failure == "cancel":
        ex._cancel_all(f"cancelled for replanning after: {reason}")
    else:  # held ends waiting for something that will not happen now: apply them
        ex._settle_holds(False, f"recovering after: {reason}")
    if not ex._running:
        # defer: we may be deep inside a callback of the failed action
        ex.clock.call_soon_threadsafe(lambda: replan(ex, reason))


def replan(ex: Executor, reason: str) -> None:
    """Drop what is left of the current plan and install a new one from the KB."""
    if ex.done or not ex._halted or ex._running:
        return
    ex.replans += 1
    ex._emit("replan", None, message=reason, data={"count": ex.replans})
    for r in ex._runs:
        if r.rec.state == "waiting":
            r.rec.state = "cancelled"
            r.rec.message = f"dropped by replan {ex.replans}"
    ex._settle_holds(True, f"replanning after: {reason}")  # ends held for the old plan
    plan = solve(ex, reason)
    if plan is None:
        ex._finish("failed", f"{reason}; replan {ex.replans} found no plan")
        return
    ex._halted = False
    try:
        ex._install(plan)
    except PlanRejected as exc:
        ex._finish("failed", f"{reason}; the new plan was rejected: {exc.message}")
        return
    ex._start_ready()


def solve(ex: Executor, why: str):
    """Ask the planner for a plan from the current KB; None when there is none."""
    planner = ex.planner
    if planner is None:
        return None
    try:
        if hasattr(planner, "solve"):
            domain = _domain_of(ex.de)
            problem = ex.pe.to_problem()
            res = planner.solve(domain, problem)
        else:
            res = planner(ex.de, ex.pe)
    except Exception as exc:  # a crashing planner is a failed replan, not a dead engine
        ex._last_planner_error = f"{type(exc).__name__}: {exc}"
        return None
    if res is None:
        return None
    if hasattr(res, "status") and hasattr(res, "plan"):
        if res.status != "solved":
            ex._last_planner_error = f"{res.status}: {getattr(res, 'message', '')}".strip(": ")
            return None
        return res.plan
    return res


def _domain_of(de: Any) -> Any:
    for attr in ("domain", "merged", "merged_domain"):
        d = getattr(de, attr, None)
        if d is not None:
            return d() if callable(d) else d
    f = getattr(de, "to_domain", None)
    if callable(f):
        return f()
    raise AttributeError("the domain expert exposes no merged domain (domain / to_domain())")


def remaining_plan_problem(ex: Executor) -> str | None:
    """Why the rest of the current plan can no longer work from the KB as it is, or None.

    The not-started actions (whole footprint) and the running ones (their over-all and
    at-end parts) are swept again with the graph builder against the live facts."""
    specs: list[ActionSpec] = []
    for r in ex._runs:
        s, st = r.spec, r.rec.state
        if st == "waiting":
            specs.append(
                ActionSpec(
                    len(specs),
                    s.name,
                    s.args,
                    s.start,
                    s.duration,
                    s.reads_start,
                    s.reads_overall,
                    s.reads_end,
                    s.writes_start,
                    s.writes_end,
                    s.strict_start,
                    s.strict_overall,
                    s.strict_end,
                )
            )
        elif st in ("running", "dispatching", "succeeded-pending-end"):
            specs.append(
                ActionSpec(
                    len(specs),
                    s.name,
                    s.args,
                    s.start,
                    s.duration,
                    (),
                    s.reads_overall,
                    s.reads_end,
                    (),
                    s.writes_end,
                    frozenset(),
                    s.strict_overall,
                    s.strict_end,
                )
            )
    if not specs:
        return None
    try:
        build_graph(specs, ex.kb.state.facts, reduce=False, volatile=ex._volatile())
    except PlanRejected as exc:
        return exc.message
    return None


def on_external_change(ex: Executor) -> None:
    """The KB was changed by someone else: replan when the remaining plan broke."""
    if not _can_replan(ex) or ex._halted:
        return
    problem = remaining_plan_problem(ex)
    if problem is None:
        return
    _halt(ex, f"an external change to the knowledge base invalidated the plan: {problem}")


def on_goal_missed(ex: Executor) -> None:
    """Every action succeeded but the goal does not hold (e.g. the world drifted)."""
    unmet = ex.kb.unmet_goal()
    reason = "all actions succeeded but the goal does not hold" + (f": {unmet}" if unmet else "")
    if not _can_replan(ex):
        ex._finish("failed", reason)
        return
    _halt(ex, reason)
