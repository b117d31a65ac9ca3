"""``plansys experiment approach|dialog``: the social-navigation study's experiments.

Writes ``DIR/trials.csv`` (one row per trial), ``DIR/summary.json``, ``DIR/summary.md``
(our numbers beside the study's) and PNG plots. Trials run on ``--jobs`` worker processes;
each trial's seed comes from (``--seed``, configuration, trial index), so results do not
depend on the number of workers.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="scenario", metavar="SCENARIO", required=True)
    a = sub.add_parser("approach", help="scenario 1: approach the person and return home")
    a.add_argument("--mission", choices=("pddl", "bt", "both"), default="both")
    a.add_argument("--controller", choices=("dwb", "teb", "both"), default="both")
    d = sub.add_parser("dialog", help="scenario 2: two 'move away' then three 'get close' requests")
    d.add_argument("--mission", choices=("pddl", "bt", "both"), default="pddl")
    d.add_argument(
        "--adaptive",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="only the adaptive robot (--adaptive) or only the one that ignores requests "
        "(--no-adaptive); default: both",
    )
    d.add_argument(
        "--controller", choices=("dwb", "teb"), default="teb", help="local controller (default teb)"
    )
    for p in (a, d):
        p.add_argument(
            "--trials", type=int, default=10, metavar="N", help="trials per configuration (default 10)"
        )
        p.add_argument("--seed", type=int, default=0, metavar="S", help="experiment seed (default 0)")
        p.add_argument(
            "--jobs", type=int, default=None, metavar="J", help="worker processes (default: available cores)"
        )
        p.add_argument(
            "--out", default=None, metavar="DIR", help="output folder (default results/<scenario>)"
        )
        p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
        p.add_argument("--quiet", action="store_true", help="no progress bar")
        p.add_argument(
            "--bt-rate",
            default="1",
            metavar="HZ|event",
            help="tick rate of the behavior tree: 1 (the study's, default), any rate in Hz, or 'event'",
        )


def run(args: argparse.Namespace) -> int:
    from plansys.apps.socialnav import experiments as ex
    from plansys.errors import ConfigError

    if args.trials < 1:
        raise ConfigError(f"--trials must be >= 1, not {args.trials}")
    jobs = args.jobs if args.jobs is not None else ex.default_jobs()
    if jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, not {jobs}")
    bt_rate = _bt_rate(args.bt_rate)
    out = Path(args.out or f"results/{args.scenario}")
    missions = ["pddl", "bt"] if args.mission == "both" else [args.mission]
    if args.scenario == "approach":
        controllers = ["dwb", "teb"] if args.controller == "both" else [args.controller]
        _rows, summary, wall = ex.run_approach_experiment(
            missions,
            controllers,
            args.trials,
            args.seed,
            jobs,
            out,
            plots=not args.no_plots,
            progress=not args.quiet,
            bt_rate=bt_rate,
        )
        table = ex.approach_table_md(summary)
    else:
        adaptive = [True, False] if args.adaptive is None else [bool(args.adaptive)]
        _rows, summary, wall = ex.run_dialog_experiment(
            missions,
            adaptive,
            args.trials,
            args.seed,
            jobs,
            out,
            plots=not args.no_plots,
            progress=not args.quiet,
            controller=args.controller,
            bt_rate=bt_rate,
        )
        table = ex.dialog_table_md(summary)
    print(table)
    print(
        f"plansys: {sum(s['trials'] for s in summary)} trials in {wall:.1f} s on {jobs} worker(s); results in {out}/",
        file=sys.stderr,
    )
    return 0


def _bt_rate(text: str) -> float | str:
    """``event`` or a positive number of ticks per second."""
    from plansys.errors import ConfigError

    if text.strip().lower() == "event":
        return "event"
    try:
        rate = float(text)
    except ValueError:
        rate = float("nan")
    if not rate > 0 or rate == float("inf"):
        raise ConfigError(f"--bt-rate must be a positive number of ticks per second or 'event', not {text!r}")
    return rate
