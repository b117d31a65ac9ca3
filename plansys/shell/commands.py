"""The shell's command table and dispatcher (the small commands live here too).

Why a table: ``help``, the completer and the dispatcher read the same entries, so a
command's usage text, its sub-words and its behaviour cannot drift apart. A handler
gets the session and the split line, prints its answer, and raises
:class:`~plansys.shell.lineparse.ShellError` (with the column) when the line is wrong;
every knowledge-base change goes through the ProblemExpert's all-or-nothing calls, so a
refused line leaves the knowledge base exactly as it was. ``get`` / ``set`` / ``remove``
are in :mod:`~plansys.shell.cmd_knowledge`, ``run`` in :mod:`~plansys.shell.cmd_run`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from plansys.errors import PlansysError
from plansys.shell.cmd_knowledge import GET_USAGE, REMOVE_USAGE, SET_USAGE, cmd_get, cmd_remove, cmd_set
from plansys.shell.cmd_run import RUN_USAGE, cmd_run
from plansys.shell.lineparse import Line, ShellError, split_line
from plansys.shell.serving import SERVE_USAGE, cmd_serve
from plansys.shell.words import SUBWORDS, choose_word, need_word, no_more_words

__all__ = ["COMMANDS", "Command", "execute_line", "SUBWORDS", "format_error"]


@dataclass(frozen=True)
class Command:
    name: str
    usage: str  # one line per form
    summary: str
    handler: Callable[[Any, Line], None]


# sub-words after the command (and after 'get model' / 'get problem'), for help and completion


def cmd_check(s: Any, line: Line) -> None:
    from plansys.shell.actors import actors_table

    choose_word(line, 1, SUBWORDS["check"], "check actors")
    no_more_words(line, 2, "check actors")
    s.print(actors_table(s))


def cmd_source(s: Any, line: Line) -> None:
    usage = "source FILE [0|1]   (1 echoes each line)"
    need_word(line, 1, "a file of commands", usage)
    echo = False
    if len(line.words) > 2:
        echo = choose_word(line, 2, ("0", "1"), usage) == "1"
    no_more_words(line, 3, usage)
    from plansys.cli.common import read_text

    raw = line.words[1].raw
    try:
        text = read_text(raw)
    except PlansysError as err:
        raise ShellError(err.message, line.words[1].column) from None
    depth = getattr(s, "_source_depth", 0)
    if depth >= 16:
        raise ShellError(
            "source files nested more than 16 deep (does a file source itself?)", line.words[1].column
        )
    s._source_depth = depth + 1
    failed = 0
    try:
        for i, cmd in enumerate(text.splitlines(), start=1):
            if s.quit:
                break
            if echo and cmd.strip():
                s.print(f"> {cmd}")
            if not execute_line(s, cmd, where=(raw, i)):
                failed += 1
    finally:
        s._source_depth = depth
    if failed:
        raise ShellError(f"{failed} command(s) of {raw} failed (see above)")


def cmd_help(s: Any, line: Line) -> None:
    which = line.word(1)
    if which in ("?",):
        which = "help"
    if which:
        cmd = COMMANDS.get(which) or COMMANDS.get(ALIASES.get(which, ""))
        if cmd is None:
            from plansys.shell.kbtext import suggest

            raise ShellError(
                f"no command '{which}'{suggest(which, COMMANDS)}; 'help' lists them", line.words[1].column
            )
        s.print(f"{cmd.name}: {cmd.summary}")
        for u in cmd.usage.splitlines():
            s.print(f"\t{u}")
        return
    s.print("Commands (help COMMAND for its forms):")
    for c in COMMANDS.values():
        s.print(f"\t{c.name:<8} {c.summary}")


def cmd_mission(s: Any, line: Line) -> None:
    """``cancel`` / ``replan`` outside an attached shell: there is no mission to tell."""
    raise ShellError(
        f"'{line.words[0].text}' tells a running mission what to do: attach to one first "
        "(plansys shell --attach EP, EP its --serve endpoint)",
        1,
    )


def cmd_quit(s: Any, line: Line) -> None:
    s.quit = True


def cmd_undo(s: Any, line: Line) -> None:
    no_more_words(line, 1, "undo")
    label = s.undo()
    if label is None:
        raise ShellError("nothing to undo")
    s.print(f"undone: {label}")


def cmd_save(s: Any, line: Line) -> None:
    usage = "save problem FILE | save plan FILE"
    what = choose_word(line, 1, SUBWORDS["save"], usage)
    need_word(line, 2, "a file name", usage)
    no_more_words(line, 3, usage)
    raw = line.words[2].raw  # the user's spelling: file names are case-sensitive
    if what == "problem":
        text = s.problem_pddl()
    else:
        if s.last_plan is None:
            raise ShellError("no plan to save yet: 'get plan' first", line.words[1].column)
        text = s.last_plan.to_text() + "\n"
    try:
        with open(raw, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise ShellError(f"cannot write {raw}: {exc.strerror}", line.words[2].column) from None
    s.print(f"saved {what} to {raw}")


def cmd_monitor(s: Any, line: Line) -> None:
    usage = "monitor [on|off]"
    if len(line.words) > 1:
        v = choose_word(line, 1, ("on", "off"), usage) == "on"
        no_more_words(line, 2, usage)
        s.settings.monitor = v
        s.print(
            f"monitor: {'on' if v else 'off'} (every 'run' {'opens' if v else 'no longer opens'} the live monitor)"
        )
        return
    if not s.interactive:
        raise ShellError(
            "the monitor is a full-screen view: it needs a terminal ('monitor on' makes 'run' open it)"
        )
    from plansys.monitor.launch import show_monitor

    show_monitor(s.pe, s.last_executor, plan=s.last_plan)


WEB_USAGE = "web\nweb on [[HOST:]PORT]\nweb off"
WEB_DEFAULT = "127.0.0.1:8765"


def cmd_web(s: Any, line: Line) -> None:
    """``web on [[HOST:]PORT]``: serve the web view (its own process); every ``run`` feeds
    it until ``web off`` or the end of the session. ``web``: where it is."""
    if len(line.words) == 1:
        web = s.web
        s.print(f"web view at {web.url}" if web is not None else "web view: off ('web on [PORT]' starts it)")
        return
    on = choose_word(line, 1, ("on", "off"), WEB_USAGE) == "on"
    no_more_words(line, 3 if on else 2, WEB_USAGE)
    if not on:
        if s.web is not None:
            s.web.stop()
            s.web = None
        s.print("web view: off")
        return
    bind = line.words[2].raw if len(line.words) > 2 else WEB_DEFAULT
    from plansys.errors import PlansysError
    from plansys.web.launch import start_web

    if s.web is not None:
        s.web.stop()
        s.web = None
    try:
        s.web = start_web(bind, announce=lambda url: None)
    except PlansysError as err:
        col = line.words[2].column if len(line.words) > 2 else None
        raise ShellError(err.message, col) from None
    s.print(f"web view at {s.web.url} (every 'run' shows there)")


COMMANDS: dict[str, Command] = {
    c.name: c
    for c in (
        Command("get", GET_USAGE, "show the model, the problem, the domain or a plan", cmd_get),
        Command("set", SET_USAGE, "add instances, facts, fluent values, the goal; shell options", cmd_set),
        Command(
            "remove",
            REMOVE_USAGE,
            "remove instances (and all that mention them), facts, values, the goal",
            cmd_remove,
        ),
        Command(
            "run", RUN_USAGE, "plan and execute, or execute one action / the first N / a plan file", cmd_run
        ),
        Command(
            "check", "check actors", "list every performer known for each action, with its state", cmd_check
        ),
        Command("source", "source FILE [0|1]", "run the commands of FILE (1: echo each line)", cmd_source),
        Command("undo", "undo", "undo the last knowledge-base change (also a whole run)", cmd_undo),
        Command(
            "save",
            "save problem FILE\nsave plan FILE",
            "write the problem (PDDL) or the last plan to FILE",
            cmd_save,
        ),
        Command(
            "monitor", "monitor\nmonitor on|off", "open the live monitor; on: every run opens it", cmd_monitor
        ),
        Command("web", WEB_USAGE, "serve the live web view of every run (docs/view.md)", cmd_web),
        Command(
            "cancel",
            "cancel [REASON]",
            "attached: cancel the mission's execution (its running actions)",
            cmd_mission,
        ),
        Command(
            "replan",
            "replan [REASON]",
            "attached: the mission plans again from its knowledge base now",
            cmd_mission,
        ),
        Command("serve", SERVE_USAGE, "serve this session where other shells and monitors attach", cmd_serve),
        Command("help", "help [COMMAND]", "list the commands, or the forms of one", cmd_help),
        Command("quit", "quit", "leave the shell (also Ctrl-D)", cmd_quit),
    )
}
ALIASES = {"?": "help", "exit": "quit"}


def format_error(
    err: ShellError | PlansysError, line: str, where: tuple[str, int] | None, caret: bool
) -> str:
    """``FILE:LINE:COL: error: message`` (scripts) or ``error (column C): message`` with a caret."""
    column = getattr(err, "column", None)
    if column is None and err.location is not None and err.location.line == 1 and err.location.file is None:
        column = err.location.column
    msg = err.message
    if where is not None:
        return f"{where[0]}:{where[1]}:{column or 1}: error: {msg}"
    if caret and column:
        return f"  {line}\n  {' ' * (column - 1)}^\nerror (column {column}): {msg}"
    return f"error{f' (column {column})' if column else ''}: {msg}"


def execute_line(s: Any, raw: str, where: tuple[str, int] | None = None) -> bool:
    """Run one line; errors are printed to ``s.err``. Returns False when the line failed.
    Ctrl-C (KeyboardInterrupt) inside a command cancels that command only."""
    line = split_line(raw)
    if not line.words:
        if line.tail:
            _report(
                s, ShellError("a command starts with a word (help lists them)", line.tail_column), raw, where
            )
            return False
        return True
    name = line.words[0].text
    cmd = COMMANDS.get(name) or COMMANDS.get(ALIASES.get(name, ""))
    if cmd is None:
        from plansys.shell.kbtext import suggest

        _report(
            s,
            ShellError(
                f"command not found: '{line.words[0].raw}'{suggest(name, COMMANDS)}; 'help' lists the commands",
                1,
            ),
            raw,
            where,
        )
        return False
    t0 = time.perf_counter()
    handler = cmd.handler
    attached = getattr(s, "attached", None)
    if attached is not None:  # a terminal on a running mission (plansys.shell.attached)
        from plansys.shell.attached import handler_for

        handler = handler_for(cmd.name, line, handler)
    # the copy is up to date (an attached shell does not follow the stream: it asks the
    # mission for a sample first) and does not change under a command; a served session's
    # commands wait for ours
    if attached is not None:
        attached.refresh()
    lock = (
        attached.view() if attached is not None else getattr(getattr(s, "service_host", None), "lock", None)
    )
    try:
        if lock is not None:
            with lock:
                handler(s, line)
        else:
            handler(s, line)
    except KeyboardInterrupt:
        s.print(f"{name}: interrupted")
        return False
    except PlansysError as err:
        _report(s, err, raw, where)
        return False
    finally:
        s.last_latency = time.perf_counter() - t0
        s.flush()
    return True


def _report(s: Any, err: PlansysError, raw: str, where: tuple[str, int] | None) -> None:
    if not isinstance(err, ShellError):
        err = ShellError(str(err))
    s.err.write(format_error(err, raw.rstrip(), where, caret=s.interactive) + "\n")
    s.err.flush()
