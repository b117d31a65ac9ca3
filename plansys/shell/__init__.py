"""plansys.shell: PlanSys2's terminal without its rough edges (``plansys shell``).

Public API::

    from plansys.shell import Session, execute_line, run_script, register_actors_source
    s = Session(["domain.pddl"], "problem.pddl")      # or no problem
    execute_line(s, "set instance r2d2 robot")        # False when the line failed
    run_script(s, open("commands"))                   # what piped stdin does

Modules: :mod:`~plansys.shell.lineparse` (words + PDDL tail with columns),
:mod:`~plansys.shell.kbtext` (facts/goals/actions on a line -> KB calls, errors at the
column), :mod:`~plansys.shell.commands` (the command table), :mod:`~plansys.shell.views`
(answers' text), :mod:`~plansys.shell.execution` (``run``), :mod:`~plansys.shell.actors`
(``check actors`` and its pluggable sources), :mod:`~plansys.shell.repl` (the loops),
:mod:`~plansys.shell.completion` (prompt_toolkit completion and colours).

Remote performers: a package that knows live performers registers a source with
``register_actors_source(fn)`` where ``fn(session) -> list[Actor]``; ``check actors``
then lists them next to the local executors.
"""

from __future__ import annotations

from plansys._lazy import lazy_getattr

_WHERE = {
    "Session": "session",
    "Settings": "session",
    "execute_line": "commands",
    "COMMANDS": "commands",
    "run_script": "repl",
    "run_interactive": "repl",
    "Actor": "actors",
    "actors_sources": "actors",
    "register_actors_source": "actors",
    "ShellError": "lineparse",
}

__all__ = sorted(_WHERE)

__getattr__ = lazy_getattr(__name__, _WHERE, globals())
