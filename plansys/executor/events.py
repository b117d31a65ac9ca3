"""The executor's event stream: one small record per thing that happened.

Why plain dataclasses and synchronous callbacks: events are produced on the clock thread in
the hot path (one per state change of an action); subscribers (JSON-lines log, progress view,
tests' :class:`~plansys.executor.log.ExecutionLog`) must see them in order and cheaply.
A subscriber that raises is unsubscribed and reported on stderr once; it never stops the engine.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["Event", "EventBus", "EVENT_NAMES"]

EVENT_NAMES = (
    "plan_accepted",
    "action_waiting",
    "action_started",
    "action_progress",
    "action_held",
    "action_succeeded",
    "action_failed",
    "action_cancelled",
    "replan",
    "finished",
)


@dataclass(slots=True)
class Event:
    t: float
    event: str
    action_id: int | None = None
    name: str | None = None
    args: tuple[str, ...] = ()
    message: str = ""
    data: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        return " ".join((self.name or "", *self.args)).strip()

    def to_dict(self) -> dict:
        d = {
            "t": round(self.t, 6),
            "event": self.event,
            "action_id": self.action_id,
            "name": self.name,
            "args": list(self.args),
            "message": self.message,
        }
        if self.data:
            d.update(self.data)
        return d


class EventBus:
    def __init__(self) -> None:
        self._subs: list[Callable[[Event], None]] = []

    def subscribe(self, callback: Callable[[Event], None]) -> Callable[[], None]:
        self._subs.append(callback)

        def unsubscribe() -> None:
            if callback in self._subs:
                self._subs.remove(callback)

        return unsubscribe

    def emit(self, ev: Event) -> None:
        for cb in list(self._subs):
            try:
                cb(ev)
            except Exception as exc:  # a broken observer must not stop execution
                print(
                    f"plansys: event subscriber {cb!r} raised {type(exc).__name__}: {exc}; unsubscribed",
                    file=sys.stderr,
                )
                if cb in self._subs:
                    self._subs.remove(cb)
