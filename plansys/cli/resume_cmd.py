"""``plansys resume FILE [run's options]``: continue a mission from its journal.

The journal (``plansys run --journal FILE``) gives the domain, the problem, every change
since and the options the mission ran with; options given here replace those (the
endpoints of ``--remote`` are always given again). The knowledge base is rebuilt from the
journal, the actions the dead process left open are decided by their executors' policy
(:mod:`plansys.journal.resume`: re-attached when ``resumable``, else cancelled and rolled
back), and the mission goes on, journaled in the same file, with the rest of its plan when
that still works, else with a new plan. A journal of a finished mission prints "already
finished" (exit 0 when it succeeded, 1 otherwise).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="the journal of `plansys run --journal FILE`")
    from plansys.cli.common import add_strict_argument
    from plansys.cli.run_cmd import add_run_options

    add_strict_argument(parser)
    add_run_options(parser, resume=True)
    parser.set_defaults(_parser=parser)


def resumed_spec(args: argparse.Namespace, journaled: dict) -> Any:
    """The journaled :class:`~plansys.mission.MissionSpec` with the options given on this
    command line (those that differ from their defaults) in their place."""
    from dataclasses import fields

    from plansys.cli.run_cmd import mission_spec
    from plansys.mission import MissionSpec

    parser: argparse.ArgumentParser = args._parser
    given = {k for k, v in vars(args).items() if not k.startswith("_") and v != parser.get_default(k)}
    args.journal = args.file
    nav = {"controller", "dwb_critics", "costmap_layers"} & given
    here = mission_spec(args, navigation=bool(nav))  # the navigation plugins are read only when named
    known = {f.name for f in fields(MissionSpec)}
    base = {k: v for k, v in journaled.items() if k in known}
    if "fail_actions" in base:
        base["fail_actions"] = tuple(base["fail_actions"])
    spec = MissionSpec(**base) if base else MissionSpec()
    option_of = {
        "mode": "mode",
        "max_replans": "max_replans",
        "start_wait": "start_wait",
        "overrun_pct": "overrun_pct",
        "time_limit": "time_limit",
        "realtime": "realtime",
        "dry_run": "dry_run",
        "fail_actions": "fail_action",
        "planner": "planner",
        "planner_timeout": "timeout",
        "controller": "controller",
        "seed": "seed",
        "person_yaw": "person_yaw",
        "journal_sync": "journal_sync",
    }
    changes = {f: getattr(here, f) for f, dest in option_of.items() if dest in given}
    if {"dwb_critics", "costmap_layers"} & given:
        changes["world_options"] = {**spec.world_options, **here.world_options}
    spec = spec.replace(journal=args.file, **changes)
    for f, dest in option_of.items():  # what the run's code reads from args directly
        if f not in ("fail_actions", "planner_timeout"):
            setattr(args, dest, getattr(spec, f))
    args.fail_action = list(spec.fail_actions)
    args.timeout = spec.planner_timeout
    return spec


def run(args: argparse.Namespace) -> int:
    from plansys.cli.run_cmd import execute_mission
    from plansys.journal.resume import Resumption, already_finished

    r = Resumption.load(args.file)
    if r.finished:
        print(f"plansys: {already_finished(r.history)}", file=sys.stderr)
        return 0 if r.history.end.info == "succeeded" else 1  # type: ignore[union-attr]
    spec = resumed_spec(args, r.spec_data)
    from plansys.execution.dryrun import parse_fail_spec

    parse_fail_spec(spec.fail_actions)
    de, pe = r.rebuild()
    if r.dropped_literals:
        print(
            f"plansys: warning: {r.dropped_literals} timed initial literal(s) had not happened when the "
            "process died; they are dropped (their clock does not survive the process)",
            file=sys.stderr,
        )
    args.plan = None
    state: dict[str, Any] = {}

    def first(planner: Any) -> Any:
        plan = state.get("plan")
        if plan is not None:
            return plan
        if planner is None:
            return None
        res = planner.solve(de.domain, pe.to_problem())
        if not res.solved:
            print(
                f"plansys: no plan from the resumed state ({res.status} by {res.planner}): {res.message}",
                file=sys.stderr,
            )
            r.journal.end("failed", f"no plan from the resumed state: {res.message}")  # type: ignore[union-attr]
            return None
        if not args.json:
            print(f"plan ({len(res.plan.items)} actions, {res.planner}, {res.plan_time_s * 1000:.1f} ms):")
            print(res.plan.to_text())
        return res.plan

    def prepared(mission: Any) -> None:  # build_mission put the world back (world_state below)
        if r.history.world and callable(getattr(mission.world, "restore_journal_state", None)):
            print("resume: the embedded world restarts from its journaled robot and people", file=sys.stderr)

    from plansys.execution import RealClock, SimClock

    clock = RealClock() if spec.realtime else SimClock()
    journal = r.begin(spec, clock)
    journal.clock = clock
    waiting = [d for d in r.decisions if d.was == "waiting"]
    for d in r.decisions:
        if d.was != "waiting":
            print(f"resume: [{d.ex}:{d.action}] ({d.label}) {d.was} -> {d.now}: {d.why}", file=sys.stderr)
    if waiting:
        print(
            f"resume: {len(waiting)} action(s) had not started; they go back into the plan", file=sys.stderr
        )
    plan, why = r.remainder()
    print(
        f"resume: {why}" + ("" if plan is not None else "; planning from the current state"), file=sys.stderr
    )
    state["plan"] = plan
    return execute_mission(
        args,
        spec,
        de,
        pe,
        plan,
        first=first,
        journal=journal,
        prepared=prepared,
        clock=clock,
        world_state=r.history.world,
    )
