"""Behaviour-tree leaves of the study that call the skills through the social actions of
:mod:`plansys.executors.social_nav`.

Why the same functions as the PDDL executors: the study compares decision layers, so both
front-ends must reach the navigation skill through one code path. A leaf starts its skill
call in ``initialise`` (first tick), maps the handle's status in ``update`` and cancels it in
``terminate`` when the tree pre-empts it.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from typing import Any

import py_trees

from plansys.executors import social_nav as actions
from plansys.skills.navigation.requests import RADIUS_DELTA

Status = py_trees.common.Status


class NavigateLeaf(py_trees.behaviour.Behaviour):
    """Run one navigation request (approach a person, return to a waypoint) to completion."""

    def __init__(self, name: str, world: Any, start: Callable[[], Any]) -> None:
        super().__init__(name)
        self.world = world
        self._start = start
        self.handle: Any = None

    def initialise(self) -> None:
        self.world.trace("issue", t=time.perf_counter())
        self.handle = self._start()
        self.world.trace("goal_active", t=time.perf_counter())
        actions.on_done(self.handle, self.world.request_tick)

    def update(self) -> Status:
        st = actions.status_of(self.handle)
        if st == actions.SUCCEEDED:
            return Status.SUCCESS
        if st == actions.FAILED:
            self.feedback_message = f"navigation {self.name} failed"
            return Status.FAILURE
        self.feedback_message = f"progress {actions.progress_of(self.handle):.2f}"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.handle is not None:
            actions.cancel(self.handle)


def approach(world: Any, person: str) -> NavigateLeaf:
    return NavigateLeaf(f"Approach {person}", world, lambda: actions.start_approach(world, person))


def return_to(world: Any, waypoint: str, person: str | None = None) -> NavigateLeaf:
    """Leave ``person`` (the interaction ends) and go to ``waypoint``."""
    return NavigateLeaf(f"Return {waypoint}", world, lambda: actions.start_return(world, waypoint, person))


class ServeRequests(py_trees.behaviour.Behaviour):
    """The dialog branch: answer "move away" / "get close" requests while the interaction lasts.

    Adaptive: each request changes the person's intimate radius through the navigation skill
    (+0.2 m / −0.1 m) and re-positions the robot; requests are served one at a time in arrival
    order. Non-adaptive: requests are heard and ignored (the study's baseline robot).
    SUCCESS once the dialog script has finished and every request is served.
    """

    def __init__(self, world: Any, person: str, adaptive: bool = True) -> None:
        super().__init__(f"Serve requests of {person}")
        self.world = world
        self.person = person
        self.adaptive = adaptive
        self.queue: deque = deque()
        self.handle: Any = None
        self.served: list[tuple[float, str]] = []
        self._cursor = 0  # index into world.requests: nothing heard is ever lost

    def update(self) -> Status:
        log = self.world.requests
        while self._cursor < len(log):
            _t, kind, person = log[self._cursor]
            self._cursor += 1
            if person == self.person:
                self.queue.append(kind)
        if self.handle is not None:
            st = actions.status_of(self.handle)
            if st == actions.RUNNING:
                return Status.RUNNING
            self.handle = None
            if st == actions.FAILED:
                self.feedback_message = "re-positioning failed"
                return Status.FAILURE
        if self.queue:
            kind = self.queue.popleft()
            self.served.append((self.world.now(), kind))
            if self.adaptive:
                if self.world.navigation.active:
                    # the parallel approach is still driving: change the radius only; its goal
                    # updater re-aims at once (a new navigation would pre-empt the approach)
                    actions.adjust_radius(self.world, self.person, RADIUS_DELTA[kind])
                else:
                    self.handle = actions.start_adjust(self.world, self.person, kind)
                    actions.on_done(self.handle, self.world.request_tick)
            return Status.RUNNING
        return Status.SUCCESS if self.world.dialog_finished() else Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.handle is not None:
            actions.cancel(self.handle)
