"""Live terminal view of an execution (stderr, only when it is a TTY).

Why a redraw on events rather than a timer: the view costs nothing while nothing changes
and never slows the clock thread with periodic work. A plain ANSI cursor-up redraw (no
dependency); progress events are rate-limited to ``min_interval`` seconds.
"""

from __future__ import annotations

import sys
from typing import IO, Any

from plansys.executor.events import Event

__all__ = ["ProgressView"]

_MARK = {
    "waiting": " ",
    "dispatching": ">",
    "running": "*",
    "succeeded-pending-end": "~",
    "succeeded": "+",
    "failed": "!",
    "cancelled": "x",
}


class ProgressView:
    """Subscribe to an executor: ``ex.subscribe(ProgressView(ex))``. Disabled (does nothing)
    when ``stream`` is not a TTY unless ``force=True``."""

    def __init__(
        self, executor: Any, stream: IO[str] | None = None, force: bool = False, min_interval: float = 0.05
    ) -> None:
        self.ex = executor
        self.stream = stream or sys.stderr
        self.enabled = force or bool(getattr(self.stream, "isatty", lambda: False)())
        self.min_interval = min_interval
        self._last = -1e9
        self._lines = 0

    def render(self) -> str:
        rows = []
        for rec in self.ex.records:
            if rec.plan_revision != self.ex.revision:
                continue
            bar = "#" * int(round(rec.completion * 10))
            rows.append(
                f" [{_MARK.get(rec.state, '?')}] {rec.label:<48.48} {rec.state.value:<11} |{bar:<10}| {rec.message[:40]}"
            )
        head = f"plansys run  t={self.ex.clock.now():8.2f}s  replans={self.ex.replans}"
        return "\n".join([head, *rows])

    def __call__(self, ev: Event) -> None:
        if not self.enabled:
            return
        import time

        now = time.monotonic()
        if ev.event == "action_progress" and now - self._last < self.min_interval:
            return
        self._last = now
        text = self.render()
        out = self.stream
        if self._lines:
            out.write(f"\x1b[{self._lines}F\x1b[J")
        out.write(text + "\n")
        out.flush()
        self._lines = text.count("\n") + 1
