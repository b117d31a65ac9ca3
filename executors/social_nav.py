"""Action executors of the social-navigation domain (domains/social_nav.pddl), and the social
actions they perform.

Registered as entry points (group ``plansys.executors``): approach, move_away, get_close,
return. Each one maps its PDDL arguments onto one of the *social actions* below
(:func:`start_approach`, :func:`start_return`, :func:`start_adjust`), which call the
navigation skill through its public API (``navigate_to_person``, ``navigate_to_pose``,
``adjust_intimate_radius``; handles with ``status``, ``progress``, ``cancel``,
``on_done``). Behaviour-tree leaves call the same functions, so a comparison of decision
layers measures the decision layer and nothing else.

What an executor needs from its world comes through ``context.skills``, an object with the
narrow interface :class:`SocialNavSkills`: the navigation skill, the mapping from PDDL
names to world ids and poses, and a ``trace`` hook for instrumentation. This module
imports no application: any world providing that interface (the social-navigation app's
``SocialWorld``, a real robot's adapter) can be driven by these executors.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Any, Protocol, runtime_checkable

from plansys.errors import PluginError
from plansys.execution.api import ActionContext, ActionExecutor, Feedback, KnowledgeScope, Status
from plansys.skills.navigation.requests import RADIUS_DELTA

__all__ = [
    "ApproachExecutor",
    "MoveAwayExecutor",
    "GetCloseExecutor",
    "ReturnExecutor",
    "SocialNavSkills",
    "world_of",
    "start_approach",
    "start_return",
    "start_adjust",
    "adjust_radius",
    "status_of",
    "cancel",
]

RUNNING = "running"
SUCCEEDED = "succeeded"
FAILED = "failed"


@runtime_checkable
class SocialNavSkills(Protocol):
    """What the social executors (and the BT leaves) need from their world.

    ``navigation`` is the navigation skill; ``person_id`` / ``waypoint_pose`` map PDDL
    object names to the world's person ids and (x, y, yaw) poses (raising
    :class:`~plansys.errors.ConfigError` for unknown names); ``end_interaction(person)``
    is called when the robot leaves a person (the world decides whether the person's
    activity returns to neutral, closing the cooperation wedge); ``trace(event, **info)``
    is told ``issue`` / ``goal_active`` (wall time ``t``), ``radius`` (``person``,
    ``delta``) and ``arrival`` (``kind``, ``target``, ``status``) so a world can measure
    reaction times and record poses without the executors knowing how.

    ``performer_rate``: how the executors learn that their navigation ended: ``"event"``
    (at once, through the handle's ``on_done``) or a rate in Hz at which each action
    performer polls its handle, as PlanSys2's action performers do (the study's ran at 1 Hz).
    """

    navigation: Any
    performer_rate: float | str

    def person_id(self, name: str) -> str: ...

    def waypoint_pose(self, name: str) -> tuple[float, float, float]: ...

    def end_interaction(self, person: str) -> None: ...

    def trace(self, event: str, **info: Any) -> None: ...


def world_of(context: ActionContext) -> SocialNavSkills:
    """The social world from an action context: ``context.skills`` itself, or a mapping
    holding it under ``"world"``."""
    skills = context.skills
    if isinstance(skills, Mapping):
        skills = skills.get("world")
    if not isinstance(skills, SocialNavSkills):
        raise PluginError(
            f"action {context.name!r} needs a social-navigation world as context.skills "
            "(navigation, person_id, waypoint_pose, trace; e.g. plansys.apps.socialnav's "
            f"SocialWorld); got {type(context.skills).__name__}"
        )
    return skills


# ---------------------------------------------------------------------------
# The social actions (one implementation for both decision layers)
# ---------------------------------------------------------------------------
def status_of(handle: Any) -> str:
    """running / succeeded / failed of a navigation handle (cancelled counts as failed)."""
    st = handle.status
    if st == "active":
        return RUNNING
    return SUCCEEDED if st == "succeeded" else FAILED


def progress_of(handle: Any) -> float:
    return max(0.0, min(1.0, float(handle.progress)))


def start_approach(world: SocialNavSkills, person: str) -> Any:
    """Navigate to ``person``'s interaction pose (in front, facing them), tracking them."""
    handle = world.navigation.navigate_to_person(world.person_id(person), "approach")
    return _tracked(world, "approach", person, handle)


def start_return(world: SocialNavSkills, waypoint: str, person: str | None = None) -> Any:
    """Leave ``person`` (if given: the interaction ends) and navigate to a named waypoint pose."""
    x, y, yaw = world.waypoint_pose(waypoint)
    if person is not None:
        world.end_interaction(person)
    return _tracked(world, "return", waypoint, world.navigation.navigate_to_pose(x, y, yaw))


def adjust_radius(world: SocialNavSkills, person: str, delta: float) -> str:
    """Change the person's intimate radius (costmap and goal follow at once); returns the world id."""
    pid = world.person_id(person)
    world.navigation.adjust_intimate_radius(pid, delta)
    world.trace("radius", person=person, delta=delta)
    return pid


def start_adjust(world: SocialNavSkills, person: str, kind: str, request: str | None = None) -> Any:
    """Answer a proxemic request (``move_away`` / ``get_close``): change the person's intimate
    radius by the dialog skill's delta, then re-position.

    The radius change reaches the costmap and the interaction-goal computation at once
    (the skill's contract); re-issuing the approach makes the robot move to the new pose.
    ``request``: the PDDL request answered; a world with an ``adjusted_requests`` set makes
    the change once per request (the action may run again for the same request, after a
    failure or a resumed mission's cancel, and the person asked once), then only re-positions.
    """
    done = getattr(world, "adjusted_requests", None) if request is not None else None
    if done is not None and request in done:
        pid = world.person_id(person)
    else:
        pid = adjust_radius(world, person, RADIUS_DELTA[kind])
        if done is not None:
            done.add(request)
    return _tracked(world, kind, person, world.navigation.navigate_to_person(pid, "approach"))


def _tracked(world: SocialNavSkills, kind: str, target: str, handle: Any) -> Any:
    """Tell the world when the navigation ends (arrival poses, interaction windows)."""
    handle.on_done(lambda _h: world.trace("arrival", kind=kind, target=target, status=status_of(handle)))
    return handle


def on_done(handle: Any, fn: Callable[[], None]) -> None:
    """Call ``fn()`` when the handle finishes (event-driven ticking)."""
    handle.on_done(lambda _h: fn())


def cancel(handle: Any) -> None:
    if handle is not None and status_of(handle) == RUNNING:
        handle.cancel()


# ---------------------------------------------------------------------------
# The executors
# ---------------------------------------------------------------------------
class _NavigationAction(ActionExecutor):
    """Common part: start one skill request, report its status, cancel it on demand.

    With an event-driven world the outcome is reported the moment the navigation ends;
    with a performer rate the action polls its handle at that rate (first poll one period
    after the start) and only a poll reports, so the engine learns of the end up to one
    period late, as with a 1 Hz PlanSys2 action performer.

    ``reports``: the study's dialog, which the world runs beside these actions, writes the
    person's requests into the knowledge base (a ``request`` object, its ``pending_*`` fact,
    its ``ahead`` facts when earlier requests still wait, an ``answered`` goal conjunct); a
    remote performer of these executors may report that and nothing else.
    """

    reports = KnowledgeScope(
        predicates=("pending_move_away", "pending_get_close", "ahead"),
        types=("request",),
        goals=("answered",),
    )

    def start(self, args: tuple[str, ...], context: ActionContext) -> None:
        self.context = context
        self.world = world_of(context)
        self.handle = None
        self._poll = None
        busy = getattr(self.world.navigation, "handle", None)
        if busy is not None and not getattr(busy, "done", True):
            # the skill has one goal at a time: starting this one would preempt (and fail)
            # the running action; refuse this one instead, saying why
            self._reported = True
            context.fail(
                f"{context.name} refused: the robot is still navigating for another action "
                f"(its {busy.kind} goal {busy.target!r} since t={busy.start_time:.1f} s); a plan "
                "must not overlap two navigation "
                "actions of one robot (domains/social_nav.pddl: navigating)"
            )
            return
        self.world.trace("issue", t=time.perf_counter())
        self.handle = self.begin(tuple(a.lower() for a in args))
        self.world.trace("goal_active", t=time.perf_counter())
        self._reported = False
        rate = self.world.performer_rate
        if rate == "event":
            on_done(self.handle, self._finished)
        else:
            self._poll = context.clock.call_every(1.0 / float(rate), self._finished)

    def begin(self, args: tuple[str, ...]) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    def _finished(self) -> None:
        st = status_of(self.handle)
        if self._reported or st == RUNNING:
            return
        self._reported = True
        if self._poll is not None:
            self._poll.cancel()
        if st == SUCCEEDED:
            self.context.succeed()
        else:
            self.context.fail(f"navigation for {self.context.name} failed")

    def tick(self) -> Feedback | None:
        if self.handle is None:  # refused at start: the failure is reported already
            return None
        if self._poll is not None and not self._reported:  # only the performer's poll reports
            return Feedback(Status.RUNNING, progress_of(self.handle))
        st = status_of(self.handle)
        if st == SUCCEEDED:
            self._reported = True
            return Feedback(Status.SUCCEEDED, 1.0)
        if st == FAILED:
            self._reported = True
            return Feedback(Status.FAILED, None, f"navigation for {self.context.name} failed")
        return Feedback(Status.RUNNING, progress_of(self.handle))

    def cancel(self) -> None:
        if getattr(self, "_poll", None) is not None:
            self._poll.cancel()
        cancel(getattr(self, "handle", None))


class ApproachExecutor(_NavigationAction):
    """(approach ?r ?from ?p): go to person ?p's interaction pose, facing them."""

    action = "approach"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, _from, person = args
        return start_approach(self.world, person)


class ReturnExecutor(_NavigationAction):
    """(return ?r ?p ?to): leave person ?p, drive to waypoint ?to."""

    action = "return"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, person, waypoint = args
        return start_return(self.world, waypoint, person)


class MoveAwayExecutor(_NavigationAction):
    """(move_away ?r ?p ?q): grow ?p's intimate radius (dialog skill: +0.2 m) and re-position."""

    action = "move_away"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, person, request = args
        return start_adjust(self.world, person, "move_away", request)


class GetCloseExecutor(_NavigationAction):
    """(get_close ?r ?p ?q): shrink ?p's intimate radius (dialog skill: −0.1 m) and re-position."""

    action = "get_close"

    def begin(self, args: tuple[str, ...]) -> Any:
        _robot, person, request = args
        return start_adjust(self.world, person, "get_close", request)
