"""plansys.monitor: the live full-screen view of an execution (``plansys run --monitor``,
``monitor`` in the shell), PlanSys2 4.0's TUI panels on the executor's events.

Public API::

    from plansys.monitor import monitor_run, EventBuffer, MonitorModel
    result = monitor_run(executor, problem_expert, plan)   # blocks until the user closes it

:mod:`~plansys.monitor.model` (buffer + fold, no UI, standard library only) and
:mod:`~plansys.monitor.app` (textual, imported only when a monitor opens).
"""

from __future__ import annotations

from typing import Any

from plansys._lazy import lazy_getattr

_WHERE = {
    "EventBuffer": "model",
    "MonitorModel": "model",
    "ActionRow": "model",
    "MonitorApp": "app",
    "run_with_monitor": "app",
    "show_monitor": "app",
}

__all__ = sorted([*_WHERE, "monitor_run"])

__getattr__ = lazy_getattr(__name__, _WHERE, globals())


def monitor_run(executor: Any, problem_expert: Any, plan: Any = None, timeout: float | None = None) -> Any:
    """Run ``executor`` with the monitor on screen; returns the ExecutionResult."""
    from plansys.monitor.app import run_with_monitor
    from plansys.monitor.model import EventBuffer

    events = EventBuffer()
    executor.subscribe(events.push)
    return run_with_monitor(executor, events, problem_expert, plan=plan, timeout=timeout)
