"""Helpers shared by the CLI commands: reading DOMAIN... PROBLEM argument lists."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from plansys.errors import ConfigError


def read_text(path: str) -> str:
    """Read a user file; a missing or unreadable file is a clear :class:`ConfigError`."""
    p = Path(path)
    if not p.exists():
        raise ConfigError(f"{path}: no such file")
    if p.is_dir():
        raise ConfigError(f"{path}: is a directory, expected a PDDL file")
    try:
        return p.read_text(encoding="utf-8", errors="strict")
    except UnicodeDecodeError as exc:
        from plansys.errors import PDDLSyntaxError, SourceLocation

        line = p.read_bytes()[: exc.start].count(b"\n") + 1
        raise PDDLSyntaxError(
            f"file is not UTF-8 text (byte {exc.start}); is this a PDDL file?",
            SourceLocation(str(path), line, 1),
        ) from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None


def load_domain_and_problem(paths: list[str], need_problem: bool = True):
    """Split ``DOMAIN... [PROBLEM]``: the last file is the problem when it defines one.

    Returns ``(domain, problem_or_None)``; several domains are merged.
    """
    from plansys.pddl import merge_domains, parse_domain, parse_problem

    if not paths:
        raise ConfigError("expected DOMAIN... PROBLEM file arguments")
    texts = [(p, read_text(p)) for p in paths]
    problem_entry = None
    if need_problem:
        if len(texts) < 2:
            raise ConfigError("expected at least one domain file and a problem file: DOMAIN... PROBLEM")
        problem_entry = texts[-1]
        domain_entries = texts[:-1]
    else:
        domain_entries = texts
        if len(texts) >= 2 and _looks_like_problem(texts[-1][1]):
            problem_entry = texts[-1]
            domain_entries = texts[:-1]
    domains = [parse_domain(text, file=path) for path, text in domain_entries]
    domain = domains[0] if len(domains) == 1 else merge_domains(domains)
    problem = None
    if problem_entry is not None:
        problem = parse_problem(problem_entry[1], file=problem_entry[0], domain=domain)
    return domain, problem


def _looks_like_problem(text: str) -> bool:
    import re

    return re.search(r"\(\s*problem\b", text[:20000], re.IGNORECASE) is not None


def print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")
