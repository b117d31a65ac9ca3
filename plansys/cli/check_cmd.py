"""``plansys check DOMAIN... [PROBLEM] [--json]``: read and validate PDDL, print a summary.

Exit 0 when everything reads, 2 otherwise (with file, line and column of the error).
"""

from __future__ import annotations

import argparse

from plansys.errors import PlansysError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="+", metavar="FILE", help="domain file(s), then optionally a problem file"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def summarize(domain, problem) -> dict:
    """Counts a user looks at to see that the file was understood."""
    summary: dict = {
        "domain": {
            "name": domain.name,
            "requirements": list(domain.requirements),
            "types": len(domain.types),
            "constants": len(domain.constants),
            "predicates": len(domain.predicates),
            "functions": len(domain.functions),
            "actions": len(domain.actions),
            "durative_actions": len(domain.durative_actions),
            "derived_predicates": len(domain.derived),
        }
    }
    if problem is not None:
        summary["problem"] = {
            "name": problem.name,
            "objects": len(problem.objects),
            "facts": len(problem.init_facts),
            "fluents": len(problem.init_fluents),
            "timed_literals": len(problem.timed_literals),
            "goal": _goal_size(problem.goal),
        }
    return summary


def _goal_size(goal) -> int:
    from plansys.pddl.model import And

    return len(goal.args) if isinstance(goal, And) else 1


def run(args: argparse.Namespace) -> int:
    from plansys.cli.common import load_domain_and_problem, print_json

    try:
        domain, problem = load_domain_and_problem(args.files, need_problem=False)
    except PlansysError as err:
        if args.json:
            print_json({"ok": False, "errors": [err.to_dict()]})
            return 2
        raise
    summary = summarize(domain, problem)
    if args.json:
        print_json({"ok": True, "errors": [], **summary})
        return 0
    d = summary["domain"]
    print(
        f"domain {d['name']}: {d['types']} types, {d['constants']} constants, {d['predicates']} predicates, "
        f"{d['functions']} functions, {d['actions']} actions, {d['durative_actions']} durative actions, "
        f"{d['derived_predicates']} derived predicates"
    )
    if "problem" in summary:
        p = summary["problem"]
        print(
            f"problem {p['name']}: {p['objects']} objects, {p['facts']} facts, {p['fluents']} fluents, "
            f"{p['timed_literals']} timed literals, goal of {p['goal']} terms"
        )
    print("ok")
    return 0
