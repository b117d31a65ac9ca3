"""Run-time monitoring: executor ticks, KB change notifications, incremental over-all checks.

Why incremental: PlanSys2 re-evaluates every condition with one service call per predicate
at 10 Hz. Here a KB change notification names the keys it touched (the ProblemExpert's
``ChangeRecord``); only the running actions whose over-all condition reads one of those
keys are re-evaluated, and nothing is evaluated when the state version did not change. The
cost per tick is therefore independent of the number of facts in the knowledge base.
Conditions over derived predicates or quantifiers (keys not known exactly) are watched
under :data:`ANY` and re-checked on every change.

This is a mixin of :class:`plansys.executor.engine.Executor` (it uses its state); it is a
module of its own so the dispatcher's life cycle and the monitoring read separately.
"""

from __future__ import annotations

from typing import Any

__all__ = ["Monitoring", "ANY"]

HELD = "succeeded-pending-end"  # ActionState.HELD (engine imports this module)
ANY = ("*",)  # watch key of over-all conditions whose keys are not known exactly


class Monitoring:
    """Monitoring half of the Executor (see the module docstring)."""

    def _tick(self) -> None:
        if self.done:
            return
        if self.kb.version != self._known_version and not self._process_scheduled:
            if self._touched is not None and not self._applying:
                self._touched = None  # changed without telling us which keys
                self._external = True
            self._process_changes()
        now = self.clock.now()
        for r in list(self._running.values()):
            if r.rec.state != "running" or not getattr(r.executor, "polled", True):
                continue
            try:
                fb = r.executor.tick()  # type: ignore[union-attr]
            except Exception as exc:
                self._fail(r, f"executor {r.label} raised {type(exc).__name__} in tick(): {exc}")
                continue
            if fb is not None:
                self._feedback(r, fb)
            if r.rec.state != "running":
                continue
            if now - r.last_heard > self.heartbeat_timeout:
                self._fail(
                    r,
                    f"executor {r.label} stopped answering (no tick answer or report for {now - r.last_heard:.3g} s)",
                )

    def _on_kb_change(self, *args: Any, **kwargs: Any) -> None:
        """KB subscription callback (any thread): remember what changed, process on the clock."""
        if not self._applying:
            self._external = True
            keys = _changed_keys(args, kwargs)
            if keys is None:
                self._touched = None
            elif self._touched is not None:
                self._touched |= keys
        if not self._process_scheduled:
            self._process_scheduled = True
            self.clock.call_soon_threadsafe(self._process_changes)

    def _apply(self, changes: Any, writes: tuple) -> None:
        self._applying = True
        try:
            self.kb.apply_changes(changes)
        finally:
            self._applying = False
        self._note_own(writes)

    def _apply_values(self, facts: dict, fluents: dict) -> None:
        self._applying = True
        try:
            self.kb.set_values(facts, fluents)
        finally:
            self._applying = False
        self._note_own(tuple((k, v) for k, v in facts.items()) + tuple((k, None) for k in fluents))

    def _note_own(self, writes: tuple) -> None:
        if self._touched is not None:
            self._touched.update(k for k, _ in writes)
        if not self._process_scheduled:
            self._process_scheduled = True
            self.clock.call_soon_threadsafe(self._process_changes)

    def _process_changes(self) -> None:
        """Re-check what a KB change may have broken or enabled. Cost: the conditions whose
        keys were touched (all running ones only when the change did not say which)."""
        self._process_scheduled = False
        if self.done:
            return
        version = self.kb.version
        if version == self._known_version:
            self._touched = set()
            self._external = False
            return
        self._known_version = version
        touched, external = self._touched, self._external
        self._touched, self._external = set(), False
        st = self.kb.state
        if touched is None:
            ids = list(self._running) + list(self._held)
        else:
            ids_set: set[int] = set(self._watch.get(ANY, ()))
            for k in touched:
                w = self._watch.get(k)
                if w:
                    ids_set |= w
            ids = sorted(ids_set)
        for aid in ids:
            r = self._running.get(aid)
            if r is None:
                r = self._held.get(aid)  # executor done, end held: over all still applies
                if r is None or r.rec.state != HELD:
                    continue
            elif r.rec.state != "running":
                continue
            ov = r.ground.over_all
            if not self._holds(ov, r.rec.duration):
                where = "running" if r.rec.state == "running" else "its end was held"
                self._fail(
                    r,
                    f"over-all condition {self._explain(ov, st, r.rec.duration)} was violated while {where}",
                )
        for r in list(self._cond_wait.values()):
            if r.rec.state == "waiting" and self._start_blocker(r) is None:
                self._dispatch(r)
        if external and not self._halted and not self.done and self.replan_on_change:
            from plansys.executor.recovery import on_external_change

            on_external_change(self)

    def _holds(self, cond: Any, duration: float | None = None) -> bool:
        if cond is None:
            return True
        try:
            return bool(cond.holds(self.kb.state, duration))
        except Exception:
            return False

    @staticmethod
    def _explain(cond: Any, st: Any, duration: float | None = None) -> str:
        try:
            e = cond.explain(st, duration)
        except Exception as exc:
            return f"<cannot evaluate: {type(exc).__name__}: {exc}>"
        if e:
            return e
        text = getattr(cond, "text", None)
        return str(text() if callable(text) else (text or cond))


def _changed_keys(args: tuple, kwargs: dict) -> set | None:
    """Fact/fluent keys named by a KB change notification (a ProblemExpert
    ``ChangeRecord``), or None when unknown (then every running condition is re-checked)."""
    items = list(args) + list(kwargs.values())
    if not items:
        return None
    found: set = set()
    for a in items:
        if getattr(a, "instances_added", None) or getattr(a, "instances_removed", None):
            return None  # quantifiers may range over the changed objects
        parts = [getattr(a, n, None) for n in ("added_facts", "removed_facts", "fluents_changed")]
        if all(p is None for p in parts):
            return None
        for p in parts:
            if p:
                found.update(p.keys() if isinstance(p, dict) else p)
    return found
