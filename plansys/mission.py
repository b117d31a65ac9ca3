"""One mission builder: what a mission is made of (:class:`MissionSpec`) and how it is set up
(:func:`build_mission`), for ``plansys run``, the shell's ``run``, the remote performer and
the study's experiments alike.

Why one place: every front-end runs the same steps, a clock, the performers of the plan's
actions (the dry-run performer or the installed ``plansys.executors`` plugins), the
embedded world of a ``plansys.worlds`` provider, and an :class:`~plansys.execution.engine.Executor`
with the mission's execution options. A front-end only turns its own input (argparse flags,
shell settings, a remote ``MissionInfo``) into a spec.

World providers (entry-point group ``plansys.worlds``, or :func:`register_world_provider`)
are called ``provider(domain_expert, problem_expert, clock, spec) -> skills | None``: None
when the problem is not theirs, else the object executors receive as ``context.skills``
(it may step its world on the clock). The first provider answering non-None wins. They read
the spec's world fields (``controller``, ``seed``, ``person_yaw``) and their own options in
``spec.world_options`` (e.g. navigation plugins chosen by name).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from plansys.errors import ConfigError, PlansysError

__all__ = [
    "MissionSpec",
    "Mission",
    "MissingExecutors",
    "build_mission",
    "mission_world",
    "register_world_provider",
    "WORLD_GROUP",
    "EXECUTOR_GROUP",
]

WORLD_GROUP = "plansys.worlds"
EXECUTOR_GROUP = "plansys.executors"

WorldProvider = Callable[[Any, Any, Any, "MissionSpec"], Any]
_PROVIDERS: list[WorldProvider] = []

# the spec's fields that describe the world (what travels to a remote performer's world)
_WORLD_FIELDS = ("controller", "seed", "person_yaw")


@dataclass(frozen=True)
class MissionSpec:
    """What a mission is made of, whoever asks for it (the boundary of the mission builder).

    Execution: ``mode`` ("event" | "timed"), ``max_replans``, ``start_wait`` (s an at-start
    condition may stay false), ``overrun_pct`` (None: no limit), ``time_limit`` (clock s,
    None: none), ``realtime`` (wall clock instead of simulated time). Performers:
    ``dry_run`` (every action waits its planned duration), ``fail_actions`` (``NAME[:N]``
    faults of the dry-run performer). Planning: ``planner``, ``planner_timeout``. The world:
    ``world`` (False: build none), ``controller``, ``seed``, ``person_yaw`` and the
    providers' own ``world_options``. Persistence: ``journal`` (a file: every change is
    journaled before it takes effect, :mod:`plansys.journal`) and ``journal_sync``
    ("normal" | "full": survive a process kill | also a power cut). Service: ``serve`` (a
    Zenoh endpoint where shells and monitors attach, :mod:`plansys.service`) and
    ``serve_writes`` (without a fleet: take their commands). Raises :class:`ConfigError`
    (naming the command-line option) on a value no mission can use."""

    mode: str = "event"
    max_replans: int = 0
    start_wait: float = 5.0
    overrun_pct: float | None = None
    time_limit: float | None = None
    realtime: bool = False
    dry_run: bool = False
    fail_actions: tuple[str, ...] = ()
    planner: str = "auto"
    planner_timeout: float = 10.0
    world: bool = True
    controller: str | None = None
    seed: int = 0
    person_yaw: float | None = None
    world_options: Mapping[str, Any] = field(default_factory=dict)
    journal: str | None = None
    journal_sync: str = "normal"
    serve: str | None = None
    serve_writes: bool = False

    def __post_init__(self) -> None:
        if self.mode not in ("event", "timed"):
            raise ConfigError(f"--mode must be 'event' or 'timed', not {self.mode!r}")
        _at_least("--max-replans", self.max_replans, integer=True)
        _at_least("--start-wait", self.start_wait, unit=" seconds")
        if self.overrun_pct is not None:
            _at_least("--overrun-pct", self.overrun_pct)
        if self.time_limit is not None:
            _at_least("--time-limit", self.time_limit, unit=" seconds")
        if not (isinstance(self.planner_timeout, (int, float)) and self.planner_timeout > 0):
            raise ConfigError(f"--timeout must be a positive number of seconds, not {self.planner_timeout}")
        if self.fail_actions and not self.dry_run:
            raise ConfigError("--fail-action injects faults into the dry-run performer; add --dry-run")
        if self.controller is not None and not isinstance(self.controller, str):
            raise ConfigError(f"--controller must be a name, not {self.controller!r}")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool):
            raise ConfigError(f"--seed must be an integer, not {self.seed!r}")
        if self.person_yaw is not None and not _finite(self.person_yaw):
            raise ConfigError(f"--person-yaw must be a number of radians, not {self.person_yaw!r}")
        if not isinstance(self.world_options, Mapping) or not all(
            isinstance(k, str) for k in self.world_options
        ):
            raise ConfigError(f"world options must map names to values, not {self.world_options!r}")
        if self.journal is not None and (not isinstance(self.journal, str) or not self.journal):
            raise ConfigError(f"--journal must be a file name, not {self.journal!r}")
        if self.journal_sync not in ("normal", "full"):
            raise ConfigError(f"--journal-sync must be 'normal' or 'full', not {self.journal_sync!r}")
        if self.serve is not None and (not isinstance(self.serve, str) or "/" not in self.serve):
            raise ConfigError(
                f"--serve must be a Zenoh endpoint such as tcp/127.0.0.1:7450, not {self.serve!r}"
            )
        if self.serve_writes and self.serve is None:
            raise ConfigError("--serve-writes lets attached shells change the mission; add --serve EP")
        object.__setattr__(self, "fail_actions", tuple(self.fail_actions))
        object.__setattr__(self, "world_options", dict(self.world_options))

    def world_dict(self) -> dict[str, Any]:
        """The world's part of the spec as plain data (a remote performer's world is built
        from it: :meth:`from_world_dict`)."""
        return {**{k: getattr(self, k) for k in _WORLD_FIELDS}, **self.world_options}

    @classmethod
    def from_world_dict(cls, data: Mapping[str, Any], **execution: Any) -> MissionSpec:
        """The spec of a world described by :meth:`world_dict` (e.g. from another process:
        anything not a known world field goes to ``world_options``). Raises
        :class:`ConfigError` on a malformed description."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"a world description maps names to values, not {type(data).__name__}")
        known = {k: data[k] for k in _WORLD_FIELDS if k in data and data[k] is not None}
        extra = {k: v for k, v in data.items() if k not in _WORLD_FIELDS}
        if (
            "person_yaw" in known
            and isinstance(known["person_yaw"], int)
            and not isinstance(known["person_yaw"], bool)
        ):
            known["person_yaw"] = float(known["person_yaw"])
        return cls(**execution, **known, world_options=extra)

    def replace(self, **changes: Any) -> MissionSpec:
        """A copy with ``changes`` (checked like a new spec)."""
        now = {f.name: getattr(self, f.name) for f in fields(self)}
        return MissionSpec(**{**now, **changes})


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _at_least(flag: str, value: Any, integer: bool = False, unit: str = "") -> None:
    """``value`` must be a number >= 0 (an int with ``integer``), else :class:`ConfigError`."""
    ok = isinstance(value, int) if integer else _finite(value)
    if not ok or isinstance(value, bool) or not value >= 0:
        raise ConfigError(f"{flag} must be >= 0{unit}, not {value}")


class MissingExecutors(PlansysError):
    """Some of the plan's actions have no executor (nothing started)."""

    def __init__(self, missing: Sequence[str], hint: str) -> None:
        self.missing = list(missing)
        super().__init__(
            "no action executor for " + ", ".join(self.missing) + f" (install a plugin in entry-point group "
            f"'{EXECUTOR_GROUP}', or {hint})"
        )


@dataclass
class Mission:
    """A mission ready to run: its knowledge (``de``, ``pe``), ``clock``, the executor
    ``registry``, the ``world`` executors get as ``context.skills`` (None: none), its
    ``journal`` (a :class:`~plansys.journal.recorder.MissionJournal`; None: none) and its
    ``service`` (a :class:`~plansys.service.server.MissionService`; None: not served)."""

    spec: MissionSpec
    de: Any
    pe: Any
    clock: Any
    registry: Any
    world: Any = None
    journal: Any = None
    service: Any = None

    def executor(self, plan: Any = None, planner: Any = None, **options: Any) -> Any:
        """An :class:`~plansys.execution.engine.Executor` of ``plan`` (None: ``planner``
        plans first) with the spec's execution options; ``options`` add others (e.g.
        ``tick_period``)."""
        from plansys.execution import Executor

        spec = self.spec
        if self.journal is not None and "journal" not in options:
            options["journal"] = self.journal.execution(
                mode=spec.mode, max_replans=spec.max_replans, rollback=options.get("rollback", True)
            )
        ex = Executor(
            self.de,
            self.pe,
            plan,
            self.registry,
            self.clock,
            planner,
            mode=spec.mode,
            max_replans=spec.max_replans,
            start_wait=spec.start_wait,
            overrun_pct=spec.overrun_pct,
            skills=self.world,
            **options,
        )
        if self.service is not None:
            self.service.watch(ex)
        return ex

    def report(self, succeeded: bool, plot: str | None = None) -> dict | None:
        """The world's trial metrics (worlds with ``report()``; None without), and with
        ``plot`` its picture written there (worlds with ``plot()``)."""
        world = self.world
        if world is None or not callable(getattr(world, "report", None)):
            return None
        metrics = world.report(succeeded)
        if plot:
            world.plot(plot, succeeded)
        return metrics

    def end(self, result: Any = None, message: str = "", wait: bool = True) -> None:
        """The mission is over (``result``: the last ExecutionResult; None: it never ran):
        its journal, if any, records the end and is closed (``wait=False``: the end is
        committed here, the file tidied in the background while the process goes on);
        its service, if any, stops."""
        journal, self.journal = self.journal, None
        try:
            if journal is not None:
                status = "failed" if result is None else result.status
                journal.end(status, message or ("" if result is None else result.message))
        finally:
            if journal is not None:
                journal.close(wait)
            self.close()

    def close(self) -> None:
        """Stop the service and close the journal without recording an end (an interrupted
        mission: ``plansys resume`` continues it)."""
        service, self.service = self.service, None
        if service is not None:
            service.close()
        journal, self.journal = self.journal, None
        if journal is not None:
            journal.close()


def register_world_provider(provider: WorldProvider) -> None:
    """Add a world provider in this process (see the module docstring); idempotent."""
    if provider not in _PROVIDERS:
        _PROVIDERS.append(provider)


def mission_world(spec: MissionSpec, de: Any, pe: Any, clock: Any) -> Any:
    """The world the first provider builds for this mission (registered ones first, then
    the ``plansys.worlds`` entry points), with its trial report started; None when none
    claims it or ``spec.world`` is False."""
    if not spec.world:
        return None
    from plansys.plugins import load_entry_points

    for provider in [*_PROVIDERS, *load_entry_points(WORLD_GROUP).values()]:
        world = provider(de, pe, clock, spec)  # type: ignore[operator]
        if world is not None:
            if callable(getattr(world, "start_report", None)):
                world.start_report()
            return world
    return None


def performers(spec: MissionSpec, plan: Any = None, hint: str = "use --dry-run") -> Any:
    """The executor registry of a mission: the dry-run performer (with the spec's faults),
    else the installed ``plansys.executors`` plugins. With a ``plan``: raises
    :class:`MissingExecutors` (``hint`` says what else to do) naming every action none performs."""
    from plansys.execution import ExecutorRegistry
    from plansys.execution.dryrun import dry_run_registry, parse_fail_spec

    if spec.dry_run:
        return dry_run_registry(parse_fail_spec(spec.fail_actions))
    registry = ExecutorRegistry()
    registry.load_entry_points()
    if plan is not None:
        missing = registry.missing((it.name, tuple(it.args)) for it in plan.items)
        if missing:
            raise MissingExecutors(missing, hint)
    return registry


def build_mission(
    spec: MissionSpec,
    de: Any,
    pe: Any,
    plan: Any = None,
    *,
    clock: Any = None,
    registry: Any = None,
    world: Any = None,
    hint: str = "use --dry-run",
    journal: Any = None,
    session_settings: Any = None,
    journal_file: Any = None,
    world_state: dict | None = None,
) -> Mission:
    """Set up a mission over the knowledge base ``de`` / ``pe``: ``clock`` (default a
    RealClock with ``spec.realtime``, else a SimClock), ``registry`` (default
    :func:`performers`, which refuses a ``plan`` with actions nobody performs), ``world``
    (default :func:`mission_world`; none in a dry run), ``journal`` (default: a new one at
    ``spec.journal`` when set, which records the domain, the problem and the spec first;
    ``plansys resume`` passes the one it continues), and with ``spec.serve`` a service
    listening there (``session_settings``: the Zenoh identity, a
    :class:`~plansys.remote.session.SessionSettings` with ``--fleet``, ``--insecure``...).
    ``journal_file``: the new journal's file, already being made
    (:class:`~plansys.journal.store.NewJournal`). ``world_state``: a journaled state of the
    world (``plansys resume``), which a world with ``restore_journal_state`` is put back in
    before the journal first records it (so the resumed session records no state that was
    never the world's).
    Raises :class:`MissingExecutors`, a :class:`~plansys.journal.store.JournalError`, or what
    a world provider or the service raises (e.g. :class:`ConfigError`)."""
    from plansys.execution.clock import RealClock, SimClock

    if clock is None:
        clock = RealClock() if spec.realtime else SimClock()
    if registry is None:
        registry = performers(spec, plan, hint)
    if journal is None and spec.journal is not None:
        from plansys.journal.recorder import open_journal

        journal = open_journal(spec.journal, de, pe, spec, clock, spec.journal_sync, journal_file)
    if world is None and not spec.dry_run:
        try:
            world = mission_world(spec, de, pe, clock)
        except BaseException:
            if journal is not None and spec.journal is not None:
                journal.close()
            raise
    restored = bool(world_state) and callable(getattr(world, "restore_journal_state", None))
    if restored:
        world.restore_journal_state(world_state)
    if journal is not None and callable(getattr(world, "journal_state", None)):
        journal.watch_world(world, restored=restored)
    mission = Mission(spec, de, pe, clock, registry, world, journal)
    if spec.serve is not None:
        try:
            mission.service = serve_mission(mission, session_settings)
        except BaseException:
            mission.close()
            raise
    return mission


def serve_mission(mission: Mission, settings: Any = None) -> Any:
    """A :class:`~plansys.service.server.MissionService` of ``mission`` listening on
    ``mission.spec.serve`` (``settings``: the identity and rules of the session)."""
    from dataclasses import replace

    from plansys.remote.session import SessionSettings
    from plansys.service.host import RunHost
    from plansys.service.server import MissionService

    base = settings if settings is not None else SessionSettings()
    listen = replace(base, listen=[mission.spec.serve], connect=list(base.connect), mode="peer")
    return MissionService(
        RunHost(mission.de, mission.pe, mission.clock, mission.world),
        listen,
        writes=mission.spec.serve_writes,
    )
