"""Replanning: what the execution does when an action fails, the goal is missed at the end
of a plan or someone else's change to the knowledge base breaks what is left of the plan.

:class:`~plansys.execution.recovery.Recovery` decides (replan or give up, within
``max_replans``); this class acts on its verdicts: it halts the plan (nothing more starts;
``on_failure="cancel"`` cancels the running actions, ``"keep"`` lets them finish), and once
none runs drops the never-started actions, asks for a new plan and installs it.

Why apart from the engine: halting, waiting for the running actions and installing a new
plan is one job with its own order of steps; the engine wires the hand-offs (``prepare``,
``finish``, ``guarded``) so this module imports none of its callers.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from plansys.execution.current import EnginePart, EngineParts
from plansys.execution.dispatcher import Dispatcher
from plansys.execution.ends import ActionEnds
from plansys.execution.graph import PlanRejected
from plansys.execution.kb import KB
from plansys.execution.prepare import PreparedPlan, paused_gc
from plansys.execution.recovery import Recovery, Verdict, remaining_plan_problem
from plansys.execution.states import ActionState

__all__ = ["Replanning"]

WAITING, DISPATCHING, RUNNING, HELD = (
    ActionState.WAITING,
    ActionState.DISPATCHING,
    ActionState.RUNNING,
    ActionState.HELD,
)
CANCELLED = ActionState.CANCELLED


class Replanning(EnginePart):
    """Acts on ``recovery``'s verdicts for the execution whose state is ``parts.current``.

    ``de`` / ``pe``: what the planner plans from; ``on_failure``: ``"cancel"`` or ``"keep"``
    the running actions while replanning; ``replan_on_change``: replan when an external KB
    change breaks the rest of the plan; ``prepare(plan) -> PreparedPlan`` (raises
    :class:`PlanRejected`), ``finish(status, message)``, ``guarded(fn)`` (``fn`` as a clock
    callback whose exception fails the run): the engine's."""

    __slots__ = (
        "recovery",
        "ends",
        "dispatcher",
        "kb",
        "de",
        "pe",
        "on_failure",
        "replan_on_change",
        "prepare",
        "finish",
        "guarded",
    )

    def __init__(
        self,
        parts: EngineParts,
        recovery: Recovery,
        ends: ActionEnds,
        dispatcher: Dispatcher,
        kb: KB,
        de: Any,
        pe: Any,
        *,
        on_failure: str,
        replan_on_change: bool,
        prepare: Callable[[Any], PreparedPlan],
        finish: Callable[[str, str], None],
        guarded: Callable[[Callable[[], Any]], Callable[[], None]],
    ) -> None:
        super().__init__(parts)
        self.recovery = recovery
        self.ends = ends
        self.dispatcher = dispatcher
        self.kb = kb
        self.de = de
        self.pe = pe
        self.on_failure = on_failure
        self.replan_on_change = replan_on_change
        self.prepare = prepare
        self.finish = finish
        self.guarded = guarded

    def after_external_change(self) -> None:
        """Someone else changed the KB: halt to replan when what is left of the plan no
        longer works (and replanning on such changes is on and possible)."""
        cur = self.current
        if not cur.halted and not cur.done and self.replan_on_change:
            if self.recovery.can_replan:
                verdict = self.recovery.on_external_change(self.remaining_plan_problem())
                if verdict is not None:
                    self.halt(verdict.message)

    def remaining_plan_problem(self) -> str | None:
        """Why what is left of the plan no longer works from the live facts (None: it does)."""
        left = [
            (r.spec, r.rec.state is not WAITING)
            for r in self.current.runs
            if r.rec.state in (WAITING, RUNNING, DISPATCHING, HELD)
        ]
        return remaining_plan_problem(left, self.kb.state.facts, self.writes.volatile())

    def after_failure(self, reason: str) -> None:
        """An action failed (``reason``): replan or fail the run as recovery says (while
        already recovering, replan once the last running action stopped)."""
        if self.current.done:
            return
        if self.current.halted:  # already recovering: a second failure while waiting for "keep" runs
            if not self.current.running:
                self.clock.call_soon_threadsafe(self.guarded(lambda: self.replan(self.current.halt_reason)))
            return
        self.apply_verdict(self.recovery.on_failure(reason), f"plan failed: {reason}")

    def apply_verdict(self, verdict: Verdict, cancel_reason: str) -> None:
        """Halt to replan, or cancel everything (``cancel_reason``) and fail the run."""
        if verdict.replan:
            self.halt(verdict.message)
        else:
            self.ends.cancel_all(cancel_reason)
            self.finish("failed", verdict.message)

    def halt(self, reason: str) -> None:
        """Stop starting actions; cancel or keep the running ones; replan once none runs."""
        self.current.halted = True
        self.current.halt_reason = reason
        self.current.cancel_timers()
        self.current.cond_wait.clear()
        if self.on_failure == "cancel":
            self.ends.cancel_all(f"cancelled for replanning after: {reason}")
        else:  # held ends waiting for something that will not happen now: apply them
            self.ends.settle(False, f"recovering after: {reason}")
        if not self.current.running:
            # defer: we may be deep inside a callback of the failed action
            self.clock.call_soon_threadsafe(self.guarded(lambda: self.replan(reason)))

    def replan(self, reason: str) -> None:
        """Drop what is left of the current plan and install a new one from the KB."""
        if self.current.done or not self.current.halted or self.current.running:
            return
        count = self.recovery.replans + 1
        dropped = [r.rec.id for r in self.current.runs if r.rec.state is WAITING]
        for r in self.current.runs:
            if r.rec.state is WAITING:
                self.life.change(r.rec, CANCELLED, f"dropped by replan {count}", emit=False)
        self.ends.settle(True, f"replanning after: {reason}")  # ends held for the old plan
        plan = self.recovery.replan(self.de, self.pe)
        prepared, problem = None, f"replan {self.recovery.replans} found no plan"
        if plan is not None:
            try:
                with paused_gc():
                    prepared = self.prepare(plan)
            except PlanRejected as exc:
                problem = f"the new plan was rejected: {exc.message}"
        self.life.event(
            "replan",
            reason,
            {"count": self.recovery.replans, "dropped": dropped},
            plan=()
            if prepared is None or not self.life.bus  # (the journal's replan record has no plan)
            else self.current.planned(prepared),
        )
        if prepared is None:
            self.finish("failed", f"{reason}; {problem}")
            return
        self.current.halted = False
        with paused_gc():
            self.current.install(prepared)
        self.dispatcher.start_ready()
