"""``plansys journal show``: a journal as a person reads it, or as JSON.

One line per record, in order, under a heading per session and execution: the time on the
mission clock, the action (``[id] (name args)``) and what happened (a state, an effect and
its facts, a plan, a user's command, a replan, the end). ``--state`` adds the knowledge base
the journal leaves (replayed) as a PDDL problem.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from plansys.journal.history import History, data_of

__all__ = ["lines", "records_json"]

_CAUSE_WORDS = {
    "start": "at-start effects",
    "end": "at-end effects",
    "rollback": "rollback",
    "report": "fact report",
    "timed-literal": "timed literal",
    "user": "user command",
    "world": "world update",
    "direct": "direct change",
}


def _facts(keys: Any, sign: str) -> list[str]:
    return [f"{sign}(" + " ".join(k) + ")" for k in keys]


def change_text(d: dict) -> str:
    """A ``kb`` record's change in one line: ``+(fact) -(fact) (f x)=3 +obj:type goal=...``."""
    parts = [f"+{n}:{t if isinstance(t, str) else '|'.join(t)}" for n, t in d.get("i+", ())]
    parts += [f"-{n}" for n in d.get("i-", ())]
    parts += _facts(d.get("-", ()), "-") + _facts(d.get("+", ()), "+")
    parts += [f"({' '.join(k)})={'undefined' if v is None else f'{v:g}'}" for k, v in d.get("f", ())]
    if "g" in d:
        parts.append(f"goal {d['g']}")
    return " ".join(parts) or "(no change)"


def lines(h: History) -> Iterator[str]:
    """The history, one line per record (module docstring)."""
    m = h.mission
    spec = m.get("spec") or {}
    opts = ", ".join(
        f"{k.replace('_', '-')} {v}"
        for k, v in spec.items()
        if k in ("mode", "max_replans", "dry_run", "realtime", "planner", "seed")
        and v not in (None, False, "")
    )
    yield f"mission (plansys {m.get('plansys', '?')}, pid {m.get('pid', '?')}): {opts}"
    names: dict[tuple[int, int], str] = {}
    for ex in h.executions.values():
        for a in ex.actions.values():
            names[ex.ex, a.id] = a.label
    session = 1
    for rec in h.records[1:]:
        if rec.session != session and rec.kind != "session":
            session = rec.session
        t = "" if rec.t is None else f"{rec.t:10.3f}"
        kind = rec.kind
        if kind == "session":
            session = rec.session
            d = data_of(rec, h.path) or {}
            yield f"session {rec.session}: resumed (pid {d.get('pid', '?')})"
            continue
        if kind == "execution":
            d = data_of(rec, h.path) or {}
            yield f"  execution {rec.ex} (mode {d.get('mode', '?')}, max replans {d.get('max_replans', '?')})"
            continue
        who = "" if rec.action is None else f"[{rec.action}] ({names.get((rec.ex, rec.action), '?')}) "
        if kind == "state":
            text = rec.info or ""
            if rec.data:
                text += f": {rec.data}" if rec.info != "running" else f" ({rec.data})"
        elif kind == "kb":
            d = data_of(rec, h.path) or {}
            text = f"{_CAUSE_WORDS.get(rec.info or '', rec.info)}: {change_text(d)}"
            by = d.get("by") or {}
            if by:
                text += " [" + ", ".join(f"{k} {v}" for k, v in by.items()) + "]"
        elif kind == "plan":
            d = data_of(rec, h.path) or {}
            text = f"plan revision {rec.info}: {len(d.get('actions', ()))} actions"
        elif kind == "replan":
            d = data_of(rec, h.path) or {}
            text = f"replan {d.get('count', '?')}: {d.get('message', '')}"
        elif kind in ("finished", "interrupted", "end"):
            d = data_of(rec, h.path) or {}
            what = {
                "finished": "execution finished",
                "interrupted": "execution interrupted",
                "end": "mission ended",
            }[kind]
            text = f"{what}: {rec.info or ''}{': ' if rec.info and d.get('message') else ''}{d.get('message', '')}"
        elif kind == "world":
            text = (
                "world state restored from the journal" if rec.info == "restored" else "world state recorded"
            )
        else:
            text = kind
        yield f"    {t}  {who}{text}"


def records_json(h: History) -> list[dict]:
    """Every record as a JSON object (``data`` decoded)."""
    out = []
    for rec in h.records:
        out.append(
            {
                "seq": rec.seq,
                "session": rec.session,
                "ex": rec.ex,
                "kind": rec.kind,
                "action": rec.action,
                "t": rec.t,
                "info": rec.info,
                "data": data_of(rec, h.path),
            }
        )
    return out
