"""Tick a behaviour tree on a clock: at a fixed rate (e.g. 1 Hz, as the study) or on events.

Why the clock: an embedded world is stepped by ``clock.call_every(dt, world.step)``; ticking
on the same clock keeps simulated missions deterministic and lets a mission run faster than
real time. Event-driven ticking ticks once at start and again whenever someone requests a
tick (a leaf's skill finished, a dialog request arrived), plus a slow heartbeat so a skill
without ``on_done`` cannot stall the tree.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import py_trees

Status = py_trees.common.Status

EVENT = "event"


@dataclass(slots=True)
class TreeRun:
    status: str  # "success" | "failure" | "timeout"
    ticks: int
    sim_time_s: float
    start_wall: float  # perf_counter at the first tick (mission start)
    tick_log: list[float] = field(default_factory=list)


def parse_rate(value: str | float | None) -> float | str:
    """'1' / '1hz' / '10' -> ticks per second; 'event' -> event-driven."""
    if value is None:
        return 1.0
    if isinstance(value, (int, float)):
        return float(value)
    v = str(value).strip().lower()
    if v in ("event", "events", "event-driven"):
        return EVENT
    return float(v.removesuffix("hz"))


def run_tree(
    root: py_trees.behaviour.Behaviour,
    clock: Any,
    rate: float | str = 1.0,
    timeout_s: float = 600.0,
    heartbeat_s: float = 1.0,
    show: bool = False,
    on_start: Callable[[float], None] | None = None,
    set_tick_requester: Callable[[Callable[[], None]], None] | None = None,
) -> TreeRun:
    """Tick ``root`` on ``clock`` until it succeeds or fails (or ``timeout_s`` of clock time pass).

    ``on_start(wall_time)`` is called just before the first tick (mission start, e.g. to arm
    a reaction-time probe). With ``rate="event"`` the tree ticks when something calls the
    function handed to ``set_tick_requester`` (a leaf's skill finished, a request arrived),
    plus a ``heartbeat_s`` tick so a skill without ``on_done`` cannot stall it.
    """
    tree = py_trees.trees.BehaviourTree(root)
    t0 = clock.now()
    state = {"ticks": 0, "pending": False}
    tick_log: list[float] = []
    requester = set_tick_requester or (lambda _fn: None)

    def tick() -> None:
        state["pending"] = False
        if root.status in (Status.SUCCESS, Status.FAILURE) and state["ticks"]:
            return
        tree.tick()
        state["ticks"] += 1
        tick_log.append(clock.now())

    def request_tick() -> None:
        if not state["pending"]:
            state["pending"] = True
            clock.call_later(0.0, tick)

    timers = []
    if rate == EVENT:
        requester(request_tick)
        timers.append(clock.call_every(heartbeat_s, tick))
    else:
        requester(lambda: None)
        timers.append(clock.call_every(1.0 / float(rate), tick))
    start_wall = time.perf_counter()
    if on_start is not None:
        on_start(start_wall)
    tick()
    done = lambda: root.status in (Status.SUCCESS, Status.FAILURE)  # noqa: E731
    clock.run_until(done, timeout=timeout_s)
    for t in timers:
        t.cancel()
    requester(lambda: None)
    if show:
        print(py_trees.display.unicode_tree(root, show_status=True))
    status = (
        "success"
        if root.status == Status.SUCCESS
        else "failure"
        if root.status == Status.FAILURE
        else "timeout"
    )
    if status == "timeout":
        root.stop(Status.INVALID)
    return TreeRun(status, state["ticks"], clock.now() - t0, start_wall, tick_log)


def render(root: py_trees.behaviour.Behaviour, show_status: bool = False) -> str:
    """The tree as text (py_trees.display), e.g. for ``plansys run --bt --show-tree``."""
    return py_trees.display.unicode_tree(root, show_status=show_status)
