"""Reading a command's words: the sub-words of each command, and the checks that turn a
missing, unknown or extra word into one error at its column (with a pointer to the usage).

Shared by the command modules and the completer (which offers the same sub-words).
"""

from __future__ import annotations

from plansys.shell.lineparse import Line, ShellError

__all__ = ["SUBWORDS", "usage_hint", "need_word", "no_more_words", "choose_word", "bare_fact", "on_off"]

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


def usage_hint(usage: str) -> str:
    """A one-line pointer to the usage: the form itself, or 'help CMD' when there are several."""
    if "\n" not in usage:
        return f"usage: {usage}"
    return f"'help {usage.split()[0]}' shows its forms"


def need_word(line: Line, i: int, what: str, usage: str) -> str:
    w = line.word(i)
    if not w:
        raise ShellError(f"expected {what}; {usage_hint(usage)}", line.column_after(i - 1))
    return w


def no_more_words(line: Line, n_words: int, usage: str, tail_ok: bool = False) -> None:
    if len(line.words) > n_words:
        w = line.words[n_words]
        raise ShellError(f"unexpected '{w.raw}'; {usage_hint(usage)}", w.column)
    if line.tail and not tail_ok:
        raise ShellError(f"unexpected '{line.tail}'; {usage_hint(usage)}", line.tail_column)


def choose_word(line: Line, i: int, choices: tuple[str, ...], usage: str) -> str:
    w = need_word(line, i, " | ".join(choices), usage)
    if w not in choices:
        from plansys.shell.kbtext import suggest

        raise ShellError(
            f"'{line.words[i].raw}' is not one of {' | '.join(choices)}{suggest(w, choices)}; {usage_hint(usage)}",
            line.words[i].column,
        )
    return w


def bare_fact(line: Line) -> None:
    """PlanSys2 users sometimes forget the parentheses (its own example scripts do)."""
    if len(line.words) > 2 and not line.tail:
        w = line.words[2]
        bare = line.raw[w.column - 1 :].strip()
        raise ShellError(
            f"a fact is written in parentheses: {line.words[0].raw} {line.words[1].raw} ({bare})", w.column
        )


def on_off(line: Line, usage: str) -> bool:
    return choose_word(line, 2, ("on", "off"), usage) == "on"
