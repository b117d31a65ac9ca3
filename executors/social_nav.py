"""Action executors of the social-navigation domain (domains/social_nav.pddl).

Registered as entry points (group ``plansys.executors``): approach, move_away, get_close,
return. Each one maps its PDDL arguments onto one call of :mod:`plansys.mission.actions`
(the same functions the behaviour-tree leaves call) and reports the navigation handle's
status on every engine tick; when the handle supports ``on_done`` the executor also
reports at once, so the next action is dispatched without waiting for a tick.

The skills reach an executor through ``context.skills``: the mission layer passes its
:class:`plansys.mission.world_setup.SocialWorld` (which has ``navigation``, ``dialog``,
``person_id``, ``waypoint_pose``, ...), or a mapping holding it under ``"world"``.
"""

from __future__ import annotations

import time
from typing import Any

from plansys.errors import PluginError
from plansys.executor.api import ActionContext, ActionExecutor, Feedback, Status
from plansys.mission import actions

__all__ = ["ApproachExecutor", "MoveAwayExecutor", "GetCloseExecutor", "ReturnExecutor", "world_of"]


def world_of(context: ActionContext) -> Any:
    """The social world from an action context (see module docstring)."""
    skills = context.skills
    if hasattr(skills, "navigation") and hasattr(skills, "person_id"):
        return skills
    getter = getattr(skills, "get", None)
    world = getter("world") if callable(getter) else None
    if world is None:
        raise PluginError(
            f"action {context.name!r} needs the social-navigation world as context.skills "
            "(plansys.mission.world_setup.build_world); got "
            f"{type(skills).__name__}"
        )
    return world


class _NavigationAction(ActionExecutor):
    """Common part: start one skill request, report its status, cancel it on demand."""

    def start(self, args: tuple[str, ...], context: ActionContext) -> None:
        self.context = context
        self.world = world_of(context)
        self.world.reaction.mark("issue", time.perf_counter())
        self.handle = self.begin(tuple(a.lower() for a in args))
        self.world.reaction.mark("goal_active", time.perf_counter())
        self._reported = False
        actions.on_done(self.handle, self._finished)

    def begin(self, args: tuple[str, ...]) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    def _finished(self) -> None:
        st = actions.status_of(self.handle)
        if self._reported or st == actions.RUNNING:
            return
        self._reported = True
        if st == actions.SUCCEEDED:
            self.context.succeed()
        else:
            self.context.fail(f"navigation for {self.context.name} failed")

    def tick(self) -> Feedback:
        st = actions.status_of(self.handle)
        if st == actions.SUCCEEDED:
            self._reported = True
            return Feedback(Status.SUCCEEDED, 1.0)
        if st == actions.FAILED:
            self._reported = True
            return Feedback(Status.FAILED, None, f"navigation for {self.context.name} failed")
        return Feedback(Status.RUNNING, actions.progress_of(self.handle))

    def cancel(self) -> None:
        actions.cancel(getattr(self, "handle", None))


class ApproachExecutor(_NavigationAction):
    """(approach ?r ?from ?p): go to person ?p's interaction pose, facing them."""

    action = "approach"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, _from, person = args
        return actions.start_approach(self.world, person)


class ReturnExecutor(_NavigationAction):
    """(return ?r ?p ?to): leave person ?p, drive to waypoint ?to."""

    action = "return"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, _person, waypoint = args
        return actions.start_return(self.world, waypoint)


class MoveAwayExecutor(_NavigationAction):
    """(move_away ?r ?p ?q): grow ?p's intimate radius by 0.2 m and re-position."""

    action = "move_away"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, person, _request = args
        return actions.start_adjust(self.world, person, actions.MOVE_AWAY_DELTA)


class GetCloseExecutor(_NavigationAction):
    """(get_close ?r ?p ?q): shrink ?p's intimate radius by 0.1 m and re-position."""

    action = "get_close"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, person, _request = args
        return actions.start_adjust(self.world, person, actions.GET_CLOSE_DELTA)
