"""Run a PDDL mission in the embedded world: knowledge base, planner, executor, sim clock.

Flow (PlanSys2's, without ROS): the problem is loaded into a
:class:`~plansys.problem_expert.ProblemExpert` *without* its goal; mission start is the
moment the goal is written into the knowledge base; the
:class:`~plansys.execution.engine.Executor` asks the planner for a plan, builds the
execution graph and dispatches the social action executors (entry points), which drive
the navigation skill; the world steps on the same simulated clock.

Replanning is the planner's business, not a script's: when a dialog request enters the
knowledge base (:mod:`plansys.apps.socialnav.dialog_bridge`) it adds a fact and a goal conjunct;
a running execution replans when its goal is missed, and an idle mission (goal reached,
interaction still going on) starts a new execution as soon as the goal stops holding.

Reaction-time breakdown (wall clock, ``time.perf_counter``): ``start`` (goal set) →
``planned`` (planner returned) → ``graph_built`` (plan accepted: graph built and
checked) → ``issue`` (first executor's ``start``) → ``goal_active`` (navigation goal
accepted by the skill) → first non-zero velocity command at the robot base.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from plansys.apps.socialnav.deliberation import DeliberationClock
from plansys.resources import domain_file, problem_file

# shipped as package data (plansys.domains / plansys.problems): found after a wheel install too
DOMAIN = domain_file("social_nav.pddl")
APPROACH_PROBLEM = problem_file("approach.pddl")
DIALOG_PROBLEM = problem_file("dialog.pddl")


class TimedPlanner:
    """Wraps a planner to record when each ``solve`` returned (reaction breakdown) and, on a
    charging :class:`~plansys.apps.socialnav.deliberation.DeliberationClock`, to charge the
    planning call (its measured time, or the cost model's price for a call returning that
    many actions) to the simulated world before the plan can be dispatched."""

    def __init__(self, planner: Any, world: Any) -> None:
        self.planner = planner
        self.world = world
        self.calls: list[tuple[float, float, str]] = []  # (seconds, perf_counter at end, status)

    def solve(self, domain: Any, problem: Any, timeout: float | None = None) -> Any:
        t0 = time.perf_counter()
        res = (
            self.planner.solve(domain, problem)
            if timeout is None
            else self.planner.solve(domain, problem, timeout=timeout)
        )
        t1 = time.perf_counter()
        clock = self.world.clock
        if isinstance(clock, DeliberationClock):
            plan = getattr(res, "plan", None)
            clock.charge_planning(t1 - t0, len(plan.items) if plan is not None else 0)
        self.world.reaction.mark("planned", t1)
        self.calls.append((t1 - t0, t1, res.status))
        return res

    def close(self) -> None:
        close = getattr(self.planner, "close", None)  # a user's planner object may have none
        if close is not None:
            close()


@dataclass
class MissionResult:
    status: str  # "succeeded" | "failed" | "timeout"
    sim_time_s: float
    executions: list[Any] = field(default_factory=list)  # ExecutionResult per execution
    log: Any = None  # ExecutionLog over all executions
    reaction: dict = field(default_factory=dict)
    message: str = ""

    @property
    def succeeded(self) -> bool:
        return self.status == "succeeded"

    def executed(self) -> list[str]:
        """Labels of the actions that succeeded, in the order they finished."""
        out = []
        for ex in self.executions:
            for rec in sorted(
                ex.actions, key=lambda r: r.finished if r.finished is not None else float("inf")
            ):
                if rec.state == "succeeded":
                    out.append(rec.label)
        return out


class PddlMission:
    """One PDDL mission over a :class:`~plansys.apps.socialnav.world_setup.SocialWorld`."""

    def __init__(
        self,
        world: Any,
        problem: str | Path = APPROACH_PROBLEM,
        domains: Iterable[str | Path] = (DOMAIN,),
        planner: Any = "native",
        max_replans: int = 20,
        tick_period: float = 0.1,
        registry: Any = None,
        executor_names: Iterable[str] | None = None,
    ) -> None:
        from plansys.domain_expert import DomainExpert
        from plansys.execution.log import ExecutionLog
        from plansys.mission import MissionSpec, build_mission
        from plansys.problem_expert import ProblemExpert

        self.world = world
        self.de = DomainExpert(*[str(d) for d in domains])
        self.pe = ProblemExpert(self.de)
        self.pe.load_problem(str(problem))
        self.goal = self.pe.goal
        self.pe.clear_goal()
        self.registry = registry if registry is not None else self._registry(executor_names)
        self.planner = TimedPlanner(_make_planner(planner), world)
        self.max_replans = max_replans
        self.tick_period = tick_period
        self.mission = build_mission(  # the study's world, on its clock: no provider asked
            MissionSpec(max_replans=max_replans),
            self.de,
            self.pe,
            clock=world.clock,
            registry=self.registry,
            world=world,
        )
        self.log = ExecutionLog()
        self.executions: list[Any] = []
        self._executor: Any = None

    def _registry(self, names: Iterable[str] | None) -> Any:
        from plansys.execution.registry import ExecutorRegistry

        reg = ExecutorRegistry()
        wanted = set(names) if names is not None else set(self.de.durative_actions()) | set(self.de.actions())
        from plansys.execution.registry import ENTRY_POINT_GROUP
        from plansys.plugins import cached_entry_points

        eps = cached_entry_points(ENTRY_POINT_GROUP)  # once per process, not once per trial
        reg.load_entry_points(names=sorted(wanted & {ep.name for ep in eps}), entry_points=eps)
        return reg

    # -- running -------------------------------------------------------------------------
    def executor(self, max_replans: int | None = None) -> Any:
        """A bare execution of the mission (the planner plans first), with the mission's
        options (``max_replans`` overrides its own)."""
        mission = self.mission
        if max_replans is not None:
            mission = replace(mission, spec=mission.spec.replace(max_replans=max_replans))
        return mission.executor(None, self.planner, tick_period=self.tick_period)

    def _new_executor(self) -> Any:
        ex = self.executor()
        offset = 1_000_000 * len(
            self.executions
        )  # action ids restart per execution: keep them unique in one log
        ex.subscribe(lambda ev: self.log(_renumber(ev, offset)))
        ex.subscribe(self._on_event)
        self._executor = ex
        self.executions.append(ex)
        return ex

    def _on_event(self, ev: Any) -> None:
        if ev.event == "plan_accepted":
            self.world.reaction.mark("graph_built")

    def begin(self) -> Any:
        """Mission start: set the goal in the KB and start the first execution."""
        self.world.start()
        self.world.mission_started(time.perf_counter())
        self.pe.set_goal(self.goal)
        ex = self._new_executor()
        ex.start()
        return ex

    def run(self, timeout_s: float = 600.0, keep_alive: Any = None) -> MissionResult:
        """Run until the goal holds and ``keep_alive()`` (e.g. "the dialog is still going
        on") is false, an execution fails, or ``timeout_s`` of simulated time pass."""
        clock = self.world.clock
        t_end = clock.now() + timeout_s
        alive = keep_alive or (lambda: False)
        ex = self.begin()
        status, message = "timeout", "mission timed out"
        while clock.now() < t_end:
            clock.run_until(lambda: ex.done, timeout=t_end - clock.now())  # noqa: B023 (called at once)
            if not ex.done:
                ex.cancel("mission timed out")
                break
            if ex.result.status != "succeeded":
                status, message = "failed", ex.result.message
                break
            # goal reached: wait while the interaction goes on and the goal still holds
            clock.run_until(
                lambda: not self.pe.is_goal_satisfied() or not alive(), timeout=max(0.0, t_end - clock.now())
            )
            if self.pe.is_goal_satisfied():
                if not alive():
                    status, message = "succeeded", "goal reached"
                break
            ex = self._new_executor()
            ex.start()
        self.world.stop()
        return MissionResult(
            status,
            clock.now(),
            [e.result for e in self.executions if e.result is not None],
            self.log,
            self.world.reaction_times(),
            message,
        )

    def close(self) -> None:
        self.planner.close()


def _renumber(ev: Any, offset: int) -> Any:
    if ev.action_id is None or offset == 0:
        return ev
    from dataclasses import replace

    return replace(ev, action_id=ev.action_id + offset)


def _make_planner(planner: Any) -> Any:
    if not isinstance(planner, str):
        return planner
    from plansys.planner import Planner

    return Planner(planner=planner)
