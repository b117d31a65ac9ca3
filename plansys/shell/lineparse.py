"""Splitting one shell line into command words and a PDDL tail, keeping columns.

Why columns everywhere: the shell's promise is one clear error that points at the faulty
character of the line (PlanSys2's terminal answers a bad ``set predicate`` by exiting, its
issue #212). Words are the blank-separated tokens before the first ``(``; everything from
that ``(`` on is the PDDL tail, read with the project's lexer (so ``(robot_at r2d2 k)``
here means exactly what it means in a problem file) and shifted to line columns.

Standard library and :mod:`plansys.pddl.lexer` only: this runs on every key press of the
completer and on every command.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from plansys.errors import PlansysError, SourceLocation

__all__ = ["ShellError", "Word", "Line", "split_line", "read_tail"]


class ShellError(PlansysError):
    """A command that cannot be run as written; ``column`` is 1-based within the line."""

    def __init__(self, message: str, column: int | None = None) -> None:
        super().__init__(message, SourceLocation(None, 1, column) if column else None)
        self.column = column

    def __str__(self) -> str:  # the shell adds file/line/column itself
        return self.message


@dataclass(frozen=True, slots=True)
class Word:
    text: str  # lower-cased
    column: int  # 1-based
    raw: str = ""


@dataclass(slots=True)
class Line:
    """One command line: ``words`` before the first ``(``, ``tail`` from it (or ``""``)."""

    raw: str
    words: list[Word] = field(default_factory=list)
    tail: str = ""
    tail_column: int = 0  # column of the tail's first character

    def word(self, i: int) -> str:
        return self.words[i].text if i < len(self.words) else ""

    def column_after(self, i: int) -> int:
        """Column just after word ``i`` (where a missing next word would go)."""
        if i < len(self.words):
            w = self.words[i]
            return w.column + len(w.raw or w.text)
        return len(self.raw.rstrip()) + 1


def split_line(raw: str) -> Line:
    """Words up to the first ``(``, then the tail; comments (``;`` or ``#`` first) are empty."""
    text = raw.rstrip("\r\n")
    stripped = text.lstrip()
    line = Line(text)
    if not stripped or stripped[0] in ";#":
        return line
    paren = text.find("(")
    head = text if paren < 0 else text[:paren]
    i, n = 0, len(head)
    while i < n:
        if head[i].isspace():
            i += 1
            continue
        j = i
        while j < n and not head[j].isspace():
            j += 1
        tok = head[i:j]
        line.words.append(Word(tok.lower(), i + 1, tok))
        i = j
    if paren >= 0:
        line.tail = text[paren:].rstrip()
        line.tail_column = paren + 1
    return line


def read_tail(line: Line, what: str, usage: str):
    """The tail as exactly one located S-expression list (``SList``); errors name the column."""
    from plansys.errors import PDDLSyntaxError
    from plansys.pddl.lexer import SList, parse_sexprs

    if not line.tail:
        raise ShellError(
            f"expected {what} in parentheses; usage: {usage}", line.column_after(len(line.words) - 1)
        )
    try:
        exprs = parse_sexprs(line.tail)
    except PDDLSyntaxError as err:
        col = err.location.column if err.location else 1
        # the lexer speaks of lines and columns of its own input: say it for the line
        msg = re.sub(
            r"at line 1, column (\d+)",
            lambda m: f"at column {line.tail_column + int(m.group(1)) - 1}",
            err.message,
        )
        raise ShellError(msg, line.tail_column + col - 1) from None
    if len(exprs) != 1 or not isinstance(exprs[0], SList):
        extra = exprs[1] if len(exprs) > 1 else exprs[0]
        raise ShellError(
            f"expected only {what}, but more text follows; usage: {usage}",
            line.tail_column + extra.column - 1,
        )
    return exprs[0]


def col(line: Line, node) -> int:
    """Line column of a node of the tail."""
    return line.tail_column + node.column - 1
