"""The shell's commands: PlanSys2's terminal words, one handler each.

Why a table: ``help``, the completer and the dispatcher read the same entries, so a
command's usage text, its sub-words and its behaviour cannot drift apart. A handler
gets the session and the split line, prints its answer, and raises
:class:`~plansys.shell.lineparse.ShellError` (with the column) when the line is wrong;
every knowledge-base change goes through the ProblemExpert's all-or-nothing calls, so a
refused line leaves the knowledge base exactly as it was.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from plansys.errors import PlansysError
from plansys.shell.lineparse import Line, ShellError, split_line

__all__ = ["COMMANDS", "Command", "execute_line", "SUBWORDS"]

_NAME = re.compile(r"[a-z][a-z0-9_\-]*\Z")  # the knowledge base's rule for object names


@dataclass(frozen=True)
class Command:
    name: str
    usage: str  # one line per form
    summary: str
    handler: Callable[[Any, Line], None]


# sub-words after the command (and after 'get model' / 'get problem'), for help and completion
SUBWORDS: dict[str, tuple[str, ...]] = {
    "get": ("model", "problem", "domain", "plan"),
    "get model": (
        "types",
        "predicates",
        "functions",
        "actions",
        "deriveds",
        "predicate",
        "function",
        "action",
        "derived",
    ),
    "get problem": ("instances", "predicates", "functions", "goal"),
    "set": (
        "instance",
        "predicate",
        "function",
        "goal",
        "dry-run",
        "planner",
        "timeout",
        "realtime",
        "monitor",
    ),
    "remove": ("instance", "predicate", "function", "goal"),
    "run": ("action", "num_actions", "plan-file"),
    "check": ("actors",),
    "save": ("problem", "plan"),
}


def _usage(usage: str) -> str:
    """A one-line pointer to the usage: the form itself, or 'help CMD' when there are several."""
    if "\n" not in usage:
        return f"usage: {usage}"
    return f"'help {usage.split()[0]}' shows its forms"


def _need(line: Line, i: int, what: str, usage: str) -> str:
    w = line.word(i)
    if not w:
        raise ShellError(f"expected {what}; {_usage(usage)}", line.column_after(i - 1))
    return w


def _no_more(line: Line, n_words: int, usage: str, tail_ok: bool = False) -> None:
    if len(line.words) > n_words:
        w = line.words[n_words]
        raise ShellError(f"unexpected '{w.raw}'; {_usage(usage)}", w.column)
    if line.tail and not tail_ok:
        raise ShellError(f"unexpected '{line.tail}'; {_usage(usage)}", line.tail_column)


def _choose(line: Line, i: int, choices: tuple[str, ...], usage: str) -> str:
    w = _need(line, i, " | ".join(choices), usage)
    if w not in choices:
        from plansys.shell.kbtext import suggest

        raise ShellError(
            f"'{line.words[i].raw}' is not one of {' | '.join(choices)}{suggest(w, choices)}; {_usage(usage)}",
            line.words[i].column,
        )
    return w


# ----------------------------------------------------------------------------- get
GET_USAGE = (
    "get model types|predicates|functions|actions|deriveds\n"
    "get model predicate|function|action|derived NAME\n"
    "get problem instances|predicates|functions|goal\n"
    "get domain | get problem | get plan [--json]"
)


def cmd_get(s: Any, line: Line) -> None:
    from plansys.shell import views

    what = _choose(line, 1, SUBWORDS["get"], GET_USAGE)
    if what == "model":
        sub = _choose(line, 2, SUBWORDS["get model"], GET_USAGE)
        de = s.de
        plural = {
            "types": views.types_text,
            "predicates": views.predicates_text,
            "functions": views.functions_text,
            "actions": views.actions_text,
            "deriveds": views.deriveds_text,
        }
        if sub in plural:
            _no_more(line, 3, GET_USAGE)
            s.print(plural[sub](de))
            return
        name = _need(line, 3, f"the {sub}'s name", f"get model {sub} NAME")
        _no_more(line, 4, f"get model {sub} NAME")
        d = de.domain
        table = {
            "predicate": {k: v for k, v in d.predicates.items() if k not in d.derived},
            "function": d.functions,
            "action": {**d.actions, **d.durative_actions},
            "derived": d.derived,
        }[sub]
        decl = table.get(name)
        if decl is None:
            from plansys.shell.kbtext import suggest

            raise ShellError(
                f"unknown {sub} '{name}'{suggest(name, table)} (domain {de.name})", line.words[3].column
            )
        text = {
            "predicate": views.predicate_text,
            "function": views.function_text,
            "action": views.action_text,
            "derived": views.derived_text,
        }[sub](decl)
        s.print(text)
    elif what == "problem":
        if len(line.words) == 2 and not line.tail:
            s.print(s.pe.to_pddl().rstrip())
            return
        sub = _choose(line, 2, SUBWORDS["get problem"], GET_USAGE)
        _no_more(line, 3, GET_USAGE)
        fn = {
            "instances": views.instances_text,
            "predicates": views.facts_text,
            "functions": views.fluents_text,
            "goal": views.goal_text,
        }[sub]
        s.print(fn(s.pe))
    elif what == "domain":
        from plansys.pddl import write_domain

        _no_more(line, 2, "get domain")
        s.print(write_domain(s.de.domain).rstrip())
    else:  # plan
        as_json = line.word(2) == "--json"
        _no_more(line, 3 if as_json else 2, "get plan [--json]")
        res = s.solve()
        if as_json:
            import json

            s.print(json.dumps(res.to_json_dict(), indent=2))
            if not res.solved:
                raise ShellError(
                    f"Plan not found ({res.status} by {res.planner}): {res.message}".rstrip(": ")
                )
            return
        if not res.solved:
            raise ShellError(f"Plan not found ({res.status} by {res.planner}): {res.message}".rstrip(": "))
        s.print(f"plan: ({len(res.plan.items)} actions, {res.planner}, {res.plan_time_s * 1000:.1f} ms)")
        if res.plan.items:
            s.print(res.plan.to_text())


# ----------------------------------------------------------------------------- set
SET_USAGE = (
    "set instance NAME TYPE\n"
    "set predicate (PREDICATE ARGS...)\n"
    "set function (= (FUNCTION ARGS...) VALUE)\n"
    "set goal (and ...)\n"
    "set dry-run|realtime|monitor on|off, set planner NAME, set timeout SECONDS"
)


def _changed(s: Any, label: str, fn: Callable[[], Any], inverse: Callable[[], Any] | None = None) -> Any:
    s.remember(label, inverse)
    try:
        out = fn()
    except BaseException:
        s.forget_last()
        raise
    if out is False:
        s.forget_last()  # nothing changed: nothing to undo
    return out


def _kb_error(err: PlansysError, column: int | None) -> ShellError:
    return ShellError(err.message, column)


def cmd_set(s: Any, line: Line) -> None:
    from plansys.shell import kbtext

    what = _choose(line, 1, SUBWORDS["set"], SET_USAGE)
    if what == "instance":
        usage = "set instance NAME TYPE"
        name = _need(line, 2, "the instance's name", usage)
        typ = _need(line, 3, "the instance's type", usage)
        _no_more(line, 4, usage)
        if not _NAME.match(name):
            raise ShellError(
                f"{line.words[2].raw!r} is not a PDDL name: a letter, then letters, digits, '_' or '-'",
                line.words[2].column,
            )
        if not s.pe.has_type(typ):
            raise ShellError(
                f"unknown type '{line.words[3].raw}'{kbtext.suggest(typ, s.de.types())} (types: {', '.join(s.de.types()) or 'object'})",
                line.words[3].column,
            )
        old = s.pe.type_of(name)
        if old is not None and old != typ:
            kind = "domain constant" if s.pe.is_constant(name) else "instance"
            raise ShellError(
                f"{kind} '{name}' is already a {old}; it cannot also be a {typ} (remove it first)",
                line.words[2].column,
            )
        try:
            _changed(
                s,
                f"set instance {name} {typ}",
                lambda: s.pe.add_instance(name, typ),
                lambda: s.pe.remove_instance(name),
            )
        except PlansysError as err:
            raise _kb_error(err, line.words[2].column) from None
    elif what == "predicate":
        usage = "set predicate (PREDICATE ARGS...)"
        _bare_fact(line)
        _no_more(line, 2, usage, tail_ok=True)
        key = kbtext.read_fact(s.pe, line, usage)
        try:
            _changed(
                s,
                "set predicate (" + " ".join(key) + ")",
                lambda: s.pe.add_fact(key),
                lambda: s.pe.remove_fact(key),
            )
        except PlansysError as err:
            raise _kb_error(err, line.tail_column) from None
    elif what == "function":
        usage = "set function (= (FUNCTION ARGS...) VALUE)"
        _no_more(line, 2, usage, tail_ok=True)
        key, value = kbtext.read_fluent_value(s.pe, line, usage)
        try:
            old = s.pe.fluent_value(key)
            _changed(
                s,
                "set function (" + " ".join(key) + ")",
                lambda: s.pe.set_fluent(key, value),
                lambda: s.pe.set_fluent(key, old),
            )
        except PlansysError as err:
            raise _kb_error(err, line.tail_column) from None
    elif what == "goal":
        usage = "set goal (and (PREDICATE ARGS...) ...)"
        _no_more(line, 2, usage, tail_ok=True)
        goal = kbtext.read_goal(s.pe, line, usage)
        try:
            old_goal = s.pe.goal
            _changed(s, "set goal", lambda: s.pe.set_goal(goal), lambda: s.pe.set_goal(old_goal))
        except PlansysError as err:
            raise _kb_error(err, line.tail_column) from None
    else:
        _set_option(s, line, what)


def _bare_fact(line: Line) -> None:
    """PlanSys2 users sometimes forget the parentheses (its own example scripts do)."""
    if len(line.words) > 2 and not line.tail:
        w = line.words[2]
        bare = line.raw[w.column - 1 :].strip()
        raise ShellError(
            f"a fact is written in parentheses: {line.words[0].raw} {line.words[1].raw} ({bare})", w.column
        )


def _on_off(line: Line, usage: str) -> bool:
    return _choose(line, 2, ("on", "off"), usage) == "on"


def _set_option(s: Any, line: Line, what: str) -> None:
    st = s.settings
    if what in ("dry-run", "realtime", "monitor"):
        usage = f"set {what} on|off"
        v = _on_off(line, usage)
        _no_more(line, 3, usage)
        setattr(st, what.replace("-", "_"), v)
        s.print(f"{what}: {'on' if v else 'off'}")
    elif what == "planner":
        usage = "set planner auto|native|ENGINE"
        name = _need(line, 2, "a planner name", usage)
        _no_more(line, 3, usage)
        from plansys.planner.portfolio import Planner

        try:
            Planner._check_name(name)
        except PlansysError as err:
            raise ShellError(err.message, line.words[2].column) from None
        st.planner = name
        s.print(f"planner: {name}")
    elif what == "timeout":
        usage = "set timeout SECONDS"
        w = _need(line, 2, "a number of seconds", usage)
        _no_more(line, 3, usage)
        try:
            v = float(w)
        except ValueError:
            v = -1.0
        if not v > 0 or v == float("inf"):
            raise ShellError(
                f"the planner timeout must be a positive number of seconds, not '{w}'", line.words[2].column
            )
        st.timeout = v
        s.close_planner()
        s.print(f"timeout: {v:g} s")


# ----------------------------------------------------------------------------- remove
REMOVE_USAGE = "remove instance NAME\nremove predicate (PREDICATE ARGS...)\nremove function (FUNCTION ARGS...)\nremove goal"


def cmd_remove(s: Any, line: Line) -> None:
    from plansys.shell import kbtext

    what = _choose(line, 1, SUBWORDS["remove"], REMOVE_USAGE)
    if what == "instance":
        usage = "remove instance NAME"
        name = _need(line, 2, "the instance's name", usage)
        _no_more(line, 3, usage)
        if s.pe.is_constant(name):
            raise ShellError(f"'{name}' is a domain constant and cannot be removed", line.words[2].column)
        if not s.pe.has_instance(name):
            raise ShellError(
                f"unknown instance '{name}'{kbtext.suggest(name, s.pe.instances())}", line.words[2].column
            )
        _changed(s, f"remove instance {name}", lambda: s.pe.remove_instance(name))
    elif what == "predicate":
        usage = "remove predicate (PREDICATE ARGS...)"
        _bare_fact(line)
        _no_more(line, 2, usage, tail_ok=True)
        key = kbtext.read_fact(s.pe, line, usage)
        label = "remove predicate (" + " ".join(key) + ")"
        if not _changed(s, label, lambda: s.pe.remove_fact(key), lambda: s.pe.add_fact(key)):
            s.print(f"(note: ({' '.join(key)}) was not true)")
    elif what == "function":
        usage = "remove function (FUNCTION ARGS...)"
        _no_more(line, 2, usage, tail_ok=True)
        key = kbtext.read_fluent_key(s.pe, line, usage)
        old = s.pe.fluent_value(key)
        label = "remove function (" + " ".join(key) + ")"
        if not _changed(s, label, lambda: s.pe.unset_fluent(key), lambda: s.pe.set_fluent(key, old)):
            s.print(f"(note: ({' '.join(key)}) had no value)")
    else:
        _no_more(line, 2, "remove goal")
        old_goal = s.pe.goal
        _changed(s, "remove goal", s.pe.clear_goal, lambda: s.pe.set_goal(old_goal))


# ----------------------------------------------------------------------------- run
RUN_USAGE = (
    "run\nrun num_actions N\nrun action (ACTION ARGS...)\nrun plan-file FILE\n"
    "(add --dry-run to any of them to simulate the performers)"
)


def cmd_run(s: Any, line: Line) -> None:
    from plansys.shell import execution

    words = [w for w in line.words if w.text != "--dry-run"]
    dry = len(words) != len(line.words)
    line = Line(line.raw, words, line.tail, line.tail_column)
    if line.tail and len(line.words) == 1:
        raise ShellError(
            f"to run one action write 'run action {line.tail}'; usage: {RUN_USAGE.splitlines()[2]}",
            line.tail_column,
        )
    saved = s.settings.dry_run
    s.settings.dry_run = saved or dry
    try:
        _run(s, line, execution)
    finally:
        s.settings.dry_run = saved


def _run(s: Any, line: Line, execution: Any) -> None:
    from plansys.planner.plan import Plan, PlanItem

    how = line.word(1)
    if not how:
        _no_more(line, 1, "run")
        _need_performers(s, execution)
        plan = _plan_for_run(s)
        execution.execute(s, plan)
        return
    how = _choose(line, 1, SUBWORDS["run"], RUN_USAGE)
    if how == "num_actions":
        usage = "run num_actions N"
        w = _need(line, 2, "the number of actions to run", usage)
        _no_more(line, 3, usage)
        if not w.isdigit() or int(w) < 1:
            raise ShellError(
                f"the number of actions must be a whole number >= 1, not '{w}'", line.words[2].column
            )
        n = int(w)
        _need_performers(s, execution)
        plan = _plan_for_run(s)
        if n > len(plan.items):
            raise ShellError(
                f"the plan has {len(plan.items)} action(s); cannot run {n}", line.words[2].column
            )
        execution.execute(s, Plan(items=sorted(plan.items, key=lambda it: it.start)[:n]), partial=True)
    elif how == "action":
        from plansys.shell import kbtext

        usage = "run action (ACTION ARGS...)"
        _no_more(line, 2, usage, tail_ok=True)
        ga = kbtext.read_action(s.pe, line, usage)
        try:
            d = ga.duration(s.pe.state)
        except PlansysError as err:
            raise ShellError(err.message, line.tail_column) from None
        plan = Plan(items=[PlanItem(start=0.0, name=ga.name, args=list(ga.args), duration=d)])
        execution.execute(s, plan, partial=True)
    else:
        usage = "run plan-file FILE"
        _need(line, 2, "a plan file", usage)
        _no_more(line, 3, usage)
        from plansys.cli.common import read_text
        from plansys.planner.plan import parse_plan_text
        from plansys.semantics.validate import validate_plan

        raw = line.words[2].raw
        try:
            plan = parse_plan_text(read_text(raw), file=raw)
        except PlansysError as err:
            raise ShellError(f"Plan could not be loaded: {err}", line.words[2].column) from None
        if not plan.items:
            raise ShellError(f"Plan could not be loaded: {raw} has no actions", line.words[2].column)
        report = validate_plan(s.de, s.pe, plan)
        if not report.ok:
            raise ShellError(f"the plan in {raw} is not valid here: {report.message}", line.words[2].column)
        s.print(f"plan from {raw}:")
        s.print(plan.to_text())
        execution.execute(s, plan)


def _need_performers(s: Any, execution: Any) -> None:
    if s.pe.is_goal_satisfied():
        return
    nobody = execution.no_performer_at_all(s)
    names = [*s.de.domain.actions, *s.de.domain.durative_actions]
    if names and len(nobody) == len(names):
        raise ShellError(
            f"no performer for any action of domain {s.de.name} (no plugin in entry-point group "
            "'plansys.executors' serves it); 'set dry-run on' or 'run --dry-run' simulates them"
        )


def _plan_for_run(s: Any):
    res = s.solve()
    if not res.solved:
        raise ShellError(
            f"Plan could not be computed ({res.status} by {res.planner}): {res.message}".rstrip(": ")
        )
    s.print(f"plan: ({len(res.plan.items)} actions, {res.planner}, {res.plan_time_s * 1000:.1f} ms)")
    if res.plan.items:
        s.print(res.plan.to_text())
    return res.plan


# ----------------------------------------------------------------------------- others
def cmd_check(s: Any, line: Line) -> None:
    from plansys.shell.actors import actors_table

    _choose(line, 1, SUBWORDS["check"], "check actors")
    _no_more(line, 2, "check actors")
    s.print(actors_table(s))


def cmd_source(s: Any, line: Line) -> None:
    usage = "source FILE [0|1]   (1 echoes each line)"
    _need(line, 1, "a file of commands", usage)
    echo = False
    if len(line.words) > 2:
        echo = _choose(line, 2, ("0", "1"), usage) == "1"
    _no_more(line, 3, usage)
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


def cmd_quit(s: Any, line: Line) -> None:
    s.quit = True


def cmd_undo(s: Any, line: Line) -> None:
    _no_more(line, 1, "undo")
    label = s.undo()
    if label is None:
        raise ShellError("nothing to undo")
    s.print(f"undone: {label}")


def cmd_save(s: Any, line: Line) -> None:
    usage = "save problem FILE | save plan FILE"
    what = _choose(line, 1, SUBWORDS["save"], usage)
    _need(line, 2, "a file name", usage)
    _no_more(line, 3, usage)
    raw = line.words[2].raw  # the user's spelling: file names are case-sensitive
    if what == "problem":
        text = s.pe.to_pddl()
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
        v = _choose(line, 1, ("on", "off"), usage) == "on"
        _no_more(line, 2, usage)
        s.settings.monitor = v
        s.print(
            f"monitor: {'on' if v else 'off'} (every 'run' {'opens' if v else 'no longer opens'} the live monitor)"
        )
        return
    if not s.interactive:
        raise ShellError(
            "the monitor is a full-screen view: it needs a terminal ('monitor on' makes 'run' open it)"
        )
    from plansys.monitor.app import show_monitor

    show_monitor(s.pe, s.events, plan=s.last_plan)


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
    try:
        cmd.handler(s, line)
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
