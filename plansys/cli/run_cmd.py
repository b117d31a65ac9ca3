"""``plansys run DOMAIN... PROBLEM``: plan (or read ``--plan``) and execute.

Options: ``--planner NAME|auto``, ``--plan FILE`` (text or JSON form of ``plansys plan``,
validated against the problem first), ``--dry-run`` (every action waits its planned
duration; ``--fail-action NAME[:N]`` makes the N-th dispatch of NAME fail),
``--max-replans K``, ``--realtime`` (wall clock instead of simulated time), ``--mode
event|timed``, ``--start-wait S``, ``--overrun-pct P``, ``--log FILE.jsonl``, ``--dot FILE``,
``--json`` (one object at the end: status, replans, makespan, actions).

Without ``--dry-run`` actions are bound to executors from the entry-point group
``plansys.executors``; every action nobody can perform is listed before anything starts
(exit 2). Exit 0 when the goal was reached, 1 when the execution failed or was cancelled.

The mission (clock, performers, the embedded world of a ``plansys.worlds`` provider, the
executor's options) is set up by :func:`plansys.mission.build_mission` from the
:class:`~plansys.mission.MissionSpec` the options make (:func:`mission_spec`); world providers
receive that spec.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="+", metavar="FILE", help="one or more domain files, then the problem file"
    )
    from plansys.cli.common import add_strict_argument

    add_strict_argument(parser)
    add_run_options(parser)


def add_run_options(parser: argparse.ArgumentParser, resume: bool = False) -> None:
    """Every option of ``plansys run`` but its files (``resume``: also without ``--plan``
    and ``--journal``, which the journal gives)."""
    parser.add_argument(
        "--planner", default="auto", help="'auto' (default), 'native' or an installed UP engine"
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=10.0,
        metavar="SECONDS",
        help="planner time limit per call (default 10)",
    )
    if not resume:
        parser.add_argument(
            "--plan", metavar="FILE", help="execute this plan (text or JSON) instead of planning"
        )
    parser.add_argument(
        "--dry-run", action="store_true", help="perform every action by waiting its planned duration"
    )
    parser.add_argument(
        "--fail-action",
        action="append",
        default=[],
        metavar="NAME[:N]",
        help="with --dry-run: make the N-th dispatch (default 1st) of action NAME fail; repeatable",
    )
    parser.add_argument(
        "--max-replans", type=int, default=0, metavar="K", help="replan at most K times after failures"
    )
    parser.add_argument(
        "--realtime", action="store_true", help="run on the wall clock (default: simulated time)"
    )
    parser.add_argument(
        "--mode",
        choices=("event", "timed"),
        default="event",
        help="event: start when dependencies are done (default); timed: also keep the plan's offsets",
    )
    parser.add_argument(
        "--start-wait",
        type=float,
        default=5.0,
        metavar="S",
        help="seconds an at-start condition may stay false",
    )
    parser.add_argument(
        "--overrun-pct",
        type=float,
        default=None,
        metavar="P",
        help="fail actions running P%% longer than planned",
    )
    parser.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="S",
        help="cancel the execution after S clock seconds",
    )
    parser.add_argument("--log", metavar="FILE.jsonl", help="write every event as one JSON object per line")
    parser.add_argument(
        "--dot", metavar="FILE", help="write the execution graph (coloured by final state) as DOT"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object at the end")
    parser.add_argument(
        "--monitor", action="store_true", help="full-screen live monitor while it runs (needs a terminal)"
    )
    from plansys.web.launch import add_web_argument  # the live web view (docs/view.md)

    add_web_argument(parser)
    add_journal_arguments(parser, resume)
    parser.add_argument(
        "--serve",
        metavar="EP",
        help="serve the mission where shells and monitors attach (plansys shell --attach EP), e.g. tcp/127.0.0.1:7450",
    )
    parser.add_argument(
        "--serve-writes",
        action="store_true",
        help="with --serve, no --fleet: attached shells may change the mission (every local process is trusted)",
    )
    world = parser.add_argument_group("embedded world (used by world providers, e.g. the social_nav domain)")
    from plansys.cli import nav_options

    nav_options.add_arguments(world, default=None)  # --controller, --dwb-critics, --costmap-layers
    world.add_argument("--seed", type=int, default=0, help="seed of the simulated world (default 0)")
    world.add_argument(
        "--person-yaw",
        type=float,
        default=None,
        metavar="RAD",
        help="heading of the person (default: facing the robot)",
    )
    world.add_argument(
        "--plot", metavar="FILE.png", help="write a picture of the trial (worlds that can draw one)"
    )
    from plansys.remote.run_support import add_run_arguments  # remote performers (docs/remote.md)

    add_run_arguments(parser)
    from plansys.ros2.mission import add_arguments as add_ros2_arguments  # docs/ros2.md

    add_ros2_arguments(parser)


def add_journal_arguments(parser: argparse.ArgumentParser, resume: bool = False) -> None:
    """``--journal FILE`` (not for ``resume``) and ``--journal-sync`` (docs/service.md)."""
    if not resume:
        parser.add_argument(
            "--journal",
            metavar="FILE",
            help="record every change before it takes effect in FILE (SQLite); `plansys resume FILE` continues it",
        )
    parser.add_argument(
        "--journal-sync",
        choices=("normal", "full"),
        default="normal",
        help="normal: the journal survives a killed process (default); full: also a power cut (fsync per commit)",
    )


def mission_spec(args: argparse.Namespace, navigation: bool = True) -> Any:
    """The :class:`~plansys.mission.MissionSpec` of the options (raises ConfigError on a
    value no mission can use, naming the option). ``navigation=False``: without the
    navigation plugins' options (``plansys resume`` keeps the journaled ones)."""
    from plansys.cli import nav_options
    from plansys.errors import ConfigError
    from plansys.mission import MissionSpec

    if getattr(args, "local", None) and not getattr(args, "remote", False):
        raise ConfigError("--local mixes local executors with remote performers; add --remote")
    if (
        getattr(args, "fleet", None)
        and not getattr(args, "remote", False)
        and not getattr(args, "serve", None)
    ):
        raise ConfigError(
            "--fleet is the identity for remote performers or the service; add --remote or --serve EP"
        )
    if getattr(args, "web_wait", False) and getattr(args, "web", None) is None:
        raise ConfigError("--web-wait waits for a page of the web view; add --web [HOST:]PORT")
    if getattr(args, "web", None) is not None:
        from plansys.web.launch import parse_bind, require_web

        parse_bind(args.web)
        require_web()
    return MissionSpec(
        mode=args.mode,
        max_replans=args.max_replans,
        start_wait=args.start_wait,
        overrun_pct=args.overrun_pct,
        time_limit=args.time_limit,
        realtime=args.realtime,
        dry_run=args.dry_run,
        fail_actions=tuple(args.fail_action),
        planner=args.planner,
        planner_timeout=args.timeout,
        controller=args.controller,
        seed=args.seed,
        person_yaw=args.person_yaw,
        world_options={
            **(nav_options.world_options(args) if navigation else {}),
            **({"ros2": True} if getattr(args, "ros2", False) else {}),
        },
        journal=getattr(args, "journal", None),
        journal_sync=getattr(args, "journal_sync", "normal"),
        serve=getattr(args, "serve", None),
        serve_writes=getattr(args, "serve_writes", False),
    )


def service_settings(args: argparse.Namespace) -> Any:
    """The Zenoh identity of ``--serve``: the run's ``--fleet`` / ``--insecure`` /
    ``--namespace`` / ``--config``, connecting nowhere (readers connect to it)."""
    from plansys.remote.session import SessionSettings

    return SessionSettings(
        config_file=getattr(args, "config", None),
        namespace=getattr(args, "namespace", None),
        fleet=getattr(args, "fleet", None),
        insecure=bool(getattr(args, "insecure", False)),
    )


def run(args: argparse.Namespace) -> int:
    if getattr(args, "ros2", False) or getattr(args, "plansys2_performers", False):
        from plansys.ros2.mission import run_on_ros2  # the robot's clock, world and topics (docs/ros2.md)

        return run_on_ros2(args, _run)
    return _run(args)


def _run(args: argparse.Namespace, ros: Any = None) -> int:
    """``plansys run``; ``ros``: the mission's ROS 2 side (plansys.ros2.mission.RosMission)."""
    from plansys.cli.common import load_domain_and_problem
    from plansys.domain_expert import DomainExpert
    from plansys.execution.dryrun import parse_fail_spec
    from plansys.problem_expert import ProblemExpert

    spec = mission_spec(args)
    parse_fail_spec(spec.fail_actions)  # a malformed NAME[:N] is refused before anything is read
    args._journal_file = None
    if spec.journal is not None:
        from plansys.journal.store import NewJournal

        # refused before planning (a journal is never overwritten); made while we read and plan
        args._journal_file = NewJournal(spec.journal, spec.journal_sync)
    try:
        domain, problem = load_domain_and_problem(
            list(args.files), need_problem=True, strict=getattr(args, "strict", False)
        )
        de = DomainExpert(domain)
        pe = ProblemExpert(de)
        pe.load_problem(problem)
        plan = _plan_file(args, de, pe) if args.plan else None
        return execute_mission(
            args,
            spec,
            de,
            pe,
            plan,
            first=lambda planner: _first_plan(args, planner, domain, problem),
            clock=ros.clock if ros is not None else None,
            ros=ros,
        )
    finally:
        if args._journal_file is not None:
            args._journal_file.discard()  # the mission never started: no file is left


def execute_mission(
    args: argparse.Namespace,
    spec: Any,
    de: Any,
    pe: Any,
    plan: Any,
    first: Any = None,
    journal: Any = None,
    prepared: Any = None,
    clock: Any = None,
    ros: Any = None,
    world_state: dict | None = None,
) -> int:
    """Plan (``plan`` None: ``first(planner)``), set the mission up, execute it as long as
    its world keeps it alive, print the outcome; the exit code. ``journal``: the one
    ``plansys resume`` continues (else ``spec.journal`` opens a new one); ``prepared(mission)``
    runs once the mission is built, before anything is executed; ``world_state``: the
    journaled world state a resumed mission's world restarts from (``build_mission``)."""
    from plansys.execution import RealClock, SimClock

    if clock is None:
        clock = RealClock() if spec.realtime else SimClock()
    planner = None
    if plan is None or spec.max_replans > 0:
        from plansys.planner import Planner

        # a user who names the in-process search gives it the whole time limit (the
        # portfolio's default native budget is a fraction of a second)
        extra = {"native_budget_s": spec.planner_timeout} if spec.planner == "native" else {}
        planner = Planner(planner=spec.planner, timeout=spec.planner_timeout, **extra)
    from plansys.web.launch import start_web

    args._web = start_web(getattr(args, "web", None))  # its own process; stopped below
    result = None
    remote = None
    mission = None
    closing = None
    try:
        if getattr(args, "remote", False):  # remote performers: wall clock, bindings from liveliness
            from plansys.remote.run_support import RemoteRun

            remote = RemoteRun(args)
            clock = remote.clock
            if journal is not None:
                journal.attach(pe, clock)
        if plan is None:
            plan = first(planner) if first is not None else None
            if plan is None:
                return 1
        mission = _mission(args, spec, de, pe, plan, clock, remote, ros, journal, world_state)
        if mission.service is not None:
            _announce(mission.service)
        if prepared is not None:
            prepared(mission)

        def execution(plan: Any, k: int = 0) -> Any:
            ex = mission.executor(plan, planner)
            if ros is not None:
                ros.attach(ex, pe)  # the mission topics (plansys/actions, /knowledge, /plan)
            return _execute(args, ex, pe, plan, append=k > 0, world=mission.world)

        result = execution(plan)
        keep_alive = remote.keep_alive() if remote is not None else getattr(mission.world, "keep_alive", None)
        if callable(keep_alive):  # the world goes on after the goal (e.g. a dialog): run_mission
            from plansys.cli.run_mission import run_mission

            if planner is None:
                from plansys.planner import Planner

                planner = Planner(planner=spec.planner, timeout=spec.planner_timeout)
            count = iter(range(1, 1_000_000))
            result = run_mission(
                result, lambda: execution(None, next(count)), pe, clock, keep_alive, spec.time_limit
            )
        closing = mission.journal
        mission.end(
            result, wait=False
        )  # the journal (if any): the mission is over (its file tidied while we print)
    finally:
        if planner is not None:
            planner.close()
        if remote is not None and result is None:  # no plan, rejected plan, interrupted
            remote.close()
        if args._web is not None:
            args._web.stop()
        if mission is not None:  # interrupted (resumable): the journal closed without an end
            mission.close()
        elif journal is not None:
            journal.close()
    if remote is not None:  # the world (if any) is in the performer: ask it, then leave
        try:
            metrics = remote.metrics(result.succeeded)
        finally:
            remote.close()
    else:
        metrics = mission.report(result.succeeded, args.plot)  # type: ignore[union-attr]
        if metrics is None and args.plot:
            print(
                "plansys: --plot needs a world that can draw (e.g. the social_nav domain); no picture written",
                file=sys.stderr,
            )
    _print_result(args, result, metrics)
    if closing is not None:
        closing.writer.wait_closed()
    return 0 if result.succeeded else 1


def _announce(service: Any) -> None:
    """Say on stderr where the mission is served and who may change it."""
    from plansys.cli.performer_cmd import warn_if_exposed

    warn_if_exposed(service.settings)
    who = (
        "members with the 'operate' right may change it"
        if service.fleet
        else ("attached shells may change it" if service.writes else "read-only")
    )
    print(
        f"plansys: mission {service.mission_id} served on {', '.join(service.settings.listen)} ({who})",
        file=sys.stderr,
    )


def _plan_file(args: argparse.Namespace, de: Any, pe: Any) -> Any:
    """The plan of ``--plan FILE``, refused unless it is valid for the problem."""
    from plansys.cli.common import read_text
    from plansys.execution.graph import PlanRejected
    from plansys.planner.plan import parse_plan_text
    from plansys.semantics.validate import validate_plan

    plan = parse_plan_text(read_text(args.plan), file=args.plan)
    report = validate_plan(de, pe, plan)
    if not report.ok:
        raise PlanRejected(f"{args.plan}: the plan is not valid for this problem: {report.message}")
    return plan


def _first_plan(args: argparse.Namespace, planner: Any, domain: Any, problem: Any) -> Any:
    """Plan before executing; None (after saying why) when there is no plan."""
    from plansys.cli.common import print_json

    res = planner.solve(domain, problem)
    if not res.solved:
        print(f"plansys: no plan ({res.status} by {res.planner}): {res.message}", file=sys.stderr)
        if args.json:
            print_json(
                {
                    "status": "failed",
                    "replans": 0,
                    "makespan": 0.0,
                    "actions": [],
                    "message": f"no plan: {res.status} {res.message}".strip(),
                }
            )
        return None
    if not args.json:
        print(f"plan ({len(res.plan.items)} actions, {res.planner}, {res.plan_time_s * 1000:.1f} ms):")
        print(res.plan.to_text())
    return res.plan


def _mission(
    args: argparse.Namespace,
    spec: Any,
    de: Any,
    pe: Any,
    plan: Any,
    clock: Any,
    remote: Any,
    ros: Any = None,
    journal: Any = None,
    world_state: dict | None = None,
) -> Any:
    """The mission (:func:`plansys.mission.build_mission`): with ``--remote`` the live
    performers (on top of the dry-run fallback with ``--dry-run``) and no local world; with
    ``--plansys2-performers`` PlanSys2's performers and no local world; refuses a plan with
    an action nobody performs."""
    from plansys.execution import ExecutorRegistry
    from plansys.execution.graph import PlanRejected
    from plansys.mission import build_mission, performers

    served = service_settings(args) if spec.serve else None
    new = getattr(args, "_journal_file", None)  # the new journal's file, being made (plansys run)
    if ros is not None and getattr(args, "plansys2_performers", False):
        return build_mission(
            spec.replace(world=False),
            de,
            pe,
            plan,
            clock=clock,
            registry=ros.plansys2_registry(),
            journal=journal,
            session_settings=served,
            journal_file=new,
        )
    if remote is None:
        return build_mission(
            spec,
            de,
            pe,
            plan,
            clock=clock,
            journal=journal,
            session_settings=served,
            journal_file=new,
            world_state=world_state,
        )
    registry = performers(spec) if spec.dry_run else ExecutorRegistry()
    remote.prepare(registry, de, pe, plan, spec)
    missing = registry.missing((it.name, tuple(it.args)) for it in plan.items)
    if missing:
        raise PlanRejected(
            "no live performer offers "
            + ", ".join(missing)
            + f" (waited {args.wait_performers:g} s; start `plansys performer ...`, or check --connect/--listen/--namespace)"
        )
    return build_mission(
        spec.replace(world=False),
        de,
        pe,
        plan,
        clock=clock,
        registry=registry,
        journal=journal,
        journal_file=new,
    )


def _execute(
    args: argparse.Namespace, ex: Any, pe: Any, plan: Any, append: bool = False, world: Any = None
) -> Any:
    """Run the executor with the log, the progress view, the live monitor or the web view;
    write the DOT (``append``: a later execution of the same mission adds to the log)."""
    from plansys.execution.progress import ProgressView
    from plansys.web.record import MissionRecorder

    log_stream = open(args.log, "a" if append else "w", encoding="utf-8") if args.log else None  # noqa: SIM115
    recorder = None
    try:
        if log_stream is not None:  # events, knowledge, graphs, world frames: plansys view replays it
            recorder = MissionRecorder(log_stream, ex, pe, world)
            recorder.start()
            ex.subscribe(recorder)
        if args.monitor:  # full-screen view; the run goes on a thread, the UI samples its events
            from plansys.monitor import monitor_run

            execute = lambda: monitor_run(ex, pe, plan, timeout=args.time_limit)  # noqa: E731
        else:
            view = ProgressView(ex)
            if view.enabled:  # a terminal: a disabled view would only cost events
                ex.subscribe(view)
            execute = lambda: ex.run(timeout=args.time_limit)  # noqa: E731
        web = getattr(args, "_web", None)
        if web is not None:  # the web view's feed samples the run (its server is another process)
            from plansys.web.launch import web_run

            wait = bool(getattr(args, "web_wait", False)) and not append  # the mission's first run only
            execute = lambda run=execute: web_run(web, ex, pe, plan, world, run=run, wait_page=wait)  # noqa: E731
        try:
            result = execute()
        except KeyboardInterrupt:
            ex.cancel("interrupted")  # every running executor gets its cancel() before we exit
            raise
    finally:
        if recorder is not None:
            recorder.close()
        if log_stream is not None:
            log_stream.close()
    if args.dot:
        from plansys.execution.dot import executor_dot

        with open(args.dot, "w", encoding="utf-8") as fh:
            fh.write(executor_dot(ex))
    return result


def _print_result(args: argparse.Namespace, result: Any, metrics: dict | None) -> None:
    from plansys.cli.common import print_json

    if args.json:
        out = result.to_json_dict()
        if metrics is not None:
            out["metrics"] = metrics
        print_json(out)
    else:
        print("execution:")
        for a in result.actions:
            t = "-" if a.started is None else f"{a.started:.3f}"
            print(
                f"{t:>9}: ({a.label})  [{a.duration:.3f}]  {a.state}"
                + (f" by {a.performer}" if a.performer else "")
                + (f": {a.message}" if a.state != "succeeded" and a.message else "")
            )
            for tried in a.attempts:  # remote: who was tried before, and why it was given up
                print(f"{'':>11}earlier on {tried.performer} ({tried.outcome}): {tried.reason}")
        if metrics is not None:
            from plansys.cli.metrics_table import metrics_table

            print("metrics:")
            print(metrics_table(metrics))
        if args.plot and metrics is not None:
            print(f"picture: {args.plot}")
    print(
        f"plansys: {result.status}, {result.replans} replan(s), makespan {result.makespan:.3f}"
        + (f": {result.message}" if result.message and not result.succeeded else ""),
        file=sys.stderr,
    )
