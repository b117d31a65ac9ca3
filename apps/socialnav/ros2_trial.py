"""The study's approach trial against a robot on ROS 2, with either decision layer.

Why beside :func:`~plansys.apps.socialnav.scenarios.approach_trial`: the same mission code
(PDDL executor or behaviour tree, :func:`~plansys.apps.socialnav.scenarios.run_mission`)
and the same metric code, but the world is the one observed over ROS 2
(:mod:`plansys.ros2.observed_world`) on the robot's clock. The trial is measured from the
mission's start (the goal set / the tree's first tick), since the robot's clock runs on
while the mission is built.

* :func:`ros2_approach_trial` — one trial in this process, on a ``RosMission``;
* ``python -m plansys.apps.socialnav.ros2_trial --mission pddl|bt --controller dwb|teb
  [--ros-namespace NS] [--topic NAME=TOPIC]...`` — the same, printing the row as JSON;
* :func:`traffic_trial` — a simulator and one trial in a private network namespace without
  shared memory, and the DDS bytes the namespace's loopback carried meanwhile (the
  resources report's network column).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from typing import Any

MISSIONS = ("pddl", "bt")
CONTROLLERS = ("dwb", "teb")


def ros2_approach_trial(
    mission: str, controller: str, ros: Any, settings: Any = None, traffic: Callable[[], int] | None = None
) -> dict:
    """Scenario 1 (approach the person, return home) on the robot behind ``ros`` (a
    :class:`plansys.ros2.mission.RosMission`); returns the trial's row (metric columns,
    ``status``, ``navigation_failure`` (why the last failed navigation ended, or None), the
    person's observed heading, reaction times, ``mission_start_monotonic``
    and the link's report under ``ros2``). ``traffic``: a byte counter read at the
    mission's start and end (``dds_bytes``, ``dds_bytes_per_sim_s`` in the row)."""
    from plansys.apps.socialnav.scenarios import _approach_then_home, metric_columns, run_mission
    from plansys.apps.socialnav.settings import StudySettings
    from plansys.apps.socialnav.world_setup import PERSON, build_world
    from plansys.errors import check_choice
    from plansys.skills.navigation.trial import measure_trial

    check_choice("mission", mission, MISSIONS)
    check_choice("controller", controller, CONTROLLERS)
    settings = settings or StudySettings()
    world = build_world(
        controller,
        clock=ros.clock,
        nav_config=settings.nav_config(),
        controller_params=settings.controller_params(controller),
        sim_options={**settings.sim_options(), "world": ros.observed_world()},
        performer_rate=settings.pddl_rate,
        interaction_end=settings.interaction_end,
    )
    ros.world.on_fault = lambda message: world.navigation.abort(message)
    started: dict = {}
    mission_started = world.mission_started

    def on_mission_start(t_wall: float | None = None) -> None:  # measure from here
        ros.world.sense(wait=False)  # the state of now: the robot's clock ran on while the mission was set up
        mission_started(t_wall)
        started.setdefault("monotonic", time.monotonic())
        if traffic is not None:
            started.setdefault("bytes", traffic())
        world.sim.start_recording()

    world.mission_started = on_mission_start
    world.start()
    box: dict = {}

    def drive() -> bool:
        box["out"] = run_mission(world, mission, "approach", rate=settings.bt_rate, planner=settings.planner)
        return box["out"]["status"] == "succeeded" and _approach_then_home(world)

    person = world.sim.world.person(world.person_id(PERSON))
    try:
        result = measure_trial(world.sim, drive, person_yaw=person.yaw)
    finally:
        world.stop()  # the next trial of this process steps its own world
    ros.stop_base()
    rt = world.reaction_times()
    counted = {}
    if traffic is not None and "bytes" in started:
        b = traffic() - started["bytes"]
        counted = {
            "dds_bytes": b,
            "dds_bytes_per_sim_s": b / result.metrics.tau if result.metrics.tau > 0 else None,
        }
    failed = [h.message for h in world.sim.navigation.history if h.status == "failed"]
    return {
        **counted,
        **metric_columns(result.metrics),
        "mission": mission,
        "controller": controller,
        "status": box["out"]["status"],
        "navigation_failure": failed[-1] if failed else None,  # why the last failed navigation ended
        "person_yaw": person.yaw,
        "reaction_first_command_s": rt["first_command_s"],
        "reaction_goal_active_s": rt["goal_active_s"],
        "mission_start_monotonic": started.get("monotonic"),
        "wall_s": result.wall_time_s,
        "ros2": ros.report(),
    }


def traffic_trial(
    mission: str,
    controller: str,
    person_yaw: float = math.pi,
    real_time_factor: float = 10.0,
    timeout: float = 300.0,
) -> dict:
    """One ROS 2 trial (``plansys sim approach --ros2`` and this module in their own
    processes) in a private network namespace whose processes cannot share memory, so every
    DDS byte goes through its loopback; returns the trial's row with ``dds_bytes`` (loopback
    bytes from the mission's start to its end), ``dds_bytes_per_sim_s`` (the same per sim
    second: bytes/s had it run in real time) and the simulator's summary (``simulator``).

    Raises :class:`plansys.ros2.netns.NetnsUnavailable` where the namespace cannot be made
    (not root) and :class:`plansys.errors.PlansysError` when a process fails.
    """
    import signal
    import subprocess

    from plansys.errors import PlansysError
    from plansys.ros2.netns import PrivateNetwork

    with PrivateNetwork(shared_memory=False) as net:
        sim = net.popen(
            [
                sys.executable,
                "-m",
                "plansys.cli.main",
                "sim",
                "approach",
                "--ros2",
                "--json",
                "--person-yaw",
                repr(float(person_yaw)),
                "--controller",
                controller,
                "--real-time-factor",
                repr(float(real_time_factor)),
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        trial = net.popen(
            [
                sys.executable,
                "-m",
                "plansys.apps.socialnav.ros2_trial",
                "--mission",
                mission,
                "--controller",
                controller,
                "--loopback-bytes",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            out, err = trial.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise PlansysError(
                f"the ROS 2 trial ({mission}, {controller}) did not end within {timeout:g} s"
            ) from None
        sim.send_signal(signal.SIGINT)
        sim_out, _sim_err = sim.communicate(timeout=30)
    rows = [line for line in out.splitlines() if line.startswith("{")]
    if trial.returncode not in (0, 1) or not rows:  # 1: the trial ran and failed (its row says how)
        lines = [
            ln for ln in err.strip().splitlines() if "SHM Transport" not in ln and "Shared Memory" not in ln
        ]
        raise PlansysError(
            f"the ROS 2 trial ({mission}, {controller}) did not run: {(lines or ['no output'])[-1]}"
        )
    row = json.loads(rows[-1])
    row["simulator"] = json.loads(sim_out.strip().splitlines()[-1]) if sim_out.strip() else {}
    return row


def loopback_bytes() -> int:
    """Bytes this network namespace's loopback has carried (``/proc/net/dev``, Linux)."""
    with open("/proc/net/dev", encoding="ascii") as fh:
        for line in fh:
            name, _, rest = line.partition(":")
            if name.strip() == "lo":
                return int(rest.split()[8])
    raise OSError("no loopback interface in /proc/net/dev")


def main(argv: list[str] | None = None) -> int:
    """The CLI of one trial (see the module docstring); exit 0 on success, 1 on a failed
    trial, 2 on bad input or no robot."""
    from plansys.errors import PlansysError
    from plansys.ros2.mission import RosMission
    from plansys.ros2.mission import add_arguments as add_ros2_arguments

    ap = argparse.ArgumentParser(
        prog="python -m plansys.apps.socialnav.ros2_trial", description=__doc__.split("\n")[0]
    )
    ap.add_argument("--mission", choices=MISSIONS, default="pddl")
    ap.add_argument("--controller", choices=CONTROLLERS, default="dwb")
    ap.add_argument(
        "--repeat",
        type=int,
        default=1,
        metavar="N",
        help="N trials one after the other in this process (the robot is home after each); one JSON row each",
    )
    ap.add_argument(
        "--loopback-bytes",
        action="store_true",
        help="count the loopback's bytes during the trial (dds_bytes: run it in a namespace of its own)",
    )
    add_ros2_arguments(ap)
    args = ap.parse_args(argv)
    if args.repeat < 1:
        print(f"plansys: --repeat must be >= 1, not {args.repeat}", file=sys.stderr)
        return 2
    ok = True
    try:
        ros = RosMission.from_args(args)
        try:
            for _ in range(args.repeat):
                row = ros2_approach_trial(
                    args.mission,
                    args.controller,
                    ros,
                    traffic=loopback_bytes if args.loopback_bytes else None,
                )
                print(json.dumps(row, default=float), flush=True)
                ok &= bool(row["success"])
        finally:
            ros.close()
    except PlansysError as exc:
        print(f"plansys: {exc}", file=sys.stderr)
        return 2
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
