"""The current plan of one execution: its actions' runtime records, and installing a plan.

Why apart from the engine: the dispatcher, the action ends and the replanning all read and
change the same bookkeeping (which actions run, wait for a condition or are held; how many
are left; whether the execution is halted or over). Keeping it in one object that none of
them owns lets each collaborator do one job over shared, plain state (clock thread only).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

from plansys.execution.checks import ActionChecks
from plansys.execution.condition_watch import ConditionWatch
from plansys.execution.driver import ActionDriver, Ticker
from plansys.execution.events import PlannedAction
from plansys.execution.graph import ActionSpec, Dependency, ExecutionGraph
from plansys.execution.holds import EndHolds
from plansys.execution.lifecycle import Lifecycle
from plansys.execution.phases import ActionPhases, Footprint
from plansys.execution.prepare import PreparedPlan
from plansys.execution.states import ActionRecord, ActionState
from plansys.execution.stn import STN
from plansys.execution.writes import ActionWrites

__all__ = ["ActionRun", "CurrentPlan", "EngineParts", "EnginePart"]

AFTER_END = Dependency.AFTER_END


class ActionRun:
    """Runtime bookkeeping of one action of the current plan (plain slots: hot path).

    ``i``: graph index; ``rec``: its record; ``spec`` / ``ph`` / ``fp``: what the plan says
    it is, its conditions and effects by phase, what it reads and writes; ``deps_left``:
    predecessors not yet released; ``driver``: its dispatch (None before); ``timer``: its
    pending start, start-wait or overrun timer; ``applied_start`` / ``prior``: its at-start
    write and what it overwrote; ``ready``: its dependencies were all met."""

    __slots__ = (
        "i",
        "rec",
        "spec",
        "ph",
        "fp",
        "deps_left",
        "driver",
        "timer",
        "applied_start",
        "prior",
        "ready",
    )

    def __init__(self, i: int, rec: ActionRecord, spec: ActionSpec, ph: ActionPhases, fp: Footprint) -> None:
        self.i = i
        self.rec = rec
        self.spec = spec
        self.ph = ph
        self.fp = fp
        self.deps_left = 0
        self.driver: ActionDriver | None = None
        self.timer: Any = None
        self.applied_start = False
        self.prior: tuple[dict, dict] = ({}, {})
        self.ready = False


class CurrentPlan:
    """The shared state of one execution (clock thread only).

    ``records``: every action record of every installed plan, in order; ``graph``, ``stn``,
    ``holds``, ``runs`` (by graph index), ``by_id`` (by action id), ``revision`` and ``t0``
    (clock time of installation): the current plan; ``running``: runs whose executor runs;
    ``cond_wait``: runs waiting for an at-start condition; ``unfinished``: runs of the
    current plan not yet succeeded; ``halted`` / ``halt_reason``: nothing starts while the
    execution recovers; ``done``: the execution is over. ``life`` publishes ``plan_accepted``."""

    __slots__ = (
        "life",
        "records",
        "graph",
        "stn",
        "holds",
        "runs",
        "by_id",
        "running",
        "cond_wait",
        "revision",
        "next_id",
        "t0",
        "unfinished",
        "halted",
        "halt_reason",
        "done",
    )

    def __init__(self, life: Lifecycle) -> None:
        self.life = life
        self.records: list[ActionRecord] = []
        self.graph: ExecutionGraph | None = None
        self.stn: STN | None = None
        self.holds = EndHolds(())
        self.runs: list[ActionRun] = []
        self.by_id: dict[int, ActionRun] = {}
        self.running: dict[int, ActionRun] = {}
        self.cond_wait: dict[int, ActionRun] = {}
        self.revision = 0
        self.next_id = 0
        self.t0 = 0.0
        self.unfinished = 0
        self.halted = False
        self.halt_reason = ""
        self.done = False

    @property
    def published(self) -> bool:
        """Does anyone hear the plan (a subscriber or a journal)? Else it is not built."""
        return bool(self.life.bus) or self.life.journal is not None

    def planned(self, prepared: PreparedPlan) -> tuple[PlannedAction, ...]:
        """The plan as monitors see it, with the action ids :meth:`install` will give."""
        n = self.next_id
        return tuple(
            PlannedAction(n + k, s.name, s.args, s.start, s.duration)
            for k, s in enumerate(prepared.graph.specs)
        )

    def plan_rows(self, prepared: PreparedPlan) -> list[tuple]:
        """:meth:`planned` as plain ``(action_id, name, args, start, duration)`` tuples: what
        a journal records (a frozen dataclass an action is most of that record's cost)."""
        n = self.next_id
        return [(n + k, s.name, s.args, s.start, s.duration) for k, s in enumerate(prepared.graph.specs)]

    def install(self, prepared: PreparedPlan) -> None:
        """Make ``prepared`` the current plan (records, runs, event ``plan_accepted``; a
        journal without a subscriber gets its :meth:`plan_rows`)."""
        if self.life.bus:
            planned: Any = self.planned(prepared)
        else:
            planned = self.plan_rows(prepared) if self.life.journal is not None else ()
        graph = prepared.graph
        self.revision += 1
        runs: list[ActionRun] = []
        for s, ph, fp in zip(graph.specs, prepared.phases, prepared.footprints):
            rec = ActionRecord(self.next_id, s.name, s.args, s.start, s.duration, plan_revision=self.revision)
            self.next_id += 1
            self.records.append(rec)
            r = ActionRun(s.index, rec, s, ph, fp)
            r.deps_left = len(graph.preds[s.index])
            runs.append(r)
            self.by_id[rec.id] = r
        self.unfinished = len(runs)
        self.graph = graph
        self.stn = prepared.stn
        self.runs = runs
        self.holds = EndHolds(graph.end_deps)
        self.t0 = self.life.clock.now()
        n_end = sum(len(d) for d in graph.end_deps)
        self.life.event(
            "plan_accepted",
            f"{len(runs)} actions, {len(graph.edges)} dependencies"
            + (f", {n_end} end dependencies" if n_end else ""),
            {
                "revision": self.revision,  # also Event.revision; kept in data for JSON-lines readers
                "actions": len(runs),
                "dependencies": len(graph.edges),
                "end_dependencies": n_end,
                "temporal_constraints": len(prepared.stn.ew),
            },
            revision=self.revision,
            plan=planned,
        )

    def release(self, r: ActionRun, dep: Dependency, ready: Callable[[ActionRun], Any]) -> None:
        """``r`` started or ended (``dep``): call ``ready`` on each successor that waited
        only for that, as its count reaches zero (nothing for the end of an action that
        never started)."""
        if dep is AFTER_END and r.i not in self.holds.started:
            return
        runs = self.runs
        for s, d in self.graph.succs[r.i]:  # type: ignore[union-attr]
            if d is dep:
                sr = runs[s]
                sr.deps_left -= 1
                if sr.deps_left == 0:
                    ready(sr)

    def states(self) -> dict[int, ActionState]:
        """State of every action of the current plan, by execution-graph index."""
        return {r.i: r.rec.state for r in self.runs}

    def cancel_timers(self) -> None:
        """Cancel every run's pending timer (start, start-wait or overrun)."""
        for r in self.runs:
            if r.timer is not None:
                r.timer.cancel()
                r.timer = None


class EngineParts(NamedTuple):
    """What the engine's collaborators share: the execution's state (``current``), its clock,
    the life cycle that changes states and publishes events, the condition watch, the
    condition checks, the KB writes and the executors' ticker."""

    current: CurrentPlan
    clock: Any
    life: Lifecycle
    watch: ConditionWatch
    checks: ActionChecks
    writes: ActionWrites
    ticker: Ticker


class EnginePart:
    """Base of a collaborator of the engine: the :class:`EngineParts` as attributes (plain
    slots: the collaborators are the engine's hot path)."""

    __slots__ = EngineParts._fields

    def __init__(self, parts: EngineParts) -> None:
        self.current, self.clock, self.life, self.watch, self.checks, self.writes, self.ticker = parts
