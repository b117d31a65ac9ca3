"""``get``, ``set`` and ``remove``: the model, the problem and every knowledge-base change.

Every change goes through the ProblemExpert's all-or-nothing calls and is noted for
``undo`` first (by its inverse when it has a cheap one, else by a snapshot).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from plansys.errors import PlansysError
from plansys.shell.lineparse import Line, ShellError
from plansys.shell.words import SUBWORDS, bare_fact, choose_word, need_word, no_more_words, on_off

__all__ = ["cmd_get", "cmd_set", "cmd_remove", "GET_USAGE", "SET_USAGE", "REMOVE_USAGE", "changed"]

_NAME = re.compile(r"[a-z][a-z0-9_\-]*\Z")  # the knowledge base's rule for object names


GET_USAGE = (
    "get model types|predicates|functions|actions|deriveds\n"
    "get model predicate|function|action|derived NAME\n"
    "get problem instances|predicates|functions|goal\n"
    "get domain | get problem | get plan [--json]"
)


def cmd_get(s: Any, line: Line) -> None:
    from plansys.shell import views

    what = choose_word(line, 1, SUBWORDS["get"], GET_USAGE)
    if what == "model":
        sub = choose_word(line, 2, SUBWORDS["get model"], GET_USAGE)
        de = s.de
        plural = {
            "types": views.types_text,
            "predicates": views.predicates_text,
            "functions": views.functions_text,
            "actions": views.actions_text,
            "deriveds": views.deriveds_text,
        }
        if sub in plural:
            no_more_words(line, 3, GET_USAGE)
            s.print(plural[sub](de))
            return
        name = need_word(line, 3, f"the {sub}'s name", f"get model {sub} NAME")
        no_more_words(line, 4, f"get model {sub} NAME")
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
            s.print(s.problem_pddl().rstrip())
            return
        sub = choose_word(line, 2, SUBWORDS["get problem"], GET_USAGE)
        no_more_words(line, 3, GET_USAGE)
        fn = {
            "instances": views.instances_text,
            "predicates": views.facts_text,
            "functions": views.fluents_text,
            "goal": views.goal_text,
        }[sub]
        s.print(fn(s.pe))
    elif what == "domain":
        from plansys.pddl import write_domain

        no_more_words(line, 2, "get domain")
        s.print(write_domain(s.de.domain).rstrip())
    else:  # plan
        as_json = line.word(2) == "--json"
        no_more_words(line, 3 if as_json else 2, "get plan [--json]")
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


def changed(s: Any, label: str, fn: Callable[[], Any], inverse: Callable[[], Any] | None = None) -> Any:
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

    what = choose_word(line, 1, SUBWORDS["set"], SET_USAGE)
    if what == "instance":
        usage = "set instance NAME TYPE"
        name = need_word(line, 2, "the instance's name", usage)
        typ = need_word(line, 3, "the instance's type", usage)
        no_more_words(line, 4, usage)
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
        old = s.pe.universe.types_of(name.lower())  # several for an object declared with two types
        if old and typ.lower() not in old:
            kind = "domain constant" if s.pe.is_constant(name) else "instance"
            raise ShellError(
                f"{kind} '{name}' is already a {', '.join(old)}; it cannot also be a {typ} (remove it first)",
                line.words[2].column,
            )
        try:
            changed(
                s,
                f"set instance {name} {typ}",
                lambda: s.pe.add_instance(name, typ),
                lambda: s.pe.remove_instance(name),
            )
        except PlansysError as err:
            raise _kb_error(err, line.words[2].column) from None
    elif what == "predicate":
        usage = "set predicate (PREDICATE ARGS...)"
        bare_fact(line)
        no_more_words(line, 2, usage, tail_ok=True)
        key = kbtext.read_fact(s.pe, line, usage)
        try:
            changed(
                s,
                "set predicate (" + " ".join(key) + ")",
                lambda: s.pe.add_fact(key),
                lambda: s.pe.remove_fact(key),
            )
        except PlansysError as err:
            raise _kb_error(err, line.tail_column) from None
    elif what == "function":
        usage = "set function (= (FUNCTION ARGS...) VALUE)"
        no_more_words(line, 2, usage, tail_ok=True)
        key, value = kbtext.read_fluent_value(s.pe, line, usage)
        try:
            old = s.pe.fluent_value(key)
            changed(
                s,
                "set function (" + " ".join(key) + ")",
                lambda: s.pe.set_fluent(key, value),
                lambda: s.pe.set_fluent(key, old),
            )
        except PlansysError as err:
            raise _kb_error(err, line.tail_column) from None
    elif what == "goal":
        usage = "set goal (and (PREDICATE ARGS...) ...)"
        no_more_words(line, 2, usage, tail_ok=True)
        goal = kbtext.read_goal(s.pe, line, usage)
        try:
            old_goal = s.pe.goal
            changed(s, "set goal", lambda: s.pe.set_goal(goal), lambda: s.pe.set_goal(old_goal))
        except PlansysError as err:
            raise _kb_error(err, line.tail_column) from None
    else:
        _set_option(s, line, what)


def _set_option(s: Any, line: Line, what: str) -> None:
    st = s.settings
    if what in ("dry-run", "realtime", "monitor"):
        usage = f"set {what} on|off"
        v = on_off(line, usage)
        no_more_words(line, 3, usage)
        setattr(st, what.replace("-", "_"), v)
        s.print(f"{what}: {'on' if v else 'off'}")
    elif what == "planner":
        usage = "set planner auto|native|ENGINE"
        name = need_word(line, 2, "a planner name", usage)
        no_more_words(line, 3, usage)
        from plansys.planner.portfolio import Planner

        try:
            Planner._check_name(name)
        except PlansysError as err:
            raise ShellError(err.message, line.words[2].column) from None
        st.planner = name
        s.print(f"planner: {name}")
    elif what == "timeout":
        usage = "set timeout SECONDS"
        w = need_word(line, 2, "a number of seconds", usage)
        no_more_words(line, 3, usage)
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

    what = choose_word(line, 1, SUBWORDS["remove"], REMOVE_USAGE)
    if what == "instance":
        usage = "remove instance NAME"
        name = need_word(line, 2, "the instance's name", usage)
        no_more_words(line, 3, usage)
        if s.pe.is_constant(name):
            raise ShellError(f"'{name}' is a domain constant and cannot be removed", line.words[2].column)
        if not s.pe.has_instance(name):
            raise ShellError(
                f"unknown instance '{name}'{kbtext.suggest(name, s.pe.instances())}", line.words[2].column
            )
        changed(s, f"remove instance {name}", lambda: s.pe.remove_instance(name))
    elif what == "predicate":
        usage = "remove predicate (PREDICATE ARGS...)"
        bare_fact(line)
        no_more_words(line, 2, usage, tail_ok=True)
        key = kbtext.read_fact(s.pe, line, usage)
        label = "remove predicate (" + " ".join(key) + ")"
        if not changed(s, label, lambda: s.pe.remove_fact(key), lambda: s.pe.add_fact(key)):
            s.print(f"(note: ({' '.join(key)}) was not true)")
    elif what == "function":
        usage = "remove function (FUNCTION ARGS...)"
        no_more_words(line, 2, usage, tail_ok=True)
        key = kbtext.read_fluent_key(s.pe, line, usage)
        old = s.pe.fluent_value(key)
        label = "remove function (" + " ".join(key) + ")"
        if not changed(s, label, lambda: s.pe.unset_fluent(key), lambda: s.pe.set_fluent(key, old)):
            s.print(f"(note: ({' '.join(key)}) had no value)")
    else:
        no_more_words(line, 2, "remove goal")
        old_goal = s.pe.goal
        changed(s, "remove goal", s.pe.clear_goal, lambda: s.pe.set_goal(old_goal))


# ----------------------------------------------------------------------------- run
