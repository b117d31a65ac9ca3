"""``plansys validate DOMAIN... PROBLEM PLAN``: is this plan valid, and if not, why.

The native validator (the same semantics as the knowledge base and the executor) says
which action, which condition and at what time; ``--up`` also asks unified-planning's
validator and reports whether the two agree. Exit 0 valid, 1 invalid, 2 bad input.
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE", help="DOMAIN... PROBLEM PLAN")
    from plansys.cli.common import add_strict_argument

    add_strict_argument(parser)
    parser.add_argument("--up", action="store_true", help="also validate with unified-planning's validator")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    from plansys.cli.common import load_domain_and_problem, print_json, read_text
    from plansys.errors import ConfigError
    from plansys.planner.plan import parse_plan_text
    from plansys.semantics.validate import validate_plan

    if len(args.files) < 3:
        raise ConfigError("expected DOMAIN... PROBLEM PLAN")
    *pddl_files, plan_file = args.files
    domain, problem = load_domain_and_problem(
        pddl_files, need_problem=True, strict=getattr(args, "strict", False)
    )
    plan = parse_plan_text(read_text(plan_file), file=plan_file)
    report = validate_plan(domain, problem, plan)
    out = {"valid": bool(report.ok), "message": report.message, "actions": len(plan.items)}
    if args.up:
        from plansys.planner.up_validate import validate_with_up

        up_ok, up_reason = validate_with_up(domain, problem, plan)
        out["up_valid"] = bool(up_ok)
        out["up_message"] = up_reason
        out["agree"] = bool(up_ok) == bool(report.ok)
    if args.json:
        print_json(out)
    else:
        print(("valid" if report.ok else "invalid") + (f": {report.message}" if report.message else ""))
        if args.up:
            print(
                f"unified-planning: {'valid' if out['up_valid'] else 'invalid'}"
                + (f" ({out['up_message']})" if out["up_message"] else "")
            )
    return 0 if report.ok else 1
