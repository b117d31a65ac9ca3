"""A mission that goes on after its goal: ``plansys run`` while the world says so.

Why: some worlds keep changing the knowledge base after the goal is reached. In the
study's dialog mission the person asks the robot, again and again, to move away or to come
closer; each request becomes a fact and a goal conjunct, and the planner (not a script)
decides what to do. So after a successful execution the run waits while the world's
``keep_alive()`` is true (locally: the world object the ``plansys.worlds`` provider built;
remotely: the performers' :class:`~plansys.remote.messages.WorldStatus`) and starts a new
execution, planned from the knowledge base, each time the goal stops holding. Without a
``keep_alive`` the run is one execution, as before.

A request can also come while an action runs (its plan then ends with every action done
and the goal not holding: the world moved the goal under it). That execution did all it
was given, so the mission goes on exactly as if the request had come a moment after it
ended: a new execution plans for it. This is not a replan (no budget is spent): the
budget is for failed actions. A resumed mission meets this case whenever its world's
dialog goes on while the resumed action is done again (``plansys resume``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

__all__ = ["run_mission"]


def run_mission(
    first: Any,
    again: Callable[[], Any],
    pe: Any,
    clock: Any,
    keep_alive: Callable[[], bool] | None,
    time_limit: float | None = None,
) -> Any:
    """``first``: the first execution's result; ``again()`` runs one more execution (planned
    from the knowledge base) and returns its result. Returns one ExecutionResult over all
    executions: their actions in order (ids renumbered to stay unique), replans summed,
    makespan from the first start to the end, status and message of the last."""
    if keep_alive is None:
        return first
    t0 = min(
        (a.started for a in first.actions if a.started is not None), default=clock.now() - first.makespan
    )
    deadline = None if time_limit is None else t0 + time_limit
    results = [first]
    while _goes_on(results[-1], pe) and keep_alive():
        rest = None if deadline is None else max(0.0, deadline - clock.now())
        clock.run_until(lambda: not pe.is_goal_satisfied() or not keep_alive(), timeout=rest)
        if pe.is_goal_satisfied():
            break  # the world is done (or the time limit passed) with the goal holding
        results.append(again())
    if len(results) == 1:
        return first
    actions, offset = [], 0
    for r in results:
        actions += [dataclasses.replace(a, id=a.id + offset) for a in r.actions]
        offset += max((a.id for a in r.actions), default=-1) + 1
    last = results[-1]
    return dataclasses.replace(
        last,
        replans=sum(r.replans for r in results),
        makespan=clock.now() - t0,
        actions=actions,
    )


def _goes_on(result: Any, pe: Any) -> bool:
    """True when the mission may start another execution after ``result``: it succeeded,
    or it did every action of its plan and only the goal, changed by the world while they
    ran, does not hold (module docstring)."""
    if result.succeeded:
        return True
    return (
        result.status == "failed"
        and bool(result.actions)
        and all(a.state.value == "succeeded" for a in result.actions)
        and not pe.is_goal_satisfied()
    )
