"""Generic entry-point discovery for every plugin group of plansys.

Why one loader at the bottom layer: action executors (``plansys.executors``), skills
(``plansys.skills``), world providers and the navigation plugins (``plansys.controllers``,
``plansys.dwb_critics``, ``plansys.costmap_layers``) fail the same ways (missing module,
missing attribute, import-time crash); one loader gives one kind of error, a
:class:`~plansys.errors.PluginError` naming the broken plugin and its target. It imports
only the standard library and :mod:`plansys.errors`, so the navigation skill may use it.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from importlib import metadata

from plansys.errors import PluginError

__all__ = ["load_entry_points", "entry_point_names", "cached_entry_points"]

_DISCOVERED: dict[tuple[str, tuple[str, ...]], list[metadata.EntryPoint]] = {}


def _entry_points(group: str) -> list[metadata.EntryPoint]:
    return sorted(metadata.entry_points(group=group), key=lambda ep: ep.name)


def cached_entry_points(group: str) -> list[metadata.EntryPoint]:
    """The entry points of ``group`` sorted by name, discovered once per ``sys.path`` (a new
    path entry rescans; a distribution installed into an existing entry is not seen).

    Why: a discovery scans every installed distribution (~15 ms); a process that builds one
    registry per simulated trial (the study's experiments) would pay it thousands of times.
    Pass the result as ``entry_points`` to :func:`load_entry_points`.
    """
    key = (group, tuple(sys.path))
    found = _DISCOVERED.get(key)
    if found is None:
        found = _DISCOVERED[key] = _entry_points(group)
    return list(found)


def entry_point_names(group: str) -> list[str]:
    """Names registered in ``group`` without importing anything."""
    return [ep.name for ep in _entry_points(group)]


def load_entry_points(
    group: str,
    *,
    names: list[str] | None = None,
    check: Callable[[str, object], str | None] | None = None,
    entry_points: list | None = None,
) -> dict[str, object]:
    """Import every entry point of ``group`` (or only ``names``) and return name -> object.

    ``check(name, obj)`` may return an error text to reject a loaded object (e.g. "not an
    ActionExecutor subclass"). Any failure raises :class:`PluginError` naming the plugin,
    its ``module:attr`` target and the cause. ``entry_points`` replaces discovery (tests).
    """
    eps = list(entry_points) if entry_points is not None else _entry_points(group)
    wanted = set(names) if names is not None else None
    found: dict[str, object] = {}
    for ep in eps:
        if wanted is not None and ep.name not in wanted:
            continue
        target = getattr(ep, "value", "?")
        try:
            obj = ep.load()
        except ModuleNotFoundError as exc:
            raise PluginError(
                f"plugin {ep.name!r} of group {group!r} ({target}) cannot be loaded: module {exc.name!r} not found"
            ) from None
        except AttributeError as exc:
            raise PluginError(
                f"plugin {ep.name!r} of group {group!r} ({target}) cannot be loaded: {exc}"
            ) from None
        except Exception as exc:  # import-time crash inside the plugin
            raise PluginError(
                f"plugin {ep.name!r} of group {group!r} ({target}) failed while importing: {type(exc).__name__}: {exc}"
            ) from None
        if check is not None:
            problem = check(ep.name, obj)
            if problem:
                raise PluginError(f"plugin {ep.name!r} of group {group!r} ({target}) is malformed: {problem}")
        found[ep.name] = obj
    if wanted is not None:
        missing = sorted(wanted - set(found))
        if missing:
            raise PluginError(
                f"no plugin named {', '.join(missing)} in group {group!r}; known: {', '.join(ep.name for ep in eps) or 'none'}"
            )
    return found
