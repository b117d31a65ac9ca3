"""``plansys view LOG.jsonl``: replay a mission's log in the web view.

The log is what ``plansys run --log FILE.jsonl`` wrote (events, knowledge changes, plan
graphs, the embedded world's frames: :mod:`plansys.web.record`). Every page that opens the
printed address gets its own replay: a time slider, play / pause (space), speed, loop.
Serves until Ctrl-C. ``--web [HOST:]PORT`` (default 127.0.0.1:8765): a non-loopback address
needs the access token printed at start.

``--attach EP`` shows a mission served elsewhere (``plansys run ... --serve EP``, the shell's
``serve EP``; docs/service.md) live instead: its actions, performers, knowledge, events, plan graphs and,
for a mission with an embedded world, its 2-D view, from the service's change stream
(:mod:`plansys.service.views`; the robot's trail starts when the page attaches).
``--mission ID``, ``--fleet DIR/ID``, ``--insecure``, ``--namespace`` as for ``plansys
monitor --attach``.
"""

from __future__ import annotations

import argparse
import sys

DEFAULT_BIND = "127.0.0.1:8765"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "log", metavar="LOG.jsonl", nargs="?", help="a mission log (plansys run ... --log FILE.jsonl)"
    )
    parser.add_argument("--attach", metavar="EP", help="show the mission served at EP live (--serve EP)")
    parser.add_argument(
        "--mission", metavar="ID", help="with --attach: which mission, when several are served"
    )
    parser.add_argument("--fleet", metavar="DIR/ID", help="with --attach: this fleet member's folder")
    parser.add_argument(
        "--insecure", action="store_true", help="with --attach and no --fleet: allow a non-loopback endpoint"
    )
    parser.add_argument(
        "--namespace", default=None, metavar="NS", help="key-expression prefix (default plansys)"
    )
    parser.add_argument(
        "--web",
        metavar="[HOST:]PORT",
        default=DEFAULT_BIND,
        help=f"where to serve the page (default {DEFAULT_BIND})",
    )
    parser.add_argument(
        "--speed", type=float, default=1.0, metavar="X", help="replay speed at start (default 1)"
    )
    parser.add_argument("--paused", action="store_true", help="start paused at the beginning")


def run(args: argparse.Namespace) -> int:
    from plansys.errors import ConfigError
    from plansys.web.launch import parse_bind, require_web
    from plansys.web.record import read_log
    from plansys.web.sources import ReplaySource

    host, port = parse_bind(args.web)
    if not 0 < args.speed <= 1000:
        raise ConfigError(f"--speed must be in (0, 1000], not {args.speed:g}")
    if (args.log is None) == (args.attach is None):
        raise ConfigError("plansys view needs a mission log (LOG.jsonl) or --attach EP, one of them")
    client = None
    if args.attach is not None:
        client, source, what = _attached(args)
    else:
        timeline = read_log(args.log)
        n = sum(1 for _, kind, _ in timeline.items if kind == "event")
        what = f"replay of {args.log} ({n} events, {timeline.end:.1f} s)"
    try:
        require_web()
        if client is None:
            source = ReplaySource(timeline, speed=args.speed, paused=args.paused)
        return _serve(args, source, host, port, what)
    finally:
        if client is not None:
            client.close()


def _attached(args: argparse.Namespace):
    """The attached mission's client and a live source fed from its change stream."""
    from plansys.cli.performer_cmd import warn_if_exposed
    from plansys.monitor.attach import feed_inbox
    from plansys.remote.session import SessionSettings
    from plansys.service.client import MissionClient
    from plansys.web.record import mission_info
    from plansys.web.sources import LiveSource, attach_views

    settings = SessionSettings(
        connect=[args.attach], fleet=args.fleet, insecure=args.insecure, namespace=args.namespace
    )
    warn_if_exposed(settings)
    client = MissionClient.attach(args.attach, settings=settings, mission=args.mission, views=True)
    source = LiveSource()
    source.put(("mission", mission_info(client.pe)))  # an action's conditions, from its domain
    with client.view():
        feed_inbox(client, source)  # the monitor's frames (hello, batches, end), as plansys monitor --attach
        attach_views(client, source)  # the plan graphs and the world
    return client, source, f"mission served at {args.attach}"


def _serve(args: argparse.Namespace, source, host: str, port: int, what: str) -> int:
    import secrets
    import threading

    from plansys.errors import ConfigError
    from plansys.web.serve import bind, serve
    from plansys.web.server import is_loopback

    token = None if is_loopback(host) else secrets.token_urlsafe(18)
    try:
        listener = bind(host, port)
    except OSError as exc:
        raise ConfigError(f"--web {args.web}: cannot listen: {exc.strerror}") from None
    shown = host if host not in ("0.0.0.0", "[::]") else __import__("socket").gethostname()
    url = f"http://{shown}:{listener.getsockname()[1]}/" + (f"?token={token}" if token else "")
    print(f"plansys: {what} at {url}  (Ctrl-C stops)", file=sys.stderr, flush=True)
    try:
        serve(source, listener, host, token, threading.Event())
    except KeyboardInterrupt:
        pass
    return 0
