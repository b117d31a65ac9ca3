"""The full-screen live monitor (textual): PlanSys2 4.0's four panels and an event log.

Panels: **Action execution** (each action's state, progress against its planned duration,
message), **Plan monitor** (a Gantt of planned vs actual start/end; replans marked
``R``), **Performers** (executors, their current action, state, last heard), **Knowledge**
(instances, facts, fluents, goal; recent changes highlighted: ``+`` added, ``-`` removed,
``=`` value changed), and the **event log**.

Why it never slows the run: this app runs in its own process (:mod:`plansys.monitor.viewer`),
fed by the executor side's batches (:mod:`plansys.monitor.feed`) through an
:class:`~plansys.monitor.inbox.Inbox`; it samples the inbox on a timer (20 Hz at most),
folds the frames into a :class:`~plansys.monitor.model.MonitorModel`, and redraws only what
changed, with work bounded by the screen, not by the plan (the Gantt and the action table
draw only the rows that fit).

Keys: ``q`` closes the view (a run still going goes on), ``c`` or Ctrl-C cancels the run.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

from rich.text import Text
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Grid
from textual.css.query import NoMatches
from textual.widget import Widget
from textual.widgets import Footer

from plansys.monitor.inbox import Inbox
from plansys.monitor.model import MonitorModel

__all__ = ["MonitorApp", "MAX_HZ"]

MAX_HZ = 20.0
_STYLE = {
    "planned": "dim",
    "waiting": "yellow",
    "dispatching": "cyan",
    "running": "bold cyan",
    "succeeded-pending-end": "magenta",
    "succeeded": "green",
    "failed": "bold red",
    "cancelled": "red",
    "dropped": "dim strike",
}


class Panel(Widget):
    """A fixed-size box showing one rich Text. ``show(text)`` repaints the box only: no
    layout pass (``Static.update`` re-lays out the screen, which costs ~30 ms here)."""

    DEFAULT_CSS = "Panel { height: 1fr; text-wrap: nowrap; text-overflow: ellipsis; }"

    def __init__(self, *, id: str, classes: str = "") -> None:  # noqa: A002 (textual's name)
        super().__init__(id=id, classes=classes)
        self._text: Text = Text()

    def show(self, text: Text | str) -> None:
        t = text if isinstance(text, Text) else Text(text)
        t.no_wrap, t.overflow = True, "ellipsis"  # one screen line per row, cut at the border
        self._text = t
        self.refresh()

    def render(self) -> Text:
        return self._text


def _bar(frac: float, width: int = 10) -> str:
    frac = max(0.0, min(1.0, frac))
    full = int(round(frac * width))
    return "█" * full + "░" * (width - full)


class MonitorApp(App):
    """See the module docstring. ``control(word)`` tells the executor's side what the user
    asked (``ready``, ``cancel``, ``quit``, ``shown``; see :mod:`plansys.monitor.wire`).
    ``parent_pid``: close when that process is gone (the view never outlives its run)."""

    TITLE = "plansys monitor"
    CSS = """
    Grid#panels { grid-size: 2 2; grid-columns: 1fr 1fr; grid-rows: 1fr 1fr; height: 1fr; }
    #status { height: 1; background: $boost; }
    .panel { border: round $accent; }
    #log { height: 9; border: round $accent; }
    """
    BINDINGS = [
        ("q", "close", "Close (the run goes on)"),
        ("c", "cancel_run", "Cancel run"),
        Binding("ctrl+c", "cancel_run", "Cancel run", show=False, priority=True),
    ]

    def __init__(
        self,
        inbox: Inbox,
        model: MonitorModel | None = None,
        control: Callable[[str], Any] | None = None,
        hz: float = MAX_HZ,
        cpu_budget: float = 0.05,
        parent_pid: int | None = None,
    ) -> None:
        super().__init__()
        self.inbox = inbox
        self.model = model if model is not None else MonitorModel()
        self.control = control
        self.parent_pid = parent_pid
        self.period = 1.0 / min(float(hz), MAX_HZ)
        self._drawn_version = -1
        self._drawn_kb = -1
        self.samples = 0
        self.cpu_budget = cpu_budget
        self.current_period = self.period
        self._status = ""
        self._shown = False
        self.sample_time = 0.0

    def _tell(self, word: str) -> None:
        if self.control is not None:
            try:
                self.control(word)
            except OSError:  # the executor's side is gone
                pass

    # ----------------------------------------------------------------- layout
    def compose(self) -> ComposeResult:
        yield Panel(id="status")
        with Grid(id="panels"):
            yield Panel(id="actions", classes="panel")
            yield Panel(id="gantt", classes="panel")
            yield Panel(id="performers", classes="panel")
            yield Panel(id="knowledge", classes="panel")
        yield Panel(id="log")
        yield Footer()

    def on_mount(self) -> None:
        self.query_one("#actions", Panel).border_title = "Action execution"
        self.query_one("#performers", Panel).border_title = "Performers"
        self.query_one("#gantt", Panel).border_title = "Plan monitor (planned ░ / actual █, R = replan)"
        self.query_one("#knowledge", Panel).border_title = "Knowledge"
        self.query_one("#log", Panel).border_title = "Events"
        self._cpu_mark = (time.thread_time(), time.perf_counter())
        self.sample()
        self.set_timer(self.period, self._tick)
        self.call_after_refresh(self._tell, "ready")

    # ----------------------------------------------------------------- sampling
    def _tick(self) -> None:
        """Sample, then schedule the next sample so the UI thread's CPU (sampling plus
        textual's repaint, measured with ``thread_time``) stays within ``cpu_budget`` of
        the wall time: 20 Hz when little changes, fewer frames while a fast run floods
        events, never more than 20 Hz."""
        if self.parent_pid is not None and os.getppid() != self.parent_pid:
            self.exit()  # the executor's process died: no orphan view
            return
        try:
            self.sample()
        except NoMatches:  # the screen is going away
            return
        cpu, wall = time.thread_time(), time.perf_counter()
        c0, w0 = self._cpu_mark
        self._cpu_mark = (cpu, wall)
        duty = (cpu - c0) / max(1e-6, wall - w0)
        if duty > self.cpu_budget:
            self.current_period = min(1.0, self.current_period * min(4.0, duty / self.cpu_budget))
        else:
            self.current_period = max(self.period, self.current_period * 0.8)
        self.set_timer(self.current_period, self._tick)

    def sample(self) -> None:
        """Fold what arrived and redraw what changed (called at most 20 times a second)."""
        t0 = time.perf_counter()
        self.samples += 1
        m = self.model
        inbox = self.inbox
        inbox.apply(m)
        if m.version != self._drawn_version:
            self._drawn_version = m.version
            self._draw_actions()
            self._draw_gantt()
            self._draw_performers()
            self._draw_log()
        if m.kb_version != self._drawn_kb:
            self._drawn_kb = m.kb_version
            self._draw_knowledge()
        counts = m.counts()
        summary = "  ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        status = f" {m.status}  |  t={m.now:.2f}s  |  {summary}  |  replans {len(m.replans)}"
        if inbox.ended and inbox.hold:
            status += "  |  q closes"
        if status != self._status:
            self._status = status
            self.query_one("#status", Panel).show(status)
        self.sample_time += time.perf_counter() - t0
        if inbox.closed:
            self.exit()  # the executor's side closed the stream or died: no orphan view
        elif inbox.ended and not self._shown:
            self._shown = True
            self.call_after_refresh(self._end_shown)

    def _end_shown(self) -> None:
        self._tell("shown")
        if not self.inbox.hold:  # one more frame period: the last picture reaches the terminal
            self.set_timer(self.period, self.exit)

    def _progress(self, row: Any) -> float:
        frac = row.progress
        if row.state in ("running", "succeeded-pending-end") and row.planned_duration:
            elapsed = max(0.0, self.model.now - (row.started or self.model.now))
            frac = max(frac, min(1.0, elapsed / row.planned_duration))
        return frac

    def _window(self, height: int) -> tuple[list, int]:
        """The rows that fit, around the first unfinished action (what is happening now)."""
        m = self.model
        n = len(m.order)
        i = m.first_unfinished()
        start = max(0, min(i - 2, n - height))
        keys = m.order[start : start + height]
        return [m.rows[k] for k in keys if k in m.rows], start

    def _draw_actions(self) -> None:
        """A text table of the rows that fit the panel: the cost is bounded by the screen,
        not by the plan (a DataTable of 1,000 rows costs ~1 ms per changed row)."""
        panel = self.query_one("#actions", Panel)
        width = max(40, (panel.size.width or 80) - 2)
        height = max(3, (panel.size.height or 12) - 3)
        rows, start = self._window(height)
        lab = max(12, min(48, width - 44))
        out = Text()
        out.append(f"{'#':>5} {'action':<{lab}} {'state':<12} {'progress':<22} message\n", style="bold")
        for r in rows:
            frac = self._progress(r)
            dur = f" /{r.planned_duration:.1f}s" if r.planned_duration is not None else ""
            rid = "-" if isinstance(r.id, tuple) else str(r.id)
            out.append(f"{rid:>5} {r.label[:lab]:<{lab}} ")
            out.append(f"{r.state[:12]:<12} ", style=_STYLE.get(r.state, ""))
            out.append(f"{_bar(frac)} {frac * 100:3.0f}%{dur:<7} {r.message[: max(0, width - lab - 44)]}\n")
        n = len(self.model.order)
        out.append(f"rows {start + 1}-{start + len(rows)} of {n}", style="dim")
        panel.show(out)

    def _draw_gantt(self) -> None:
        panel = self.query_one("#gantt", Panel)
        m = self.model
        width = max(20, (panel.size.width or 60) - 28)
        height = max(3, (panel.size.height or 12) - 3)
        rows, _ = self._window(height)
        horizon = max(m.horizon, m.now, 1e-9)
        scale = width / horizon
        out = Text()
        for r in rows:
            line = [" "] * width
            if r.planned_start is not None:
                a = int(r.planned_start * scale)
                b = max(a + 1, int((r.planned_start + (r.planned_duration or 0.0)) * scale))
                for i in range(max(0, a), min(width, b)):
                    line[i] = "░"
            if r.started is not None:
                end = r.finished if r.finished is not None else m.now
                a = int(r.started * scale)
                b = max(a + 1, int(end * scale))
                for i in range(max(0, a), min(width, b)):
                    line[i] = "█"
            for t in m.replans:
                i = int(t * scale)
                if 0 <= i < width:
                    line[i] = "R"
            out.append(f"{r.label[:26]:<26} ", style="bold" if r.state == "running" else "")
            out.append("".join(line) + "\n", style=_STYLE.get(r.state, ""))
        out.append(f"{'':26} 0{'':>{max(1, width - 12)}}{horizon:9.1f}s", style="dim")
        panel.show(out)

    def _draw_performers(self) -> None:
        panel = self.query_one("#performers", Panel)
        m = self.model
        out = Text()
        out.append(f"{'executor':<28} {'state':<8} {'heard':>10} {'done':>6}  action\n", style="bold")
        for p in list(m.performers.values())[: max(3, (panel.size.height or 12) - 3)]:
            heard = "-" if p.last_heard is None else f"{max(0.0, m.now - p.last_heard):.1f}s ago"
            out.append(f"{p.name[:28]:<28} ")
            out.append(f"{p.state:<8} ", style=_STYLE.get(p.state, ""))
            failed = f" ({p.failed} failed)" if p.failed else ""
            out.append(f"{heard:>10} {p.done:>6}  {p.action if p.state == 'running' else ''}{failed}\n")
        if not m.performers:
            out.append("(no action started yet)", style="dim")
        panel.show(out)

    def _draw_log(self) -> None:
        log = self.query_one("#log", Panel)
        n = max(1, (log.size.height or 9) - 2)
        log.show(Text("\n".join(list(self.model.log)[-n:]), no_wrap=True, overflow="ellipsis"))

    def _draw_knowledge(self) -> None:
        m = self.model
        panel = self.query_one("#knowledge", Panel)
        limit = max(6, (panel.size.height or 20) - 2)
        out = Text()
        out.append(f"Goal: {m.goal or '(none)'}\n", style="bold")
        out.append(
            f"Instances: {len(m.instances)}  Facts: {len(m.facts)}  Fluents: {len(m.fluents)}\n", style="dim"
        )
        names = ", ".join(
            f"{n} ({t if isinstance(t, str) else ' '.join(t)})" for n, t in list(m.instances.items())[:40]
        )
        out.append(f"{names}\n", style="cyan")
        recent = sorted(m.recent.items(), key=lambda kv: -kv[1][1])
        shown = 0
        for key, (mark, _) in recent:
            if shown >= limit // 2:
                break
            if mark == "=":
                k = key[1:]
                v = m.fluents.get(k)
                out.append(f"= ({' '.join(k)}) {'undefined' if v is None else f'{v:g}'}\n", style="yellow")
            else:
                out.append(f"{mark} ({' '.join(key)})\n", style="green" if mark == "+" else "red strike")
            shown += 1
        for key in sorted(m.facts):
            if shown >= limit:
                out.append(f"... {len(m.facts) + len(m.fluents)} facts and values in all\n", style="dim")
                break
            if key in m.recent:
                continue
            out.append(f"  ({' '.join(key)})\n")
            shown += 1
        else:
            for k, v in sorted(m.fluents.items()):
                if shown >= limit:
                    break
                if ("=", *k) not in m.recent:
                    out.append(f"  (= ({' '.join(k)}) {v:g})\n")
                    shown += 1
        panel.show(out)

    # ----------------------------------------------------------------- actions
    def action_cancel_run(self) -> None:
        if not self.inbox.ended:
            self._tell("cancel")

    def action_close(self) -> None:
        self._tell("quit")
        self.exit()
