"""``plansys plan [--planner NAME] [--timeout T] [--anytime] [--quality-budget S] [--json] [--explain] DOMAIN... PROBLEM``.

Prints the plan one action per line (``0.000: (move r2d2 bedroom living)  [5.000]``) and
a status line on stderr (who found it, time, actions, makespan, peak concurrency), or with
``--json`` one object (``PlanResult.to_json_dict``). ``--anytime`` prints each better
validated plan as it comes (text: a ``; plan N, makespan M`` header before each), the best
one last. ``--explain`` prints, on stderr, which technique produced the answer (Kairos on the
whole task, or the decomposition) and how large the task was before and after each pass. Exit codes: 0 solved, 1 no plan (unsolvable / timeout / memout / unsupported /
error), 2 bad input.

``--timeout T`` bounds the whole command from the process's start (interpreter start,
imports and reading the files included): the planner gets what is left minus 0.25 s, and a
watchdog prints a ``timeout`` result and exits (killing the UP workers' process groups) at
T + 0.1 s if the planner has not returned by then. A native call that holds the GIL keeps
that thread from running; a hard stop that needs no GIL ends the command at T + 0.4 s
(:func:`_arm_hard_stop`), with the same result, exit code and no process left.
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
import time

WATCHDOG_GRACE_S = 0.1
# the backstop when the watchdog thread cannot get the GIL (a native call holding it: Kairos's
# parser, a wait inside Kairos, pickle): faulthandler's C thread ends the process then
HARD_STOP_S = 0.4
# taken by the watchdog before it reports, and by the command when the planner answered:
# whoever comes first prints, so a late answer and a timeout never mix on stdout
_ANSWER_LOCK = threading.Lock()
_HARD_STOP = [False]  # armed in this process (only when it is the plansys plan command)
EXIT_MARGIN_S = 0.25  # the planner's deadline comes this much before T: printing and exit


def _own_command() -> bool:
    """True when this process is ``plansys plan ...`` itself (not a caller of ``main([...])``)."""
    return len(sys.argv) > 1 and sys.argv[1] == "plan"


def _process_age_s() -> float:
    """Seconds since this process started (Linux ``/proc``; 0 elsewhere): the interpreter's
    start and imports count against ``--timeout`` too."""

    try:
        with open("/proc/self/stat") as f:
            start_ticks = int(f.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as f:
            uptime = float(f.read().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return 0.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="+", metavar="FILE", help="one or more domain files, then the problem file"
    )
    from plansys.cli.common import add_strict_argument

    add_strict_argument(parser)
    parser.add_argument(
        "--planner",
        default="auto",
        help="'auto' (default portfolio: Kairos first), 'kairos', 'native' (in-process search) or an "
        "installed UP engine (tamer, aries, fast-downward, pyperplan, ...)",
    )
    parser.add_argument(
        "--timeout", type=float, default=10.0, metavar="SECONDS", help="wall-clock limit (default 10)"
    )
    parser.add_argument(
        "--anytime", action="store_true", help="keep improving the plan; print each better one"
    )
    parser.add_argument(
        "--quality-budget",
        type=float,
        default=None,
        metavar="SECONDS",
        help="how long --anytime looks for better plans (default: the timeout; a first plan "
        "found later is still waited for, up to the timeout)",
    )
    parser.add_argument(
        "--memory",
        type=int,
        default=None,
        metavar="MB",
        help="memory limit of each planner search and worker (default 2048; a slow search's LAMA partner "
        "gets half, and only while the first search holds at most 64 MB or 20%% of the process; "
        "with --planner kairos only within 20%%, then its limit too)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the text plan")
    parser.add_argument(
        "--explain",
        action="store_true",
        help="say which technique produced the plan and how large the task was before and after "
        "each of its passes (stderr; with --json, an 'explain' list)",
    )
    parser.add_argument(
        "--validate",
        choices=("native", "up"),
        default="native",
        help="also check plans with UP's validator ('up')",
    )


def _watchdog(limit: float, t0: float, done: threading.Event, as_json: bool) -> None:
    """At ``limit`` + grace: report a timeout and leave at once (the planner did not return)."""
    if done.wait(max(0.0, t0 + limit + WATCHDOG_GRACE_S - time.monotonic())):
        return
    _ANSWER_LOCK.acquire()  # never released: this thread ends the process
    if done.is_set():  # the planner answered meanwhile: its result is being printed
        _ANSWER_LOCK.release()
        return

    from plansys.planner import portfolio

    msg = (
        f"no answer within the {limit:g} s limit (reading, grounding and planning included); "
        f"stopped in {_main_thread_place()}"
    )
    if as_json:
        import json

        sys.stdout.write(json.dumps({"status": "timeout", "planner": "auto", "message": msg}) + "\n")
    sys.stderr.write(f"plansys: timeout: {msg}\n")
    sys.stdout.flush()
    sys.stderr.flush()
    for p in list(portfolio._LIVE):  # UP workers live in their own process groups
        p.kill_workers()
    os._exit(1)


def _arm_hard_stop(limit: float, t0: float, as_json: bool) -> None:
    """End the command at ``limit`` + ``HARD_STOP_S`` even if no Python thread can run.

    Why: the watchdog thread needs the GIL, and a native call that holds it (measured:
    ``kairos.parse_problem`` 0.56 s on 6 MB; a ``wait_first`` that returned 0.3 s past its
    timeout) keeps it from acting. ``faulthandler``'s timer runs in a C thread without the
    GIL and calls ``_exit(1)`` (the timeout exit code); its traceback dump goes into a pipe,
    never to the user. A helper process forked now (one thread, nothing to deadlock on)
    waits on that pipe: on EOF (the command ended) it leaves silently; on the dump it prints
    the timeout result as the watchdog would and kills the UP workers' process groups."""
    import faulthandler
    import json
    import select
    import signal

    parent = os.getpid()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the helper process
        try:
            os.close(w)
            kids: set[int] = set()
            while True:  # near the stop, note the command's children (it dies first)
                wait = t0 + limit + HARD_STOP_S - 0.15 - time.monotonic()
                if wait <= 0:
                    kids.update(_children_of(parent))
                if select.select([r], [], [], max(wait, 0.02))[0]:
                    break
            if os.read(r, 64):
                kids.update(_children_of(parent))
                msg = (
                    f"no answer within the {limit:g} s limit (reading, grounding and planning "
                    "included); native code held the interpreter, stopped by the hard stop"
                )
                for child in kids:
                    try:
                        os.killpg(child, signal.SIGKILL) if os.getpgid(child) == child else os.kill(
                            child, signal.SIGKILL
                        )
                    except OSError:
                        pass
                if as_json:
                    os.write(
                        1,
                        (
                            json.dumps({"status": "timeout", "planner": "auto", "message": msg}) + "\n"
                        ).encode(),
                    )
                os.write(2, f"plansys: timeout: {msg}\n".encode())
        finally:
            os._exit(0)
    os.close(r)
    _HARD_STOP[0] = True
    faulthandler.dump_traceback_later(
        max(0.001, t0 + limit + HARD_STOP_S - time.monotonic()), exit=True, file=w
    )


def _children_of(parent: int) -> list[int]:
    """Pids whose parent is ``parent`` (from /proc; the helper itself excluded)."""

    out = []
    for name in os.listdir("/proc"):
        if not name.isdigit() or int(name) == os.getpid():
            continue
        try:
            with open(f"/proc/{name}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        if ppid == parent:
            out.append(int(name))
    return out


def _main_thread_place() -> str:
    """Where the main thread is (its innermost plansys or kairos function): the phase a
    timeout stopped, e.g. ``plansys.pddl.reader.parse_problem``."""
    frame = sys._current_frames().get(threading.main_thread().ident)
    first = cli = None
    while frame is not None:
        mod = frame.f_globals.get("__name__", "")
        place = f"{mod}.{frame.f_code.co_name}"
        if mod.startswith(("plansys.", "kairos")) and not mod.startswith("plansys.cli"):
            return place
        if cli is None and mod.startswith("plansys.cli"):
            cli = place
        first = first or place
        frame = frame.f_back
    return cli or first or "the interpreter's start"


def run(args: argparse.Namespace) -> int:
    from plansys.errors import ConfigError

    own = _own_command()
    t0 = time.monotonic() - (_process_age_s() if own else 0.0)
    if own:  # this process is ours: no pydantic plugin scan of every installed distribution
        import os

        os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    if args.timeout is None or not args.timeout > 0:
        raise ConfigError(f"--timeout must be a positive number of seconds, not {args.timeout}")
    if args.memory is not None:
        from plansys.planner.portfolio import MAX_MEMORY_MB

        if not 0 < args.memory <= MAX_MEMORY_MB:
            raise ConfigError(
                f"--memory must be a whole number of MB from 1 to {MAX_MEMORY_MB}, not {args.memory}"
            )
    if args.quality_budget is not None and not args.quality_budget > 0:
        raise ConfigError(f"--quality-budget must be a positive number of seconds, not {args.quality_budget}")
    # the whole command ends by the timeout; --quality-budget bounds only the search for better
    # plans (the first plan may take until the timeout)
    finished = threading.Event()
    limit = args.timeout
    if own and hasattr(os, "fork"):  # our process: a hard stop may end it
        _arm_hard_stop(limit, t0, args.json)
    threading.Thread(target=_watchdog, args=(limit, t0, finished, args.json), daemon=True).start()
    try:
        code = _plan(args, t0, finished)
    finally:
        finished.set()
    if own:  # skip the interpreter's teardown of a large model (100s of ms at 20,000 objects)
        import os

        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def _plan(args: argparse.Namespace, t0: float, answered: threading.Event | None = None) -> int:
    from plansys.cli.common import load_domain_and_problem, print_json, read_text
    from plansys.planner.plan import format_time
    from plansys.planner.portfolio import Planner

    domain, problem = load_domain_and_problem(
        list(args.files), need_problem=True, strict=getattr(args, "strict", False)
    )
    texts = None
    if len(args.files) == 2:  # one domain file: Kairos reads the files as they are
        texts = (read_text(args.files[0]), read_text(args.files[1]))
    remaining = max(0.001, args.timeout - EXIT_MARGIN_S - (time.monotonic() - t0))
    budget = None
    if args.anytime:
        limit = min(args.quality_budget or args.timeout, args.timeout)
        budget = max(0.001, limit - EXIT_MARGIN_S - (time.monotonic() - t0))
    count = 0

    def show(res) -> None:
        nonlocal count
        count += 1
        if not args.json:
            span = format_time(res.makespan or 0.0)
            print(f"; plan {count}, makespan {span}, {res.plan_time_s:.3f} s", flush=True)
            print(res.plan.to_text(), flush=True)

    with Planner(
        planner=args.planner, timeout=remaining, validate=args.validate, memory_limit_mb=args.memory
    ) as planner:
        result = planner.solve(
            domain,
            problem,
            anytime=args.anytime,
            quality_budget=budget,
            on_plan=show if args.anytime else None,
            pddl_texts=texts,
        )
        if answered is not None:  # the answer is in: no timeout report from now on
            with _ANSWER_LOCK:
                answered.set()
            if _HARD_STOP[0]:
                import faulthandler

                faulthandler.cancel_dump_traceback_later()
    import resource

    # the command's own peak RSS (Kairos plans in this process; UP workers are not counted)
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    result.peak_memory_mb = max(result.peak_memory_mb or 0.0, rss_mb)
    explain = getattr(args, "explain", False)
    # an engine that says nothing of its own (the in-process search, a UP engine) planned the
    # whole task as read: that, with its size, in the text and the JSON alike
    explained = list(result.explain) or [
        f"{result.engine}: the whole task ({len(problem.objects)} objects, {len(problem.init_facts)} "
        f"facts, {len(problem.init_fluents)} fluents)"
    ]
    if args.json:
        doc = result.to_json_dict()
        if explain:
            doc["explain"] = explained
        print_json(doc)
    elif result.plan is not None and not args.anytime:
        text = result.plan.to_text()
        if text:
            print(text)
    if explain and not args.json:
        for line in explained:
            print(f"; {line}", file=sys.stderr)
    print(result.summary(), file=sys.stderr)
    return 0 if result.solved else 1
