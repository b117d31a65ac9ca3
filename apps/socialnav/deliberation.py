"""Deliberation costs time: a simulated clock that charges the decision layer's wall time.

Why: on a discrete-event clock the world stands still while a callback runs, so a planner
that thinks for 1.5 s would not delay the robot at all and the decision layer could not
change τ by construction. :class:`DeliberationClock` keeps the simulated world and the
decision layer on one clock but, in ``charged`` mode, advances the *world* by the measured
wall time of every decision-layer callback (executor ticks and dispatch, action performer
polls, behaviour-tree ticks) and of every planning call, before anything else on the clock
runs: the decision layer's next events (and, for a planning call, the plan's dispatch)
happen that much later in simulated time, while the world (people, the navigation skill's
own control loop, the dialog) kept going.

What counts as "world" is the one timer the mission's world registers with
:meth:`DeliberationClock.set_world_timer` (its ``step``); everything else on the clock is
decision layer. The world's own wall time (simulation and the navigation skill, which
runs on the robot in parallel with the decision layer) is excluded from every charge.

``zero-cost`` mode is the plain :class:`~plansys.executor.clock.SimClock` behaviour (the
decision layer is free), kept as a named option: results are then a pure function of the
seed, while charged results depend on the machine (by design).
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Callable

from plansys.executor.clock import SimClock, TimerHandle

MODES = ("charged", "zero-cost")


class DeliberationClock(SimClock):
    """A :class:`SimClock` that charges decision-layer wall time to simulated time (see module doc)."""

    def __init__(self, mode: str = "charged", start: float = 0.0) -> None:
        if mode not in MODES:
            from plansys.errors import ConfigError

            raise ConfigError(f"unknown deliberation mode {mode!r}; choose one of: {', '.join(MODES)}")
        super().__init__(start)
        self.mode = mode
        self.charged_s = 0.0  # simulated seconds charged in total
        self.charges = 0  # number of charges > 0
        self._world: TimerHandle | None = None
        self._world_wall = 0.0  # wall seconds spent in world steps / charges (excluded from costs)
        self._depth = 0
        self._charging = False
        self._stepped = False  # the current callback is a world step (never charged)

    # -- the world ---------------------------------------------------------------------
    def set_world_timer(self, handle: TimerHandle | None) -> None:
        """The periodic timer that steps the world (not charged, advanced by charges)."""
        self._world = handle

    def world_step(self, step: Callable[[], None]) -> None:
        """Run one world step, keeping its wall time out of the decision layer's costs."""
        if not self._charging:
            self._stepped = True
        t0 = time.perf_counter()
        try:
            step()
        finally:
            self._world_first()
            self._world_wall += time.perf_counter() - t0

    def _world_first(self) -> None:
        """At equal times the world steps before the decision layer runs (it then sees the
        world of that instant), in both modes: otherwise a tie would be broken by whichever
        timer was scheduled last, and a 1 Hz poll coinciding with a step would see the
        world 0.1 s late or not, depending on history."""
        h = self._world
        if h is None:
            return
        when = _on_grid(h.when, h.period)
        if h._seq != -1 or when != h.when:
            with self._lock:
                h._seq = -1
                h.when = when
                heapq.heapify(self._heap)

    # -- charging ----------------------------------------------------------------------
    def charge(self, seconds: float) -> None:
        """``seconds`` of wall time were just spent deciding: advance the world by as much.

        World steps due within the next ``seconds`` run now (in order, at their due
        times); other timers due in that window run afterwards, late by the charge. The
        spent ``seconds`` and the charge's own time are excluded from the enclosing
        callback's cost, so nothing is charged twice.
        """
        if self.mode != "charged" or not seconds > 0:
            return
        t0 = time.perf_counter()
        world_wall0 = self._world_wall
        self._charging = True
        end = self._now + seconds
        h = self._world
        if h is not None and not h.cancelled and h.period:
            with self._lock:
                if h in self._heap:
                    self._heap.remove(h)
                    heapq.heapify(self._heap)
            try:
                while h.when <= end + 1e-12 and not h.cancelled:
                    due = h.when
                    h.when = _on_grid(due + h.period, h.period)
                    self._now = max(self._now, due)
                    self._call_plain(h.fn)
            finally:
                h._seq = -1
                with self._lock:
                    heapq.heappush(self._heap, h)
        self._charging = False
        self._now = max(self._now, end)
        self.charged_s += seconds
        self.charges += 1
        self._world_wall = world_wall0 + (time.perf_counter() - t0) + seconds

    def _call_plain(self, fn: Callable[[], object]) -> None:
        super()._call(fn)

    def _call(self, fn: Callable[[], object]) -> None:
        """Run a callback; in charged mode charge its wall time minus the world's share."""
        if self.mode != "charged" or self._depth:
            super()._call(fn)
            return
        self._depth += 1
        self._stepped = False
        t0 = time.perf_counter()
        world0 = self._world_wall
        try:
            super()._call(fn)
        finally:
            self._depth -= 1
        if self._stepped:
            return
        cost = (time.perf_counter() - t0) - (self._world_wall - world0)
        self.charge(cost)

    def timed(self, fn: Callable[[], object]) -> object:
        """Run ``fn()`` (e.g. a planning call) and charge its wall time before returning."""
        t0 = time.perf_counter()
        try:
            return fn()
        finally:
            self.charge(time.perf_counter() - t0)


def _on_grid(t: float, period: float | None) -> float:
    """``t`` snapped to the period's grid when the period divides a second (0.1 s: k / 10),
    so repeated additions of 0.1 do not drift past a decision timer due at the same instant."""
    if not period:
        return t
    per_second = 1.0 / period
    n = round(per_second)
    if n < 1 or abs(per_second - n) > 1e-9:
        return t
    return round(t * n) / n
