"""Tick a behaviour tree on the world's clock: at a fixed rate (1 Hz as the study) or on events.

Why the clock: the embedded world is stepped by ``clock.call_every(dt, world.step)``; ticking
on the same clock keeps simulated missions deterministic and lets a mission run faster than
real time. Event-driven ticking ticks once at start and again whenever a leaf's skill
finishes or a dialog request arrives (``world.request_tick()``), plus a slow heartbeat so a
skill without ``on_done`` cannot stall the tree.
"""

from __future__ import annotations

import time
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
    world: Any,
    rate: float | str = 1.0,
    timeout_s: float = 600.0,
    heartbeat_s: float = 1.0,
    show: bool = False,
) -> TreeRun:
    """Tick ``root`` until it succeeds or fails (or ``timeout_s`` of clock time passes)."""
    tree = py_trees.trees.BehaviourTree(root)
    clock = world.clock
    t0 = clock.now()
    state = {"ticks": 0, "pending": False}
    tick_log: list[float] = []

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
        world.set_tick_requester(request_tick)
        timers.append(clock.call_every(heartbeat_s, tick))
    else:
        world.set_tick_requester(lambda: None)
        timers.append(clock.call_every(1.0 / float(rate), tick))
    start_wall = time.perf_counter()
    world.mission_started(start_wall)
    tick()
    done = lambda: root.status in (Status.SUCCESS, Status.FAILURE)  # noqa: E731
    clock.run_until(done, timeout=timeout_s)
    for t in timers:
        t.cancel()
    world.set_tick_requester(lambda: None)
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


def main(argv: list[str] | None = None) -> int:
    """``python -m plansys.bt.runner [--mission approach|dialog] [--rate 1|10|event]``: run
    one of the study's trees in the embedded world and print it with py_trees.display."""
    import argparse
    import math

    from plansys.bt import missions
    from plansys.mission.world_setup import build_world

    ap = argparse.ArgumentParser(prog="python -m plansys.bt.runner")
    ap.add_argument("--mission", choices=("approach", "dialog"), default="approach")
    ap.add_argument("--rate", default="1", help="ticks per second (1 as the study, or faster) or 'event'")
    ap.add_argument("--controller", choices=("dwb", "teb"), default="dwb")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    script = None
    if a.mission == "dialog":
        from plansys.mission.dialog_bridge import study_script

        script = study_script()
    world = build_world(a.controller, seed=a.seed, person_yaw=math.pi, dialog_script=script)
    root = missions.approach_and_return(world) if a.mission == "approach" else missions.dialog(world)
    print(render(root))
    world.start()
    run = run_tree(root, world, rate=parse_rate(a.rate), show=True)
    print(f"{run.status} after {run.ticks} ticks, {run.sim_time_s:.1f} s of simulated time")
    return 0 if run.status == "success" else 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
