"""``plansys experiment approach|dialog|table2|resources|network|factorial|dose|robustness|table3|all``: the
social-navigation study's experiments.

Writes ``DIR/trials.csv`` (one row per trial), ``DIR/summary.json`` (results; the settings
used are in it), ``DIR/machine.json`` (CPU, memory, wall time), ``DIR/summary.md`` (our
numbers beside the study's, the settings named above the table) and PNG plots. Trial *i*
of every configuration sees the same world (paired design), seeded from (``--seed``, i),
so results do not depend on the number of workers or on a Dask cluster (``--scheduler``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from plansys.apps.socialnav import settings as st
    from plansys.cli import nav_options

    sub = parser.add_subparsers(dest="scenario", metavar="SCENARIO", required=True)
    a = sub.add_parser("approach", help="scenario 1 (Table 1): approach the person and return home")
    a.add_argument("--mission", choices=("pddl", "bt", "both"), default="both")
    nav_options.add_controller_argument(a, default="both", extra=("both",), help_default="both: dwb and teb")
    a.add_argument("--scene", choices=("house", "small_room"), default="house", help="where (default house)")
    t2 = sub.add_parser(
        "table2", help="Table 2: the approach mission in the small room, PDDL+TEB (simulated)"
    )
    d = sub.add_parser("dialog", help="scenario 2 (fig. 14): two 'move away' then three 'get close' requests")
    d.add_argument("--mission", choices=("pddl", "bt", "both"), default="both")
    d.add_argument(
        "--adaptive",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="only the adaptive robot (--adaptive) or only the one that ignores requests "
        "(--no-adaptive); default: both",
    )
    nav_options.add_controller_argument(d, default="teb", help_default="teb")
    r = sub.add_parser(
        "resources", help="fig. 15/16: CPU and peak memory per configuration against an idle baseline"
    )
    nw = sub.add_parser(
        "network",
        help="the resources report's network column: DDS traffic per configuration through ROS 2 "
        "(plansys[ros2]; root: a private network namespace per trial; docs/ros2.md)",
    )
    nw.add_argument("--trials", type=int, default=3, metavar="N", help="trials per configuration (default 3)")
    nw.add_argument("--seed", type=int, default=0, metavar="S", help="experiment seed (default 0)")
    nw.add_argument(
        "--real-time-factor", type=float, default=10.0, metavar="F", help="the simulator's (default 10)"
    )
    nw.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="writes DIR/network.json and DIR/network.md (default results/network); in a resources folder "
        "its report picks them up",
    )
    nw.add_argument("--quiet", action="store_true", help="no progress bar")
    fa = sub.add_parser(
        "factorial",
        help="{PDDL, BT} x {DWB, TEB} x {DWB goal behaviour ours, Nav2's} x {recoveries off, on}, paired trials",
    )
    do = sub.add_parser(
        "dose", help="τ against each knob of the stack model (dose-response), per layer and controller"
    )
    from plansys.apps.socialnav.dose import KNOBS

    do.add_argument(
        "--knob",
        choices=(*KNOBS, "all"),
        default="all",
        help="the knob to sweep (default all, one sub-folder each)",
    )
    ro = sub.add_parser(
        "robustness",
        help="Table 1 over master seeds, a walking person, goal tolerances: do the conclusions hold?",
    )
    ro.add_argument(
        "--seeds", type=int, default=5, metavar="K", help="master seeds (default 5: seed .. seed+4)"
    )
    t3 = sub.add_parser(
        "table3", help="Table 3: mission controller start-up to the robot moving, cold and warm, PDDL and BT"
    )
    t3.add_argument(
        "--cold", type=int, default=10, metavar="N", help="fresh processes per mission (default 10)"
    )
    al = sub.add_parser("all", help="every table and figure, plus report.md beside the study's numbers")
    al.add_argument(
        "--knobs",
        default=None,
        metavar="KNOB,...",
        help=f"the dose sweeps to run (default all: {', '.join(KNOBS)})",
    )
    al.add_argument(
        "--seeds", type=int, default=5, metavar="K", help="master seeds of the robustness part (default 5)"
    )
    for p in (r, al):
        p.add_argument(
            "--ros2-traffic",
            action="store_true",
            help="also measure each configuration's DDS traffic through ROS 2 (plansys[ros2]; root: "
            "a private network namespace per trial; docs/ros2.md)",
        )
    defaults = {
        "approach": 100,
        "table2": 100,
        "dialog": 25,
        "resources": 5,
        "factorial": 100,
        "dose": 20,
        "robustness": 100,
        "table3": 100,
        "all": 100,
    }
    parts = (
        ("approach", a),
        ("table2", t2),
        ("dialog", d),
        ("resources", r),
        ("factorial", fa),
        ("dose", do),
        ("robustness", ro),
        ("table3", t3),
        ("all", al),
    )
    for name, p in parts:
        p.add_argument(
            "--trials",
            type=int,
            default=defaults[name],
            metavar="N",
            help=f"trials per configuration (default {defaults[name]})",
        )
        p.add_argument("--seed", type=int, default=0, metavar="S", help="experiment seed (default 0)")
        p.add_argument(
            "--jobs", type=int, default=None, metavar="J", help="worker processes (default: available cores)"
        )
        p.add_argument(
            "--scheduler",
            default=None,
            metavar="tcp://HOST:PORT",
            help="run the trials on this Dask distributed scheduler (pip install 'plansys[cluster]')",
        )
        p.add_argument(
            "--out", default=None, metavar="DIR", help="output folder (default results/<scenario>)"
        )
        p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
        p.add_argument("--quiet", action="store_true", help="no progress bar")
        st.add_arguments(p)


def run(args: argparse.Namespace) -> int:
    from plansys.apps.socialnav import experiments as ex
    from plansys.apps.socialnav import settings as st
    from plansys.errors import ConfigError

    if args.trials < 1:
        raise ConfigError(f"--trials must be >= 1, not {args.trials}")
    if args.scenario == "network":
        return _run_network(args)
    jobs = args.jobs if args.jobs is not None else ex.default_jobs()
    if jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, not {jobs}")
    if args.scheduler is not None and not args.scheduler.startswith("tcp://"):
        raise ConfigError(f"--scheduler must look like tcp://HOST:PORT, not {args.scheduler!r}")
    settings = st.from_args(args)
    out = Path(args.out or f"results/{args.scenario}")
    opts = ex.RunOptions(
        trials=args.trials,
        seed=args.seed,
        jobs=jobs,
        out_dir=out,
        plots=not args.no_plots,
        progress=not args.quiet,
        settings=settings,
        scheduler=args.scheduler,
        ros2_traffic=getattr(args, "ros2_traffic", False),
    )
    if args.scenario == "approach":
        missions = ["pddl", "bt"] if args.mission == "both" else [args.mission]
        controllers = ["dwb", "teb"] if args.controller == "both" else [args.controller]
        _rows, summary, wall = ex.run_approach_experiment(missions, controllers, opts, scene=args.scene)
        print(ex.approach_table_md(summary["configurations"], summary["paired"]))
        n = sum(s["trials"] for s in summary["configurations"])
    elif args.scenario == "table2":
        from plansys.apps.socialnav import report

        _rows, summary, wall = report.run_table2(opts)
        print(report.table2_md(summary))
        n = sum(s["trials"] for s in summary["configurations"])
    elif args.scenario == "dialog":
        missions = ["pddl", "bt"] if args.mission == "both" else [args.mission]
        adaptive = [True, False] if args.adaptive is None else [bool(args.adaptive)]
        _rows, summary, wall = ex.run_dialog_experiment(missions, adaptive, opts, controller=args.controller)
        print(ex.dialog_table_md(summary["configurations"]))
        n = sum(s["trials"] for s in summary["configurations"])
    elif args.scenario == "resources":
        from plansys.apps.socialnav import resources

        summary, wall = resources.run_resources(opts)
        print(resources.resources_md(summary))
        n = sum(c["trials"] for c in summary["configurations"])
    elif args.scenario == "factorial":
        from plansys.apps.socialnav import factorial

        _rows, summary, wall = factorial.run_factorial(opts)
        print(factorial.factorial_md(summary))
        n = sum(c["trials"] for c in summary["cells"])
    elif args.scenario == "dose":
        from plansys.apps.socialnav import dose

        names = list(dose.KNOBS) if args.knob == "all" else [args.knob]
        n, wall = 0, 0.0
        for name in names:
            sub_opts = opts.with_(out_dir=out / name if len(names) > 1 else out)
            _rows, summary, w = dose.run_dose(name, sub_opts)
            print(f"## {name}\n\n{dose.dose_md(summary)}")
            n += len(_rows)
            wall += w
    elif args.scenario == "robustness":
        from plansys.apps.socialnav import robustness

        if args.seeds < 1:
            raise ConfigError(f"--seeds must be >= 1, not {args.seeds}")
        summary, wall = robustness.run_robustness(opts, seeds=args.seeds)
        print(robustness.robustness_md(summary))
        n = summary["trials"]
    elif args.scenario == "table3":
        from plansys.apps.socialnav import startup

        summary, wall = startup.run_table3(opts, cold=args.cold)
        print(startup.table3_md(summary))
        n = summary["runs"]
    else:
        from plansys.apps.socialnav import report
        from plansys.apps.socialnav.dose import knob

        knobs = (
            None if args.knobs is None else [knob(k.strip()).name for k in args.knobs.split(",") if k.strip()]
        )
        if args.seeds < 1:
            raise ConfigError(f"--seeds must be >= 1, not {args.seeds}")
        n, wall = report.run_all(opts, knobs=knobs, seeds=args.seeds)
        print((out / "report.md").read_text())
    where = f"Dask scheduler {args.scheduler}" if args.scheduler else f"{jobs} worker(s)"
    print(f"plansys: {n} trials in {wall:.1f} s on {where}; results in {out}/", file=sys.stderr)
    return 0


def _run_network(args: argparse.Namespace) -> int:
    """``plansys experiment network``: traffic trials, network.json / network.md, the table."""
    import math
    import time

    from plansys.apps.socialnav import experiments as ex
    from plansys.apps.socialnav import network
    from plansys.errors import ConfigError
    from plansys.ros2.netns import NetnsUnavailable

    if not (math.isfinite(args.real_time_factor) and args.real_time_factor > 0):
        raise ConfigError(f"--real-time-factor must be a positive number, got {args.real_time_factor}")
    out = Path(args.out or "results/network")
    bar = ex.Progress(args.trials * len(network.CONFIGURATIONS), enabled=not args.quiet)
    t0 = time.perf_counter()
    try:
        summary = network.measure_network(args.trials, args.seed, args.real_time_factor, on_trial=bar.advance)
    except NetnsUnavailable as exc:
        raise ConfigError(str(exc)) from None
    finally:
        bar.close()
    network.write_network(summary, out)
    print(network.network_md(summary))
    n = args.trials * len(network.CONFIGURATIONS)
    print(
        f"plansys: {n} ROS 2 trials in {time.perf_counter() - t0:.1f} s; results in {out}/", file=sys.stderr
    )
    return 0
