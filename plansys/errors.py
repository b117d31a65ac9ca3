"""Error types shared by every layer of plansys.

Every user-facing failure is a :class:`PlansysError`: it carries an optional source
location so the CLI can print one paragraph naming file, line and column instead of a
Python traceback.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class SourceLocation:
    """Where something was written: file (may be ``None`` for strings), 1-based line/column."""

    file: str | None
    line: int
    column: int

    def __str__(self) -> str:
        where = self.file or "<string>"
        return f"{where}:{self.line}:{self.column}"


class PlansysError(Exception):
    """Base class of every error plansys reports to a user."""

    def __init__(self, message: str, location: SourceLocation | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.location = location

    def __str__(self) -> str:
        if self.location is None:
            return self.message
        return f"{self.location}: {self.message}"

    def to_dict(self) -> dict:
        loc = self.location
        return {
            "file": loc.file if loc else None,
            "line": loc.line if loc else None,
            "column": loc.column if loc else None,
            "message": self.message,
        }


class PDDLSyntaxError(PlansysError):
    """The text is not well-formed PDDL (lexing or grammar)."""


class PDDLSemanticError(PlansysError):
    """Well-formed PDDL that refers to unknown names, has wrong arity, wrong types, ..."""


class KnowledgeBaseError(PlansysError):
    """A knowledge-base update was rejected; the knowledge base is unchanged."""


class PlannerError(PlansysError):
    """The planner could not be run (bad engine name, bad configuration)."""


class PlanFormatError(PlansysError):
    """A plan file (text or JSON) could not be read."""


class PluginError(PlansysError):
    """An entry-point plugin (executor or skill) could not be loaded or is malformed."""


class ConfigError(PlansysError):
    """Bad configuration or command-line values."""
