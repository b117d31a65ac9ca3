"""Any plan -> an equivalent py_trees tree, with PlanSys2's per-action pattern.

Why: PlanSys2 executes plans by compiling them into a behaviour tree; having the same
bridge here lets the BT front-end run *any* plan (not only the hand-written social trees)
and shows both execution paths reach the same final state. Per plan action ``a`` the tree
holds one branch::

    Sequence(memory) "a"
      WaitForDependencies   RUNNING until every predecessor in the execution graph has
                            ended ("es") or started ("ss"), as the executor's graph says
      CheckAtStart          FAILURE (naming the literal) if a's at-start condition fails
      ApplyAtStart          a's at-start effects, one KB transaction
      Parallel(on action) "run a"
        CheckOverAll        RUNNING while a's over-all condition holds, else FAILURE
        ExecuteAction       a's action executor (from the registry) through the plugin API
      CheckAtEnd            FAILURE if a's at-end condition fails
      ApplyAtEnd            a's at-end effects

and the root runs every branch in parallel (success when all succeed, failure at the first
failing branch). Dependencies come from :func:`plansys.executor.graph.build_graph` over the
same footprints the executor uses, and conditions/effects are the domain expert's compiled
ones: one semantics for both paths.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import py_trees

from plansys.executor.api import ActionContext, Feedback
from plansys.executor.api import Status as ExStatus

Status = py_trees.common.Status


class _Shared:
    """State all branches of one plan tree share (started/ended actions, KB, clock)."""

    def __init__(self, de: Any, pe: Any, clock: Any, registry: Any, skills: Any) -> None:
        self.de, self.pe, self.clock, self.registry, self.skills = de, pe, clock, registry, skills
        self.started: set[int] = set()
        self.ended: set[int] = set()
        self.failures: list[str] = []
        self._next_id = 0

    def new_id(self) -> int:
        self._next_id += 1
        return self._next_id


class WaitForDependencies(py_trees.behaviour.Behaviour):
    def __init__(self, shared: _Shared, preds: list[tuple[int, str]], label: str) -> None:
        super().__init__(f"wait deps of ({label})")
        self.shared, self.preds = shared, preds

    def update(self) -> Status:
        s = self.shared
        for p, dep in self.preds:
            if (dep == "es" and p not in s.ended) or (dep != "es" and p not in s.started):
                return Status.RUNNING
        return Status.SUCCESS


class CheckCondition(py_trees.behaviour.Behaviour):
    """At-start / at-end check: SUCCESS if it holds, FAILURE naming the first unmet literal."""

    def __init__(self, shared: _Shared, cond: Any, duration: float, name: str) -> None:
        super().__init__(name)
        self.shared, self.cond, self.duration = shared, cond, duration

    def update(self) -> Status:
        if self.cond is None or self.cond.holds(self.shared.pe.state, self.duration):
            return Status.SUCCESS
        msg = f"{self.name}: {self.cond.explain(self.shared.pe.state, self.duration)}"
        self.feedback_message = msg
        self.shared.failures.append(msg)
        return Status.FAILURE


class CheckOverAll(CheckCondition):
    """Guards the running action: RUNNING while the over-all condition holds."""

    def update(self) -> Status:
        st = super().update()
        return Status.RUNNING if st == Status.SUCCESS else st


class ApplyEffects(py_trees.behaviour.Behaviour):
    def __init__(
        self, shared: _Shared, effects: Any, duration: float, name: str, on_done: Callable[[], None]
    ) -> None:
        super().__init__(name)
        self.shared, self.effects, self.duration, self._on_done = shared, effects, duration, on_done

    def update(self) -> Status:
        pe = self.shared.pe
        if self.effects is not None:
            pe.apply_changes(self.effects.changes(pe.state, self.duration))
        self._on_done()
        return Status.SUCCESS


class ExecuteAction(py_trees.behaviour.Behaviour):
    """Runs the action's executor plugin; reports arrive through the ActionContext."""

    def __init__(self, shared: _Shared, name: str, args: tuple[str, ...], duration: float) -> None:
        super().__init__(f"({' '.join((name, *args))})")
        self.shared, self.action, self.args, self.duration = shared, name, args, duration
        self.executor: Any = None
        self.outcome: Feedback | None = None

    def initialise(self) -> None:
        s = self.shared
        self.outcome = None
        cands = s.registry.candidates(self.action, self.args)
        factory = cands[0].factory if cands else s.registry.fallback
        if factory is None:
            self.outcome = Feedback(ExStatus.FAILED, None, f"no executor for {self.name}")
            return
        self.executor = factory()
        ctx = ActionContext(
            s.new_id(), self.action, self.args, self.duration, s.clock, s.pe, s.skills, self._report
        )
        self.executor.start(self.args, ctx)

    def _report(self, _aid: int, fb: Feedback) -> None:
        if fb.status is not ExStatus.RUNNING and self.outcome is None:
            self.outcome = fb

    def update(self) -> Status:
        fb = self.outcome
        if fb is None and self.executor is not None:
            t = self.executor.tick()
            if isinstance(t, ExStatus):
                t = Feedback(t)
            if isinstance(t, Feedback) and t.status is not ExStatus.RUNNING:
                fb = self.outcome = t
        if fb is None:
            return Status.RUNNING
        if fb.status is ExStatus.SUCCEEDED:
            return Status.SUCCESS
        self.feedback_message = fb.message
        self.shared.failures.append(f"{self.name}: {fb.message}")
        return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.executor is not None and self.outcome is None:
            self.executor.cancel()


def plan_to_tree(
    de: Any, pe: Any, plan: Any, clock: Any, registry: Any, skills: Any = None
) -> tuple[py_trees.behaviour.Behaviour, _Shared]:
    """Build the tree for ``plan`` against the live KB ``pe`` (see module docstring)."""
    from plansys.executor.graph import ActionSpec, build_graph
    from plansys.executor.kb import footprint

    shared = _Shared(de, pe, clock, registry, skills)
    items = sorted(getattr(plan, "items", plan), key=lambda it: it.start)
    specs, grounds = [], {}
    for i, it in enumerate(items):
        name, args = it.name.lower(), tuple(a.lower() for a in it.args)
        g = de.ground(name, list(args))
        fp = footprint(g)
        spec = ActionSpec(
            i,
            name,
            args,
            float(it.start),
            float(it.duration),
            fp.reads_start,
            fp.reads_overall,
            fp.reads_end,
            fp.writes_start,
            fp.writes_end,
            fp.strict_start,
            fp.strict_overall,
            fp.strict_end,
        )
        specs.append(spec)
        grounds[id(spec)] = g
    graph = build_graph(specs, pe.state.facts)
    branches = []
    for s in graph.specs:
        g = grounds[id(s)]
        i, d = s.index, s.duration
        label = s.label
        execute = ExecuteAction(shared, s.name, s.args, d)
        run = py_trees.composites.Parallel(
            f"run ({label})",
            policy=py_trees.common.ParallelPolicy.SuccessOnSelected(children=[execute], synchronise=False),
            children=[CheckOverAll(shared, g.over_all, d, f"over all ({label})"), execute],
        )
        branches.append(
            py_trees.composites.Sequence(
                f"({label})",
                memory=True,
                children=[
                    WaitForDependencies(shared, list(graph.preds[i]), label),
                    CheckCondition(shared, g.at_start, d, f"at start ({label})"),
                    ApplyEffects(
                        shared,
                        g.effects_start,
                        d,
                        f"apply at start ({label})",
                        lambda i=i: shared.started.add(i),
                    ),
                    run,
                    CheckCondition(shared, g.at_end, d, f"at end ({label})"),
                    ApplyEffects(
                        shared, g.effects_end, d, f"apply at end ({label})", lambda i=i: shared.ended.add(i)
                    ),
                ],
            )
        )
    root = py_trees.composites.Parallel(
        "plan", policy=py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True), children=branches
    )
    return root, shared


def execute_plan_tree(
    de: Any,
    pe: Any,
    plan: Any,
    clock: Any = None,
    registry: Any = None,
    skills: Any = None,
    tick_period: float = 0.1,
    timeout_s: float = 3600.0,
) -> tuple[str, list[str], Any]:
    """Build and tick the plan's tree on ``clock`` until it ends; returns (status, failures, root).

    ``registry`` defaults to dry-run executors (every action succeeds after its planned
    duration on the clock), which is how corpus plans are checked without a robot.
    """
    from plansys.executor.clock import SimClock
    from plansys.executor.dryrun import dry_run_registry

    clock = clock if clock is not None else SimClock()
    registry = registry if registry is not None else dry_run_registry()
    root, shared = plan_to_tree(de, pe, plan, clock, registry, skills)
    tree = py_trees.trees.BehaviourTree(root)
    done = lambda: root.status in (Status.SUCCESS, Status.FAILURE)  # noqa: E731

    def tick() -> None:
        if not done():
            tree.tick()

    timer = clock.call_every(tick_period, tick)
    tick()
    clock.run_until(done, timeout=timeout_s)
    timer.cancel()
    status = (
        "succeeded"
        if root.status == Status.SUCCESS
        else "failed"
        if root.status == Status.FAILURE
        else "timeout"
    )
    if status == "timeout":
        root.stop(Status.INVALID)
    return status, shared.failures, root
