"""``plansys sim approach``: one approach-and-return trial in the embedded 2-D world.

Why a CLI for it: it is the quickest way to see the navigation skill work (and fail)
without any mission layer: ``--json`` for scripts, ``--plot`` for a picture. Exit 0 when
the trial succeeded, 1 when the navigation failed, 2 on a usage error.
"""

from __future__ import annotations

import argparse
import json
import math
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", choices=["approach"], help="approach the person, then return home")
    from plansys.cli import nav_options

    nav_options.add_arguments(parser)  # --controller, --dwb-critics, --costmap-layers
    parser.add_argument(
        "--person-yaw",
        type=float,
        default=None,
        metavar="RAD",
        help="the person's heading in radians (default: drawn uniformly from the seed)",
    )
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    parser.add_argument("--dt", type=float, default=0.1, metavar="SEC", help="control period (default 0.1 s)")
    parser.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    parser.add_argument("--plot", metavar="FILE.png", default=None, help="write a picture of the trial")
    ros = parser.add_argument_group("ROS 2 simulator (plansys[ros2]; docs/ros2.md)")
    ros.add_argument(
        "--ros2",
        action="store_true",
        help="serve the world on ROS 2 (odom, scan, map, people, social costmap and markers; obeys cmd_vel)",
    )
    ros.add_argument(
        "--real-time-factor",
        type=float,
        default=1.0,
        metavar="F",
        help="sim seconds per wall second (default 1)",
    )
    ros.add_argument("--ros-namespace", default="", metavar="NS", help="ROS namespace of the topics")
    ros.add_argument(
        "--duration", type=float, default=None, metavar="S", help="stop after S sim seconds (default: Ctrl-C)"
    )
    ros.add_argument(
        "--command-timeout",
        type=float,
        default=0.5,
        metavar="S",
        help="stop the base after S sim seconds without cmd_vel (default 0.5)",
    )
    from plansys.ros2.driven_world import MAX_REVERSE  # standard library only

    ros.add_argument(
        "--max-reverse",
        type=float,
        default=MAX_REVERSE,
        metavar="M/S",
        help="the base's reverse speed limit, whichever controller drives it (default 0.2: TEB's "
        "max_vel_x_backwards as the study ran it; 0: forward only)",
    )
    ros.add_argument(
        "--topic", action="append", default=[], metavar="NAME=TOPIC", help="remap a topic (repeatable)"
    )


def run(args: argparse.Namespace) -> int:
    from plansys.errors import ConfigError

    if args.person_yaw is not None and not math.isfinite(args.person_yaw):
        raise ConfigError(f"--person-yaw must be a finite number of radians, got {args.person_yaw}")
    if not args.dt > 0:
        raise ConfigError(f"--dt must be positive, got {args.dt}")
    if args.plot and not args.plot.lower().endswith(".png"):
        raise ConfigError(f"--plot expects a .png file name, got {args.plot!r}")
    if args.ros2:
        return _run_ros2(args)
    from plansys.cli.nav_options import navigation
    from plansys.skills.navigation.trial import run_trial

    nav = navigation(args)
    result = run_trial(
        nav.controller,
        person_yaw=args.person_yaw,
        seed=args.seed,
        plot=args.plot,
        dt=args.dt,
        controller_params=nav.controller_settings(),
        sim_options=nav.simulation_options(),
    )
    summary = result.summary()  # TrialMetrics.to_dict() + wall_time_s
    if args.json:
        print(json.dumps(summary))
    else:
        m = result.metrics
        legs = "; ".join(
            f"{h.kind} {h.status}" + (f" ({h.message})" if h.message else "") for h in result.legs
        )
        print(
            f"{result.controller} trial, seed {result.seed}, person yaw {result.person_yaw:.3f} rad: "
            f"{'succeeded' if m.success else 'FAILED'} [{legs}]"
        )
        print(
            f"  tau {m.tau:.1f} s  d_t {m.d_t:.2f} m  d_min {m.d_min:.2f} m  "
            f"Psi personal {m.psi_personal:.1f} %  intimate {m.psi_intimate:.1f} %  "
            f"(costmap {m.psi_personal_costmap:.1f} / {m.psi_intimate_costmap:.1f} %)"
        )
        print(
            f"  accumulated social cost {m.accumulated_cost:.1f}  collisions {m.collisions}  "
            f"time not moving {m.time_not_moving:.1f} s  "
            f"{result.sim_time:.1f} sim s in {result.wall_time_s:.2f} wall s ({result.real_time_factor:.0f}x real time)"
        )
        if args.plot:
            print(f"  picture: {args.plot}")
    sys.stdout.flush()
    return 0 if result.success else 1


def _run_ros2(args: argparse.Namespace) -> int:
    """The world as a ROS 2 simulator (plansys.ros2.sim_node)."""
    from plansys.errors import ConfigError

    for flag, value in (
        ("--real-time-factor", args.real_time_factor),
        ("--command-timeout", args.command_timeout),
    ):
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"{flag} must be a positive number, got {value}")
    if not (math.isfinite(args.max_reverse) and args.max_reverse >= 0):
        raise ConfigError(f"--max-reverse must be a number >= 0 m/s, got {args.max_reverse}")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise ConfigError(f"--duration must be a positive number of sim seconds, got {args.duration}")
    if args.plot:
        raise ConfigError("--plot draws an in-process trial; it does not apply to --ros2")
    from plansys.cli.nav_options import navigation
    from plansys.ros2.runtime import parse_remaps
    from plansys.ros2.sim_node import SimOptions, run_simulator
    from plansys.skills.navigation.trial import draw_person_yaw

    options = SimOptions(
        controller=navigation(args).controller,  # the base's velocity and acceleration limits
        person_yaw=draw_person_yaw(args.seed) if args.person_yaw is None else float(args.person_yaw),
        seed=args.seed,
        dt=args.dt,
        real_time_factor=args.real_time_factor,
        namespace=args.ros_namespace,
        duration=args.duration,
        command_timeout=args.command_timeout,
        max_reverse=args.max_reverse,
        remaps=parse_remaps(args.topic),
    )
    return run_simulator(options, as_json=args.json)
