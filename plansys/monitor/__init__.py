"""plansys.monitor: the live full-screen view of an execution (``plansys run --monitor``,
``monitor`` in the shell), PlanSys2 4.0's TUI panels on the executor's events.

Public API::

    from plansys.monitor import monitor_run, show_monitor
    result = monitor_run(executor, problem_expert, plan)   # the view in its own process

The view runs in its own process (:mod:`~plansys.monitor.viewer`, textual) so it never
holds the executor's GIL; the executor's side (:mod:`~plansys.monitor.feed`) appends each
event to a list and a sender thread ships batches at most 20 times a second
(:mod:`~plansys.monitor.wire`). :mod:`~plansys.monitor.model` (the fold, no UI) and
:mod:`~plansys.monitor.inbox` (frames -> model) are standard library only;
:mod:`~plansys.monitor.app` (textual) is imported only by the UI process and tests.
"""

from __future__ import annotations

from plansys._lazy import lazy_getattr

_WHERE = {
    "MonitorModel": "model",
    "ActionRow": "model",
    "MonitorFeed": "feed",
    "KbSampler": "feed",
    "Inbox": "inbox",
    "local_link": "inbox",
    "MonitorApp": "app",
    "MonitorProcess": "launch",
    "monitor_run": "launch",
    "show_monitor": "launch",
}

__all__ = sorted(_WHERE)

__getattr__ = lazy_getattr(__name__, _WHERE, globals())
