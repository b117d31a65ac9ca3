"""What a mission writes into its journal, at the one place each change happens.

Why hooks and not a subscriber: a subscriber hears of a change after it was made and only
if events are built; the journal must record each change *before* it takes effect and cost
little. So the mission's pieces call it where they change things:

* the knowledge base's recorder (``ProblemExpert.recorder``, called at every committed
  change before any subscriber): one ``kb`` record per change with its cause: the effect of
  which action (``start``, ``end``), a ``rollback`` or a failure's fact ``report``, a
  ``timed-literal``, a ``user`` command or a ``world`` update (``ProblemExpert.caused_by``),
  else ``direct``;
* the engine's :class:`~plansys.execution.writes.ActionWrites` names the cause of its
  writes (:meth:`ExecutionJournal.effect`) and gets an effect recorded even when it changes
  nothing (so ``journal check`` can tell "none lost");
* :class:`~plansys.execution.lifecycle.Lifecycle`: every state transition (before the
  record changes), every installed plan, replan and end of an execution;
* the clock's checkpoint between two callbacks commits (:class:`~plansys.journal.store.Writer`).

A mission is one :class:`MissionJournal` per process (``session``) and one
:class:`ExecutionJournal` per :class:`~plansys.execution.engine.Executor` (``ex``).
"""

from __future__ import annotations

import os
import time
from typing import Any

from plansys.journal.digest import digest_of
from plansys.journal.store import JournalError, NewJournal, Writer, encode

__all__ = ["MissionJournal", "ExecutionJournal", "open_journal", "change_data"]


def change_data(rec: Any, pe: Any) -> dict:
    """The JSON-able net change of a :class:`~plansys.problem_expert.ChangeRecord` (tuples
    are written as JSON arrays: no copies on the engine's hot path)."""
    d: dict[str, Any] = {}
    if rec.instances_added:
        d["i+"] = list(rec.instances_added.items())
    if rec.instances_removed:
        d["i-"] = sorted(rec.instances_removed)
    if rec.removed_facts:
        d["-"] = list(rec.removed_facts)
    if rec.added_facts:
        d["+"] = list(rec.added_facts)
    if rec.fluents_changed:
        d["f"] = list(rec.fluents_changed.items())
    if rec.goal_changed:
        d["g"] = pe.goal_text()
    return d


def _prior(prior: Any) -> list:
    """What at-start effects overwrote, ``(facts, fluents)`` by key, as JSON arrays."""
    return [list(prior[0].items()), list(prior[1].items())]


_KEYS: dict[tuple, str] = {}
"""The JSON text of each fact or fluent key seen (a mission writes the same few keys over
and over): an effect's record is joined from them instead of encoded whole."""
_KEYS_MAX = 1 << 16


def _key_text(key: tuple) -> str:
    text = _KEYS.get(key)
    if text is None:
        if len(_KEYS) >= _KEYS_MAX:
            _KEYS.clear()
        text = _KEYS[key] = encode(key)
    return text


def _keys_text(keys: Any) -> str:
    get = _KEYS.get
    out = ""
    for k in keys:  # a loop, not a comprehension: an effect writes one to three keys
        out += "," + (get(k) or _key_text(k))
    return "[" + out[1:] + "]"


def _values_text(values: Any) -> str:
    """``[[key, value], ...]`` of a mapping whose values are JSON scalars (facts' truth values,
    fluents' numbers or None)."""
    get = _KEYS.get
    out = ""
    for k, v in values.items():
        out += ",[" + (get(k) or _key_text(k))
        out += ",true]" if v is True else ",false]" if v is False else "," + encode(v) + "]"
    return "[" + out[1:] + "]"


_EFFECTS: dict[tuple, str] = {}
"""The text of each effect seen that changed only facts and overwrote no fluent, by its
facts (a mission applies the same few ground actions' effects over and over)."""


def effect_text(rec: Any, prior: Any) -> str:
    """The ``kb`` record's JSON of an engine write that changed only facts and fluents: the
    same text as ``encode(change_data(rec) + prior)``, without building it first."""
    if rec.fluents_changed or (prior is not None and prior[1]):
        return _effect_text(rec, prior)
    try:
        key = (rec.removed_facts, rec.added_facts, None if prior is None else tuple(prior[0].items()))
        text = _EFFECTS.get(key)
    except TypeError:  # not hashable: no cache
        return _effect_text(rec, prior)
    if text is None:
        if len(_EFFECTS) >= _KEYS_MAX:
            _EFFECTS.clear()
        text = _EFFECTS[key] = _effect_text(rec, prior)
    return text


def _effect_text(rec: Any, prior: Any) -> str:
    text = ""
    if rec.removed_facts:
        text = ',"-":' + _keys_text(rec.removed_facts)
    if rec.added_facts:
        text += ',"+":' + _keys_text(rec.added_facts)
    if rec.fluents_changed:
        text += ',"f":' + _values_text(rec.fluents_changed)
    if prior is not None:
        text += ',"prior":' + _prior_text(prior)
    return "{" + text[1:] + "}"


def _prior_text(prior: Any) -> str:
    facts, fluents = prior  # (an action's at-start effects mostly overwrite no fluent)
    return (
        "["
        + (_values_text(facts) if facts else "[]")
        + ","
        + (_values_text(fluents) if fluents else "[]")
        + "]"
    )


class MissionJournal:
    """One process's session of a mission's journal (see the module docstring).

    Made by :func:`open_journal` (a new journal) or by ``plansys resume`` (an existing one,
    ``session`` > 1). :meth:`attach` hooks the knowledge base and the clock."""

    def __init__(self, writer: Writer, session: int, ex: int = 0) -> None:
        self.writer = writer
        self.session = session
        self.ex = ex
        """The current execution (0 before the first)."""
        self.pe: Any = None
        self.clock: Any = None
        self._effect: tuple | None = None  # (cause, action, prior, ex) of the engine's write now
        self._effect_used = False
        self.world: Any = None
        """A world with ``journal_state()``: its state is recorded with every action's end
        and every :data:`WORLD_PERIOD` clock seconds (:meth:`watch_world`)."""
        self._world_timer: Any = None
        self._unhook: Any = None

    @property
    def path(self) -> str:
        return self.writer.path

    def now(self) -> float:
        return float(self.clock.now()) if self.clock is not None else 0.0

    # ------------------------------------------------------------------ set-up
    def attach(self, pe: Any, clock: Any) -> None:
        """Record every change of ``pe``; commit between ``clock``'s callbacks (after each
        one on a real clock)."""
        from plansys.execution.clock import SimClock

        self.detach()
        self.pe = pe
        self.clock = clock
        self.writer.realtime = not isinstance(clock, SimClock)
        pe.recorder = self._kb_change
        self._unhook = clock.add_checkpoint(self.writer.checkpoint)

    def detach(self) -> None:
        if self.pe is not None and self.pe.recorder == self._kb_change:
            self.pe.recorder = None
        if self._unhook is not None:
            self._unhook()
            self._unhook = None

    def add(
        self,
        kind: str,
        action: int | None = None,
        info: str | None = None,
        data: Any = None,
        ex: int | None = None,
    ) -> None:
        """One record of this session (``data``: JSON-able, or text for ``state``)."""
        if data is not None and not isinstance(data, str):
            data = encode(data)
        self.writer.add((self.session, self.ex if ex is None else ex, kind, action, self.now(), info, data))

    def commit(self) -> None:
        self.writer.commit()

    def execution(self, **options: Any) -> ExecutionJournal:
        """A new execution (its ``execution`` record: the options it runs with)."""
        self.ex += 1
        self.add("execution", data=options)
        return ExecutionJournal(self, self.ex)

    def of_execution(self, ex: int) -> ExecutionJournal:
        """The journal of an earlier execution (``plansys resume`` closes the one a dead
        process left); no record is written for it."""
        return ExecutionJournal(self, ex)

    def world_state(self, state: dict, info: str | None = None) -> None:
        """The embedded world's state (robot and people), to restart it from on resume
        (``info`` ``"restored"``: the state a resumed session's world restarted from)."""
        self.add("world", info=info, data=state)

    def watch_world(self, world: Any, period: float = 1.0, restored: bool = False) -> None:
        """Record ``world.journal_state()`` now (``restored``: as the state the world was
        put back in from the journal), at every action's end and every ``period`` clock
        seconds (on the clock's thread, where the world steps)."""
        self.world = world
        self.world_state(world.journal_state(), "restored" if restored else None)
        if self._world_timer is not None:
            self._world_timer.cancel()
        self._world_timer = self.clock.call_every(period, lambda: self.world_state(world.journal_state()))

    def end(self, status: str, message: str = "") -> None:
        """The mission is over (``plansys resume`` then says "already finished")."""
        self.add("end", info=status, data={"message": message, "digest": digest_of(self.pe)})
        self.commit()

    def close(self, wait: bool = True) -> None:
        """Commit what is left, unhook and close the file (``wait=False``: the file's
        closing goes on in the background, :meth:`Writer.close`)."""
        if self._world_timer is not None:
            self._world_timer.cancel()
            self._world_timer = None
        self.detach()
        self.writer.close(wait)

    # ------------------------------------------------------------------ knowledge base
    def effect_record(self, cause: str, action: int | None, ex: int, text: str) -> None:
        """The ``kb`` record of an engine effect (JSON ``text``): a ``start`` right after its
        action's held ``dispatching`` record joins it, an ``end`` is held for its
        ``succeeded`` (:class:`~plansys.journal.store.Writer`'s packing), others are appended."""
        w = self.writer
        t = self.clock.now()
        held = w.held
        if held is not None:
            if (
                cause == "start"
                and held[0] == "dispatching"
                and held[5] is None
                and held[3] == action
                and held[2] == ex
                and held[4] == t
            ):
                held[5] = text
                return
            w.release()
        if cause == "end" and w.pack:
            w.held = ["end", self.session, ex, action, t, text]
            return
        w.rows.append((self.session, ex, "kb", action, t, cause, text))

    def _kb_change(self, rec: Any) -> None:
        eff = self._effect
        if eff is not None and not (rec.instances_added or rec.instances_removed or rec.goal_changed):
            cause, action, prior, ex = eff  # the engine's effect (the hot path: one per effect)
            self._effect_used = True
            self.effect_record(cause, action, ex, effect_text(rec, prior))
            return
        if self.writer.held is not None:
            self.writer.release()
        d = change_data(rec, self.pe)
        if eff is not None:
            cause, action, prior, ex = eff
            if prior is not None:
                d["prior"] = _prior(prior)
            self._effect_used = True
        else:
            ex = self.ex
            action = None
            pc = self.pe.cause
            if pc is None:
                cause = "direct"
                d["kind"] = rec.kind
            else:
                cause, details = pc
                if details:
                    d["by"] = {k: str(v) for k, v in details.items()}
        self.writer.rows.append((self.session, ex, "kb", action, self.clock.now(), cause, encode(d)))
        if cause == "world" and self.world is not None:  # what the world did, with what it wrote
            self.world_state(self.world.journal_state())


class ExecutionJournal:
    """The journal of one execution: what :class:`~plansys.execution.lifecycle.Lifecycle`
    and :class:`~plansys.execution.writes.ActionWrites` call (module docstring)."""

    __slots__ = ("mj", "ex", "writer", "session", "_rows")

    def __init__(self, mj: MissionJournal, ex: int) -> None:
        self.mj = mj
        self.ex = ex
        self.writer = mj.writer
        self.session = mj.session
        self._rows = mj.writer.rows  # the writer keeps this batch (it empties it at commit)

    def transition(self, rec: Any, new: Any, message: str | None) -> None:
        """Action ``rec`` goes to state ``new`` (recorded before it does; an action's usual
        ``dispatching``, ``start``, ``running`` and ``end``, ``succeeded`` packed, module
        docstring of :mod:`plansys.journal.store`)."""
        state = new._value_
        mj = self.mj
        w = self.writer
        t = mj.clock.now()
        held = w.held
        if held is not None:
            if held[3] == rec.id and held[2] == self.ex and held[4] == t:
                if state == "running" and held[0] == "dispatching":
                    w.held = None
                    self._rows.append((self.session, self.ex, "run", rec.id, t, message or None, held[5]))
                    if w.realtime:  # the executor starts next: everything before it is committed
                        w.before_start()
                    return
                if state == "succeeded" and held[0] == "end":
                    w.held = None
                    self._rows.append((self.session, self.ex, "done", rec.id, t, message or None, held[5]))
                    if mj.world is not None:
                        mj.world_state(mj.world.journal_state())
                    return
            w.release()
        if state == "dispatching" and w.pack and not message:
            w.held = ["dispatching", self.session, self.ex, rec.id, t, None]
            return
        self._rows.append((self.session, self.ex, "state", rec.id, t, state, message or None))
        if state == "running":
            if w.realtime:  # the executor starts next: everything before it is committed
                w.before_start()
        elif mj.world is not None and state in ("succeeded", "failed", "cancelled"):
            mj.world_state(mj.world.journal_state())

    def plan(self, revision: Any, planned: Any) -> None:
        """A plan is installed: its actions (ids, names, arguments, offsets, durations:
        :class:`~plansys.execution.events.PlannedAction` or such tuples) and the knowledge
        base's fingerprint now."""
        actions = [
            p if type(p) is tuple else (p.action_id, p.name, p.args, p.start, p.duration) for p in planned
        ]  # JSON arrays
        self.mj.add(
            "plan", info=str(revision), data={"actions": actions, "digest": digest_of(self.mj.pe)}, ex=self.ex
        )

    def replan(self, message: str, data: dict) -> None:
        self.mj.add("replan", data={"message": message, **data}, ex=self.ex)

    def finished(self, message: str, data: dict) -> None:
        """The execution ended (status in ``data``), with the knowledge base's fingerprint."""
        self.mj.add(
            "finished",
            info=str(data.get("status", "")),
            data={"message": message, **data, "digest": digest_of(self.mj.pe)},
            ex=self.ex,
        )
        self.writer.commit()

    def interrupted(self, message: str) -> None:
        """``plansys resume``: this execution's process died; its open actions are closed above."""
        self.mj.add("interrupted", data={"message": message, "digest": digest_of(self.mj.pe)}, ex=self.ex)

    def effect(self, cause: str, action: int | None, prior: Any = None) -> None:
        """The engine is about to write ``cause`` (``start``, ``end``, ``rollback``,
        ``report``, ``timed-literal``) of ``action`` (``prior``: what at-start effects overwrite)."""
        self.mj._effect = (cause, action, prior, self.ex)
        self.mj._effect_used = False

    def effect_done(self, applied: bool) -> None:
        """The write is over; an applied effect that changed nothing is recorded all the same."""
        mj = self.mj
        eff, mj._effect = mj._effect, None
        if applied and eff is not None and not mj._effect_used:
            cause, action, prior, ex = eff
            text = "{}" if prior is None else '{"prior":' + _prior_text(prior) + "}"
            mj.effect_record(cause, action, ex, text)
        mj._effect_used = False


def mission_data(de: Any, pe: Any, spec: Any) -> dict:
    """The ``mission`` record: the domain and problem as PDDL text (the knowledge base as it
    is when the mission starts) and the options it runs with."""
    from plansys import __version__
    from plansys.pddl.writer import write_domain

    return {
        "plansys": __version__,
        "domain": write_domain(de.domain),
        "problem": pe.to_pddl(),
        "spec": spec_dict(spec),
        "pid": os.getpid(),
        "wall": time.time(),
        "digest": digest_of(pe),
    }


def spec_dict(spec: Any) -> dict:
    """A :class:`~plansys.mission.MissionSpec` as plain data (JSON-able)."""
    from dataclasses import fields

    out = {}
    for f in fields(spec):
        v = getattr(spec, f.name)
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


def open_journal(
    path: str, de: Any, pe: Any, spec: Any, clock: Any, sync: str = "normal", new: NewJournal | None = None
) -> MissionJournal:
    """A new journal at ``path`` (refused if one is there) for the mission over ``de`` /
    ``pe`` with ``spec``: its ``mission`` record written and committed, the knowledge base
    and ``clock`` hooked (:meth:`MissionJournal.attach`). ``new``: the file, already being
    made for ``path`` (:class:`~plansys.journal.store.NewJournal`)."""
    from plansys.execution.clock import SimClock

    realtime = not isinstance(clock, SimClock)
    if new is not None:
        writer = new.take()
        writer.realtime = realtime
    else:
        writer = Writer(path, create=True, sync=sync, realtime=realtime)
    mj = MissionJournal(writer, session=1)
    mj.clock = clock
    mj.pe = pe
    try:
        mj.add("mission", data=mission_data(de, pe, spec), ex=0)
        mj.commit()
    except JournalError:
        writer.close()
        raise
    mj.attach(pe, clock)
    return mj
