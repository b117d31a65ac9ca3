"""``plansys shell DOMAIN... [PROBLEM]``: PlanSys2's terminal over one knowledge base.

At a terminal: a prompt with history, completion and colours. With standard input not a
terminal (``plansys shell d.pddl < commands``, a heredoc): one command per line, only
the answers are printed (errors on stderr as ``<stdin>:LINE:COL: error: ...``); every line
runs and the exit code is 1 when one failed, 0 otherwise; ``--fail-fast`` stops at the
first failed line (exit 1). ``-c LINE`` lines are a script the same way.

``--connect EP``: performers of a remote deployment (package ``plansys.remote``) join
``check actors`` (:mod:`plansys.shell.remote_actors`) and perform ``run``'s actions
(:mod:`plansys.shell.remote_run`); ``--fleet DIR/ID``: as that fleet member (mutual TLS).

``--attach EP`` (no files): the terminal on a running mission served there (``plansys run
... --serve EP``; :mod:`plansys.shell.attached`): every read command on its knowledge base,
and its writes sent to it; ``--mission ID`` when several are served there.
"""

from __future__ import annotations

import argparse
import os
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="*", metavar="FILE", help="one or more domain files, then optionally a problem"
    )
    parser.add_argument(
        "--attach",
        metavar="EP",
        help="the terminal on a running mission served at EP (plansys run ... --serve EP); no files",
    )
    parser.add_argument(
        "--mission", metavar="ID", help="with --attach: which mission, when several are served"
    )
    from plansys.cli.common import add_strict_argument

    add_strict_argument(parser)
    parser.add_argument(
        "--dry-run", action="store_true", help="'run' simulates every performer (same as 'set dry-run on')"
    )
    parser.add_argument(
        "--planner", default="auto", help="'auto' (default), 'native' or an installed UP engine"
    )
    parser.add_argument(
        "--timeout", type=float, default=10.0, metavar="SECONDS", help="planner time limit (default 10)"
    )
    parser.add_argument(
        "--realtime", action="store_true", help="'run' on the wall clock (default: simulated time)"
    )
    parser.add_argument(
        "--monitor", action="store_true", help="every 'run' opens the live monitor (terminal only)"
    )
    from plansys.web.launch import add_web_argument  # every 'run' shows in the web view

    add_web_argument(parser)
    parser.add_argument(
        "--fail-fast",
        action="store_true",
        help="scripts: stop at the first failed command (exit 1); without it every line runs and a failed one still makes the exit code 1",
    )
    parser.add_argument(
        "--connect", metavar="EP", help="remote performers' endpoint, e.g. tcp/127.0.0.1:7447"
    )
    parser.add_argument(
        "--fleet",
        metavar="DIR/ID",
        help="with --connect: this fleet member's folder (plansys fleet init): mutual TLS, its rights",
    )
    parser.add_argument(
        "--insecure",
        action="store_true",
        help="with --connect, no --fleet: allow a non-loopback endpoint (anyone reaching it is trusted)",
    )
    parser.add_argument(
        "--wait-performers",
        type=float,
        default=5.0,
        metavar="S",
        help="with --connect: 'run' waits up to S s for remote performers of the plan's actions",
    )
    parser.add_argument(
        "-c", "--command", action="append", default=[], metavar="LINE", help="run LINE (repeatable) and exit"
    )


def run(args: argparse.Namespace) -> int:
    from plansys.cli.common import _looks_like_problem, read_text
    from plansys.errors import ConfigError
    from plansys.shell.repl import run_interactive, run_lines, run_script
    from plansys.shell.session import Session, Settings

    if not args.timeout > 0:
        raise ConfigError(f"--timeout must be a positive number of seconds, not {args.timeout}")
    if not args.wait_performers >= 0:
        raise ConfigError(f"--wait-performers must be >= 0 seconds, not {args.wait_performers}")
    if args.attach:
        return _attached(args)
    if args.mission:
        raise ConfigError("--mission names the mission to attach to; add --attach EP")
    if not args.files:
        raise ConfigError("give one or more domain files (and optionally a problem), or --attach EP")
    files = list(args.files)
    problem = None
    if len(files) >= 2 and _looks_like_problem(read_text(files[-1])):
        problem = files.pop()
    settings = Settings(
        dry_run=args.dry_run,
        planner=args.planner,
        timeout=args.timeout,
        realtime=args.realtime,
        monitor=args.monitor,
        wait_performers=args.wait_performers,
    )
    if args.planner != "auto":
        from plansys.planner.portfolio import Planner

        Planner._check_name(args.planner)
    from plansys.cli.common import strict_reading

    with strict_reading(getattr(args, "strict", False)):  # the session reads the files through cli.common
        session = Session(files, problem, settings=settings)
    try:
        if getattr(args, "web", None) is not None:
            from plansys.web.launch import start_web

            session.web = start_web(args.web)
        if args.connect:
            _connect(session, args.connect, args.fleet, args.insecure)
        elif args.fleet or args.insecure:  # the identity of 'serve EP'
            from plansys.remote.session import SessionSettings

            session.remote_settings = SessionSettings(fleet=args.fleet, insecure=args.insecure)
        if args.command:
            return run_lines(session, args.command, "-c", fail_fast=args.fail_fast)
        if sys.stdin.isatty() and sys.stdout.isatty():
            return run_interactive(session)
        return run_script(session, sys.stdin, "<stdin>", fail_fast=args.fail_fast)
    finally:
        session.close()


def _attached(args: argparse.Namespace) -> int:
    """``plansys shell --attach EP``: a session over the mission's copy."""
    from plansys.cli.performer_cmd import warn_if_exposed
    from plansys.errors import ConfigError
    from plansys.remote.session import SessionSettings
    from plansys.service.client import MissionClient
    from plansys.shell.repl import run_interactive, run_lines, run_script
    from plansys.shell.session import Session, Settings

    if args.files:
        raise ConfigError("--attach reads the domain and problem from the mission; give no files")
    if args.connect:
        raise ConfigError("--attach and --connect: an attached shell runs nothing itself; give --attach only")
    settings = SessionSettings(connect=[args.attach], fleet=args.fleet, insecure=args.insecure)
    warn_if_exposed(settings)
    from plansys.monitor.viewer import NICE

    try:  # a reader yields the CPU to the mission when the cores are busy (docs/service.md)
        os.nice(NICE)
    except OSError:
        pass
    # it does not follow the stream: the mission samples only when it asks, before each command
    client = MissionClient.attach(args.attach, settings=settings, mission=args.mission, follow=False)
    session = Session([], settings=Settings(planner=args.planner, timeout=args.timeout), attached=client)
    try:
        if args.command:
            return run_lines(session, args.command, "-c", fail_fast=args.fail_fast)
        if sys.stdin.isatty() and sys.stdout.isatty():
            return run_interactive(session)
        return run_script(session, sys.stdin, "<stdin>", fail_fast=args.fail_fast)
    finally:
        session.close()


def _connect(session, endpoint: str, fleet: str | None = None, insecure: bool = False) -> None:
    from plansys.cli.performer_cmd import warn_if_exposed
    from plansys.shell.remote_actors import connect

    connect(session, endpoint, fleet, insecure)
    warn_if_exposed(session.remote_settings)
