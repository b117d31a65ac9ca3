"""The social actions as calls on the skills: one implementation for both decision layers.

Why: the study compares a PDDL decision layer with a behaviour tree. For the comparison to
measure the decision layer and nothing else, the PDDL action executors
(:mod:`plansys.executors.social_nav`) and the behaviour-tree leaves
(:mod:`plansys.bt.leaves`) call exactly these functions, which call the navigation and
dialog skills through their public API (``navigate_to_person``, ``navigate_to_pose``,
``adjust_intimate_radius``; handles with ``status``, ``progress``, ``cancel``, ``on_done``).

Everything here is plain Python on the hot path of the reaction-time measurement.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from plansys.skills.navigation.requests import RADIUS_DELTA

RUNNING = "running"
SUCCEEDED = "succeeded"
FAILED = "failed"

# Per request (the study): "move away" grows the intimate radius, "get close" shrinks it.
MOVE_AWAY_DELTA = RADIUS_DELTA["move_away"]
GET_CLOSE_DELTA = RADIUS_DELTA["get_close"]

_SUCCESS_WORDS = frozenset({"succeeded", "success", "done", "reached", "completed", "finished"})
_FAILURE_WORDS = frozenset(
    {"failed", "failure", "aborted", "canceled", "cancelled", "error", "timeout", "rejected"}
)


def status_of(handle: Any) -> str:
    """Normalise a navigation handle's status (enum, string or bool) to running/succeeded/failed."""
    s = handle.status
    if callable(s):
        s = s()
    s = getattr(s, "name", None) or getattr(s, "value", None) or s
    word = str(s).strip().lower()
    if word in _SUCCESS_WORDS:
        return SUCCEEDED
    if word in _FAILURE_WORDS:
        return FAILED
    return RUNNING


def progress_of(handle: Any) -> float:
    p = getattr(handle, "progress", 0.0)
    if callable(p):
        p = p()
    try:
        return max(0.0, min(1.0, float(p)))
    except (TypeError, ValueError):
        return 0.0


def on_done(handle: Any, fn: Callable[[], None]) -> None:
    """Call ``fn()`` when the handle finishes (event-driven ticking); no-op if unsupported."""
    register = getattr(handle, "on_done", None)
    if callable(register):
        try:
            register(lambda *_a, **_k: fn())
        except TypeError:
            register(fn)


def start_approach(world: Any, person: str) -> Any:
    """Navigate to ``person``'s interaction pose (in front, facing them), tracking them."""
    return _tracked(
        world, "approach", person, world.navigation.navigate_to_person(world.person_id(person), "approach")
    )


def start_return(world: Any, waypoint: str) -> Any:
    """Navigate back to a named waypoint pose (e.g. home)."""
    x, y, yaw = world.waypoint_pose(waypoint)
    return _tracked(world, "return", waypoint, world.navigation.navigate_to_pose(x, y, yaw))


def adjust_radius(world: Any, person: str, delta: float) -> str:
    """Change the person's intimate radius (costmap and goal follow at once); returns the world id."""
    pid = world.person_id(person)
    world.navigation.adjust_intimate_radius(pid, delta)
    world.radius_log.append((world.now(), person, delta))
    return pid


def start_adjust(world: Any, person: str, delta: float) -> Any:
    """Answer a proxemic request: change the person's intimate radius, then re-position.

    The radius change reaches the costmap and the interaction-goal computation at once
    (the skill's contract); re-issuing the approach makes the robot move to the new pose.
    """
    pid = adjust_radius(world, person, delta)
    kind = "move_away" if delta > 0 else "get_close"
    return _tracked(world, kind, person, world.navigation.navigate_to_person(pid, "approach"))


def _tracked(world: Any, kind: str, target: str, handle: Any) -> Any:
    """Record the robot's pose when the navigation ends (tests, interaction windows)."""
    on_done(handle, lambda: world.record_arrival(kind, target, status_of(handle)))
    return handle


def cancel(handle: Any) -> None:
    if handle is not None and status_of(handle) == RUNNING:
        handle.cancel()
