"""``plansys plan DOMAIN... PROBLEM [--planner NAME|auto] [--timeout S] [--json]``.

Prints the plan one action per line (``0.000: (move r2d2 bedroom living)  [5.000]``) and
a short status line on stderr, or with ``--json`` one object (``PlanResult.to_json_dict``).
Exit codes: 0 solved, 1 no plan (unsolvable / timeout / unsupported / error), 2 bad input.
Imports stay light: unified-planning is only loaded when the in-process search did not
already return a validated plan.
"""

from __future__ import annotations

import argparse
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="+", metavar="FILE", help="one or more domain files, then the problem file"
    )
    parser.add_argument(
        "--planner",
        default="auto",
        help="'auto' (default portfolio), 'native' (in-process search) or an installed UP engine "
        "(tamer, aries, fast-downward, pyperplan, ...)",
    )
    parser.add_argument(
        "--timeout", type=float, default=10.0, metavar="SECONDS", help="wall-clock limit (default 10)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the text plan")
    parser.add_argument(
        "--validate",
        choices=("native", "up"),
        default="native",
        help="also check in-process plans with UP's validator ('up')",
    )


def run(args: argparse.Namespace) -> int:
    from plansys.cli.common import load_domain_and_problem, print_json
    from plansys.errors import ConfigError
    from plansys.planner.portfolio import Planner

    if args.timeout is None or not args.timeout > 0:
        raise ConfigError(f"--timeout must be a positive number of seconds, not {args.timeout}")
    domain, problem = load_domain_and_problem(list(args.files), need_problem=True)
    with Planner(planner=args.planner, timeout=args.timeout, validate=args.validate) as planner:
        result = planner.solve(domain, problem)
    if args.json:
        print_json(result.to_json_dict())
    elif result.plan is not None:
        text = result.plan.to_text()
        if text:
            print(text)
    status = f"plansys: {result.status} by {result.planner} in {result.plan_time_s:.3f} s"
    if result.plan is not None:
        status += f", {len(result.plan)} actions, makespan {result.plan.makespan:.3f}"
    if result.message and not result.solved:
        status += f": {result.message}"
    print(status, file=sys.stderr)
    return 0 if result.solved else 1
