"""The dispatcher: runs a plan's execution graph on a clock, checks every condition, replans.

Per action (the PDDL semantics, checked with the team's evaluator, never by a second one)::

    waiting --deps done--> [timed: planned offset] --at-start holds--> dispatching
      (at-start effects applied in one KB transaction; over-all must hold right after)
    dispatching --executor.start--> running
      (over-all re-checked when the KB version changes, only for the conditions whose keys
       the change touched; executor ticked every ``tick_period``; heartbeat and overrun
       limits enforced)
    running --executor reports success--> at-end checked --> at-end effects --> succeeded
    running --executor reports success, but the plan puts another happening first-->
        succeeded-pending-end (over-all still watched) --that happening occurred--> at-end ... succeeded
    any step --problem--> failed (message names the literal or the executor's fault)

Temporal constraints (:mod:`plansys.executor.stn`): when the plan is installed, its simple
temporal network (durations from the domain, the graph's orderings, required concurrency and,
in timed mode, the planned times and gaps) is checked for consistency. A contradiction
rejects the plan up front and names the actions and constraints involved. At run time
every start waits for its predecessors. In timed mode it also waits for the lower bound
propagated from the observed times (never before its planned time, keeping the planned gap
after each predecessor). Durations are contingent: executors decide when the work is done.
The upper bounds the engine controls are enforced in both modes. An action's *end* must not
come before a happening the plan puts first. The classic case: B needs over all a fact that
A adds at start and deletes at end, so B must end before A ends. When A's executor reports
completion too early, A is held in ``succeeded-pending-end`` (event ``action_held``) and its
at-end effects are applied as soon as B has ended. If the awaited action fails, or the
execution stops or replans, the held end is applied then: its executor is done. Its over-all
condition is monitored while it is held.

An at-start condition that does not hold is re-checked on every KB change for at most
``start_wait`` seconds, then the action fails naming the unmet literal (PlanSys2 waits
forever). Nothing an executor does (raise, return garbage, stop answering) stops the engine.

Failure handling (:mod:`plansys.executor.recovery`): the failed action's at-start effects
are rolled back (or the executor's reported facts are written), running actions are
cancelled (``on_failure="cancel"``) or allowed to finish (``"keep"``), and the planner is
asked for a new plan from the knowledge base, up to ``max_replans`` times. An external KB
change that invalidates the remaining plan triggers the same replanning.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from plansys.errors import PlansysError
from plansys.executor.api import ActionContext, ActionExecutor, Feedback, Status
from plansys.executor.clock import Clock, SimClock, TimerHandle
from plansys.executor.events import Event, EventBus
from plansys.executor.graph import ActionSpec, ExecutionGraph, PlanRejected, build_graph
from plansys.executor.kb import KB, Footprint, duration_bounds, footprint, prior_values
from plansys.executor.monitor import ANY as _ANY
from plansys.executor.monitor import Monitoring
from plansys.executor.registry import ExecutorRegistry
from plansys.executor.stn import DEFAULT_EPSILON, STN, build_stn

__all__ = ["Executor", "ExecutionResult", "ActionRecord", "ActionState"]


class ActionState:
    WAITING = "waiting"
    DISPATCHING = "dispatching"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"
    HELD = "succeeded-pending-end"
    """The executor reported success, but the action's end (at-end condition and effects)
    is held until the happenings it must follow have happened (required concurrency)."""
    TERMINAL = frozenset({"succeeded", "failed", "cancelled"})


@dataclass(slots=True)
class ActionRecord:
    """What happened to one plan action (kept across replans)."""

    id: int
    name: str
    args: tuple[str, ...]
    planned_start: float
    duration: float
    state: str = ActionState.WAITING
    started: float | None = None
    finished: float | None = None
    completion: float = 0.0
    message: str = ""
    executor: str = ""
    plan_revision: int = 0
    executor_done: float | None = None
    """When the executor reported success, if the engine then held the action's end."""

    @property
    def label(self) -> str:
        return " ".join((self.name, *self.args))

    def to_dict(self) -> dict:
        r = lambda x: None if x is None else round(x, 6)  # noqa: E731
        return {
            "id": self.id,
            "name": self.name,
            "args": list(self.args),
            "state": self.state,
            "planned_start": r(self.planned_start),
            "duration": r(self.duration),
            "started": r(self.started),
            "finished": r(self.finished),
            "message": self.message,
            **({} if self.executor_done is None else {"executor_done": r(self.executor_done)}),
        }


@dataclass
class ExecutionResult:
    status: str  # "succeeded" | "failed" | "cancelled"
    replans: int
    makespan: float
    actions: list[ActionRecord] = field(default_factory=list)
    message: str = ""

    @property
    def succeeded(self) -> bool:
        return self.status == "succeeded"

    def to_json_dict(self) -> dict:
        return {
            "status": self.status,
            "replans": self.replans,
            "makespan": round(self.makespan, 6),
            "message": self.message,
            "actions": [a.to_dict() for a in self.actions],
        }


class _Run:
    """Runtime bookkeeping of one action of the current plan (plain slots: hot path)."""

    __slots__ = (
        "i",
        "rec",
        "spec",
        "ground",
        "fp",
        "deps_left",
        "executor",
        "label",
        "timer",
        "last_heard",
        "applied_start",
        "prior",
        "cancel_sent",
        "ready",
    )

    def __init__(self, i: int, rec: ActionRecord, spec: ActionSpec, ground: Any, fp: Footprint) -> None:
        self.i = i
        self.rec = rec
        self.spec = spec
        self.ground = ground
        self.fp = fp
        self.deps_left = 0
        self.executor: ActionExecutor | None = None
        self.label = ""
        self.timer: TimerHandle | None = None
        self.last_heard = 0.0
        self.applied_start = False
        self.prior: tuple[dict, dict] = ({}, {})
        self.cancel_sent = False
        self.ready = False


class Executor(Monitoring):
    """Execute a plan against a knowledge base. See the package docstring for the API."""

    def __init__(
        self,
        domain_expert: Any,
        problem_expert: Any,
        plan: Any = None,
        registry: ExecutorRegistry | None = None,
        clock: Clock | None = None,
        planner: Any = None,
        *,
        mode: str = "event",
        max_replans: int = 0,
        start_wait: float = 5.0,
        overrun_pct: float | None = None,
        tick_period: float = 0.1,
        heartbeat_timeout: float = 10.0,
        on_failure: str = "cancel",
        skills: Any = None,
        replan_on_change: bool = True,
        rollback: bool = True,
        epsilon: float = DEFAULT_EPSILON,
    ) -> None:
        if mode not in ("event", "timed"):
            raise PlansysError(f"unknown dispatch mode {mode!r}; use 'event' or 'timed'")
        if on_failure not in ("cancel", "keep"):
            raise PlansysError(f"unknown failure policy {on_failure!r}; use 'cancel' or 'keep'")
        self.de = domain_expert
        self.pe = problem_expert
        self.kb = KB(problem_expert)
        self.plan = plan
        self.registry = registry if registry is not None else ExecutorRegistry()
        self.clock = clock if clock is not None else SimClock()
        self.planner = planner
        self.mode = mode
        self.max_replans = int(max_replans)
        self.start_wait = float(start_wait)
        self.overrun_pct = overrun_pct
        self.tick_period = float(tick_period)
        self.heartbeat_timeout = float(heartbeat_timeout)
        self.on_failure = on_failure
        self.skills = skills
        self.replan_on_change = replan_on_change
        self.rollback = rollback
        self.epsilon = float(epsilon)

        self.bus = EventBus()
        self.records: list[ActionRecord] = []
        self.replans = 0
        self.graph: ExecutionGraph | None = None
        self.stn: STN | None = None
        self.result: ExecutionResult | None = None
        self.done = False
        self._runs: list[_Run] = []
        self._by_id: dict[int, _Run] = {}
        self._running: dict[int, _Run] = {}
        self._cond_wait: dict[int, _Run] = {}
        self._held: dict[int, _Run] = {}  # succeeded-pending-end
        self._hold_on: dict[int, list[_Run]] = {}  # happening (2i / 2i+1) -> held runs waiting for it
        self._watch: dict[tuple, set[int]] = {}
        self._started_at: dict[int, float] = {}
        self._ended_at: dict[int, float] = {}
        self._next_id = 0
        self._revision = 0
        self._t0 = 0.0
        self._plan_t0 = 0.0
        self._halted = False
        self._halt_reason = ""
        self._tick_handle: TimerHandle | None = None
        self._started = False
        self._polled = 0  # running executors that want tick()
        self._unfinished = 0  # runs of the current plan not yet succeeded
        self._unsub: Callable[[], None] = lambda: None
        self._applying = False
        self._known_version = -1
        self._touched: set | None = set()
        self._external = False
        self._process_scheduled = False
        self._ground_cache: dict[tuple, Any] = {}
        try:
            self._derived = frozenset(domain_expert.derived_predicates())
        except Exception:
            self._derived = frozenset()

    # ------------------------------------------------------------------ public API
    def subscribe(self, callback: Callable[[Event], None]) -> Callable[[], None]:
        """Receive every :class:`~plansys.executor.events.Event`; returns an unsubscribe."""
        return self.bus.subscribe(callback)

    def start(self) -> None:
        """Validate and accept the plan (raises :class:`PlanRejected` before anything runs),
        then schedule everything on the clock. Drive it with ``clock.run_until``."""
        if self._started or self.done:
            raise PlansysError("executor already started")
        self._started = True
        self._t0 = self.clock.now()
        plan = self.plan
        if plan is None:
            if self.planner is None:
                raise PlansysError("Executor needs a plan or a planner")
            plan = self._solve("initial plan")
            if plan is None:
                # not a user error in the plan: the execution simply fails, with the reason
                why = (
                    getattr(self, "_last_planner_error", "")
                    or "the planner found no plan for the current knowledge base"
                )
                self._finish("failed", f"no initial plan: {why}")
                return
        self._install(plan)  # may raise PlanRejected: nothing has started yet
        self._unsub = self.kb.subscribe(self._on_kb_change)
        self._known_version = self.kb.version
        self._schedule_timed_literals()
        self._start_ready()

    def _volatile(self) -> frozenset:
        tl = getattr(self.pe, "timed_literals", None)
        if not callable(tl):
            return frozenset()
        keys: set = set()
        for _, ch in tl():
            keys |= set(ch.adds) | set(ch.deletes)
        return frozenset(keys)

    def _schedule_timed_literals(self) -> None:
        """Timed initial literals of the problem happen at their time after the start."""
        tl = getattr(self.pe, "timed_literals", None)
        if not callable(tl):
            return
        for t, changes in tl():

            def fire(ch=changes) -> None:
                if not self.done:
                    keys = (
                        tuple((k, True) for k in ch.adds)
                        + tuple((k, False) for k in ch.deletes)
                        + tuple((k, None) for k in ch.fluents)
                    )
                    self._apply(ch, keys)

            self.clock.call_at(self._t0 + float(t), fire)

    def run(self, timeout: float | None = None) -> ExecutionResult:
        """``start()`` and run the clock until the execution ends (or ``timeout`` clock
        seconds pass: then everything is cancelled)."""
        self.start()
        self.clock.run_until(lambda: self.done, timeout=timeout)
        if not self.done:
            self.cancel("timed out" if timeout is not None else "clock ran out of work")
        assert self.result is not None
        return self.result

    def cancel(self, reason: str = "cancelled by the user") -> None:
        """Cancel every running action (each executor's ``cancel()`` exactly once) and end
        the execution with status ``cancelled``."""
        if self.done:
            return
        self._cancel_all(reason)
        self._finish("cancelled", reason)

    def cancel_threadsafe(self, reason: str = "cancelled by the user") -> None:
        """``cancel`` from any thread (runs on the clock thread)."""
        self.clock.call_soon_threadsafe(lambda: self.cancel(reason))

    # ------------------------------------------------------------------ plan install
    def _ground(self, name: str, args: tuple[str, ...]) -> Any:
        key = (name, args)
        g = self._ground_cache.get(key)
        if g is None:
            grounder = getattr(self.pe, "ground", None) or self.de.ground
            g = grounder(name, list(args))
            self._ground_cache[key] = g
        return g

    def _install(self, plan: Any) -> None:
        if hasattr(plan, "status") and hasattr(plan, "plan"):  # a PlanResult
            if plan.plan is None:
                raise PlanRejected(
                    f"no plan to execute: the planner said {plan.status}: {getattr(plan, 'message', '')}"
                )
            plan = plan.plan
        items = list(getattr(plan, "items", plan))
        items.sort(key=lambda it: it.start)
        specs: list[ActionSpec] = []
        grounds: list[Any] = []
        fps: list[Footprint] = []
        for i, it in enumerate(items):
            name, args = it.name.lower(), tuple(a.lower() for a in it.args)
            try:
                g = self._ground(name, args)
            except PlansysError as exc:
                raise PlanRejected(
                    f"plan rejected: action {i} ({' '.join((name, *args))}): {exc.message}"
                ) from None
            except Exception as exc:
                raise PlanRejected(
                    f"plan rejected: action {i} ({' '.join((name, *args))}) cannot be grounded: {type(exc).__name__}: {exc}"
                ) from None
            fp = footprint(g, self._derived)
            specs.append(
                ActionSpec(
                    i,
                    name,
                    args,
                    float(it.start),
                    float(it.duration),
                    fp.reads_start,
                    fp.reads_overall,
                    fp.reads_end,
                    fp.writes_start,
                    fp.writes_end,
                    fp.strict_start,
                    fp.strict_overall,
                    fp.strict_end,
                )
            )
            grounds.append(g)
            fps.append(fp)
        missing = self.registry.missing((s.name, s.args) for s in specs)
        if missing:
            raise PlanRejected(
                "no action executor for "
                + ", ".join(missing)
                + " (register one, install its plugin, or use a dry run)"
            )
        graph = build_graph(specs, self.kb.state.facts, volatile=self._volatile())  # raises PlanRejected
        # build_graph re-sorts by start; map specs back to their ground actions
        by_obj = {id(s): (g, f) for s, g, f in zip(specs, grounds, fps)}
        st = self.kb.state
        bounds = [duration_bounds(by_obj[id(s)][0], st, s.duration) for s in graph.specs]
        stn = build_stn(graph, bounds, self.epsilon, timed=self.mode == "timed")
        stn.check()  # raises PlanRejected naming the actions of a contradiction
        self._revision += 1
        runs: list[_Run] = []
        base = 0.0  # plan times are relative to the moment the plan is installed
        for s in graph.specs:
            g, f = by_obj[id(s)]
            rec = ActionRecord(
                self._next_id, s.name, s.args, s.start - base, s.duration, plan_revision=self._revision
            )
            self._next_id += 1
            self.records.append(rec)
            r = _Run(s.index, rec, s, g, f)
            r.deps_left = len(graph.preds[s.index])
            runs.append(r)
            self._by_id[rec.id] = r
        self._unfinished = len(runs)
        self.graph = graph
        self.stn = stn
        self._runs = runs
        self._hold_on = {}
        self._started_at = {}
        self._ended_at = {}
        self._plan_t0 = self.clock.now() - 0.0
        self._plan_base = base
        n_end = sum(len(d) for d in graph.end_deps)
        self._emit(
            "plan_accepted",
            None,
            message=f"{len(runs)} actions, {len(graph.edges)} dependencies"
            + (f", {n_end} end dependencies" if n_end else ""),
            data={
                "revision": self._revision,
                "actions": len(runs),
                "dependencies": len(graph.edges),
                "end_dependencies": n_end,
                "temporal_constraints": len(stn.ew),
            },
        )

    def _start_ready(self) -> None:
        if not self._runs:
            self._check_done()
            return
        for r in self._runs:
            if r.deps_left == 0:
                self._ready(r)

    # ------------------------------------------------------------------ action life cycle
    def _ready(self, r: _Run) -> None:
        if self._halted or self.done or r.ready:
            return
        r.ready = True
        if self.mode == "timed":
            assert self.stn is not None
            t = self.stn.earliest_start(
                r.i, self._started_at, self._ended_at, self._plan_t0 - self._plan_base
            )
            if t is not None and t > self.clock.now() + 1e-12:
                r.timer = self.clock.call_at(t, lambda: self._begin(r))
                return
        self._begin(r)

    def _begin(self, r: _Run) -> None:
        if self._halted or self.done or r.rec.state != ActionState.WAITING:
            return
        r.timer = None
        st = self.kb.state
        unmet = self._start_blocker(r)
        if unmet is None:
            self._emit("action_waiting", r, message="dependencies done")
            self._dispatch(r)
            return
        lit = self._explain(unmet, st, r.rec.duration)
        self._emit("action_waiting", r, message=f"waiting up to {self.start_wait:g} s for {lit}")
        self._cond_wait[r.rec.id] = r
        r.timer = self.clock.call_later(self.start_wait, lambda: self._start_timeout(r))

    def _start_blocker(self, r: _Run) -> Any:
        """The condition that keeps ``r`` from starting now, or None. Besides the at-start
        condition, an over-all condition that the action's own at-start effects do not
        touch must already hold (it must hold right after the start)."""
        d = r.rec.duration
        cond = getattr(r.ground, "at_start", None)
        if cond is not None and not self._holds(cond, d):
            return cond
        ov = getattr(r.ground, "over_all", None)
        if ov is not None and not r.fp.overall_self_supported and not self._holds(ov, d):
            return ov
        return None

    def _start_timeout(self, r: _Run) -> None:
        if r.rec.id not in self._cond_wait or r.rec.state != ActionState.WAITING:
            return
        del self._cond_wait[r.rec.id]
        r.timer = None
        unmet = self._start_blocker(r)
        if unmet is None:  # changed without a notification
            self._dispatch(r)
            return
        which = "at-start" if unmet is getattr(r.ground, "at_start", None) else "over-all"
        self._fail(
            r,
            f"{which} condition {self._explain(unmet, self.kb.state, r.rec.duration)} did not hold within {self.start_wait:g} s",
        )

    def _dispatch(self, r: _Run) -> None:
        rec = r.rec
        self._cond_wait.pop(rec.id, None)
        if r.timer is not None:
            r.timer.cancel()
            r.timer = None
        rec.state = ActionState.DISPATCHING
        st = self.kb.state
        eff = getattr(r.ground, "effects_start", None)
        try:
            r.prior = prior_values(st, r.fp.writes_start)
            if eff is not None:
                self._apply(eff.changes(st, r.rec.duration), r.fp.writes_start)
            r.applied_start = True
        except Exception as exc:
            self._fail(r, f"cannot apply its at-start effects: {type(exc).__name__}: {exc}")
            return
        ov = getattr(r.ground, "over_all", None)
        if ov is not None and not self._holds(ov, r.rec.duration):
            self._fail(
                r,
                f"over-all condition {self._explain(ov, self.kb.state, r.rec.duration)} does not hold when it starts",
            )
            return
        try:
            executor, label = self._choose(r)
        except Exception as exc:
            self._fail(r, f"no executor could be created: {type(exc).__name__}: {exc}")
            return
        r.executor, r.label = executor, label
        rec.executor = label
        now = self.clock.now()
        rec.started = now
        r.last_heard = now
        rec.state = ActionState.RUNNING
        self._running[rec.id] = r
        if getattr(executor, "polled", True):
            self._polled += 1
            if self._tick_handle is None:
                self._tick_handle = self.clock.call_every(self.tick_period, self._tick)
        if self.overrun_pct is not None and rec.duration > 0:
            limit = rec.duration * (1.0 + self.overrun_pct / 100.0)
            r.timer = self.clock.call_later(limit, lambda: self._overrun(r, limit))
        for key in r.fp.overall_keys:
            self._watch.setdefault(key, set()).add(rec.id)
        if r.fp.overall_unindexed:
            self._watch.setdefault(_ANY, set()).add(rec.id)
        self._started_at[r.i] = now
        self._emit("action_started", r, message=label)
        ctx = ActionContext(
            rec.id, rec.name, rec.args, rec.duration, self.clock, self.pe, self.skills, self._report
        )
        try:
            executor.start(rec.args, ctx)
        except Exception as exc:
            self._fail(r, f"executor {label} raised {type(exc).__name__} in start(): {exc}", cancel=False)
            return
        if rec.state == ActionState.RUNNING:
            self._release(r, "ss")
            self._happened(2 * r.i)

    def _choose(self, r: _Run) -> tuple[ActionExecutor, str]:
        cands = self.registry.candidates(r.rec.name, r.rec.args)
        if not cands:
            fb = self.registry.fallback
            if fb is None:
                raise PlansysError(f"no executor for ({r.rec.label})")
            return fb(), getattr(fb, "label", getattr(fb, "__name__", "fallback"))
        top = cands[0].specificity(r.rec.args)
        best = [b for b in cands if b.specificity(r.rec.args) == top]
        if len(best) == 1:
            return best[0].factory(), best[0].label
        ctx = ActionContext(
            r.rec.id, r.rec.name, r.rec.args, r.rec.duration, self.clock, self.pe, self.skills, self._report
        )
        scored = []
        for k, b in enumerate(best):
            inst = b.factory()
            try:
                bid = float(inst.bid(r.rec.args, ctx))
                if math.isnan(bid):
                    continue
            except Exception:
                continue  # a broken bidder does not get the job
            scored.append((bid, k, inst, b.label))
        if not scored:
            raise PlansysError(f"every executor bidding for ({r.rec.label}) failed to bid")
        scored.sort(key=lambda x: (x[0], x[1]))
        return scored[0][2], scored[0][3]

    def _report(self, action_id: int, fb: Feedback) -> None:
        r = self._by_id.get(action_id)
        if r is None or r.rec.state != ActionState.RUNNING:
            return  # late report of a finished / cancelled action
        self._feedback(r, fb)

    def _feedback(self, r: _Run, fb: Any) -> None:
        if isinstance(fb, Status):
            fb = Feedback(fb)
        if not isinstance(fb, Feedback) or not isinstance(fb.status, Status):
            self._fail(r, f"executor {r.label} returned an invalid status {fb!r}")
            return
        p = fb.progress
        if p is not None:
            if not isinstance(p, (int, float)) or isinstance(p, bool) or math.isnan(p):
                self._fail(r, f"executor {r.label} returned an invalid progress {p!r}")
                return
            p = min(1.0, max(0.0, float(p)))
        r.last_heard = self.clock.now()
        if fb.status is Status.RUNNING:
            if p is not None and p - r.rec.completion >= 0.01:
                r.rec.completion = p
                self._emit("action_progress", r, message=fb.message, data={"completion": round(p, 4)})
        elif fb.status is Status.SUCCEEDED:
            self._complete(r, fb.message)
        else:
            self._fail(
                r,
                fb.message or f"executor {r.label} reported failure",
                fb.facts_true,
                fb.facts_false,
                cancel=False,
            )

    def _complete(self, r: _Run, message: str) -> None:
        """The executor reported success: end the action now, or hold its end (state
        ``succeeded-pending-end``) while a happening it must follow has not happened."""
        self._stop_running(r)
        unmet = self._unmet_end_deps(r)
        if unmet:
            self._hold(r, message, unmet)
            if self._halted:  # recovering: what it waits for may never come
                self._settle_holds(False, f"recovering after: {self._halt_reason}")
                self._check_done()
            return
        self._end(r, message)

    def _unmet_end_deps(self, r: _Run) -> list[int]:
        g = self.graph
        deps = g.end_deps[r.i] if g is not None and r.i < len(g.end_deps) else ()
        if not deps:
            return []
        started, ended = self._started_at, self._ended_at
        return [h for h, *_ in deps if (h >> 1) not in (ended if h & 1 else started)]

    def _hold(self, r: _Run, message: str, unmet: list[int]) -> None:
        """Required concurrency: the at-end effects of ``r`` would come before a happening
        that the plan puts first (e.g. they delete a fact another running action needs until
        its end). The executor is done; keep the action's end pending, watch its over-all
        condition, and end it when the last of ``unmet`` happened (:meth:`_happened`)."""
        rec = r.rec
        now = self.clock.now()
        rec.state = ActionState.HELD
        rec.executor_done = now
        rec.message = message
        self._held[rec.id] = r
        for h in unmet:
            self._hold_on.setdefault(h, []).append(r)
        for key in r.fp.overall_keys:
            self._watch.setdefault(key, set()).add(rec.id)
        if r.fp.overall_unindexed:
            self._watch.setdefault(_ANY, set()).add(rec.id)
        specs = self.graph.specs  # type: ignore[union-attr]
        until = [f"({specs[h >> 1].label}) {'ends' if h & 1 else 'starts'}" for h in unmet]
        self._emit(
            "action_held",
            r,
            message="executor done; its end is held until " + " and ".join(until) + " (required concurrency)",
            data={"until": until},
        )

    def _happened(self, h: int) -> None:
        """Happening ``h`` (2i: start of action i, 2i+1: its end) occurred: end the held
        actions that were waiting only for it."""
        waiting = self._hold_on.pop(h, None)
        if not waiting:
            return
        for r in waiting:
            if self._held.get(r.rec.id) is r and not self._unmet_end_deps(r):
                self._end(r, r.rec.message)

    def _settle_holds(self, everything: bool = True, why: str = "the execution stops") -> None:
        """Apply the pending ends now (their executors are done): all of them, or only those
        waiting for a happening that can no longer come (its action failed, was cancelled,
        or will not start because the engine is recovering)."""
        changed = True
        while changed and self._held:
            changed = False
            for r in list(self._held.values()):
                if self._held.get(r.rec.id) is not r:
                    continue
                unmet = self._unmet_end_deps(r)
                if not everything and unmet and not any(self._orphan(h) for h in unmet):
                    continue
                self._end(r, r.rec.message, settling=why if unmet else "")
                changed = True

    def _orphan(self, h: int) -> bool:
        st = self._runs[h >> 1].rec.state
        return st in ActionState.TERMINAL or (self._halted and st == ActionState.WAITING)

    def _end(self, r: _Run, message: str, settling: str | None = None) -> None:
        """The end happening of ``r``: at-end and over-all checks, at-end effects. With
        ``settling`` (the execution is stopping or recovering) nothing else is started and
        a check that fails cancels the action instead of failing the plan."""
        rec = r.rec
        if self._held.pop(rec.id, None) is not None:
            self._unwatch(r)
        st = self.kb.state
        problem = ""
        end_cond = getattr(r.ground, "at_end", None)
        if end_cond is not None and not self._holds(end_cond, r.rec.duration):
            problem = f"at-end condition {self._explain(end_cond, st, r.rec.duration)} does not hold"
        else:
            ov = getattr(r.ground, "over_all", None)
            if ov is not None and not self._holds(ov, r.rec.duration):
                problem = (
                    f"over-all condition {self._explain(ov, st, r.rec.duration)} does not hold at its end"
                )
        if not problem:
            eff = getattr(r.ground, "effects_end", None)
            try:
                if eff is not None:
                    self._apply(eff.changes(self.kb.state, r.rec.duration), r.fp.writes_end)
            except Exception as exc:
                problem = f"cannot apply its at-end effects: {type(exc).__name__}: {exc}"
        if problem:
            if settling is None:
                self._fail(r, problem, cancel=False)
            else:
                self._settle_cancel(r, f"its held end could not be applied: {problem}")
            return
        now = self.clock.now()
        rec.state = ActionState.SUCCEEDED
        rec.finished = now
        rec.completion = 1.0
        rec.message = " ".join(
            filter(None, (message, f"(held end applied early: {settling})" if settling else ""))
        )
        self._ended_at[r.i] = now
        self._unfinished -= 1
        self._emit("action_succeeded", r, message=rec.message)
        if settling is not None:
            return
        self._happened(2 * r.i + 1)
        self._release(r, "es")
        self._check_done()

    def _settle_cancel(self, r: _Run, message: str) -> None:
        rec = r.rec
        rec.state = ActionState.CANCELLED
        rec.finished = self.clock.now()
        rec.message = message
        self._emit("action_cancelled", r, message=message)
        self._repair(r)

    def _release(self, r: _Run, dep: str) -> None:
        """Tell successors that ``r`` started ("ss") or ended ("es")."""
        assert self.graph is not None
        if dep == "es" and r.i not in self._started_at:
            return
        for s, d in self.graph.succs[r.i]:
            if d == dep:
                sr = self._runs[s]
                sr.deps_left -= 1
                if sr.deps_left == 0:
                    self._ready(sr)

    def _fail(self, r: _Run, message: str, facts_true=(), facts_false=(), cancel: bool = True) -> None:
        rec = r.rec
        if rec.state in ActionState.TERMINAL:
            return
        if cancel and rec.state == ActionState.RUNNING:
            self._cancel_executor(r)
        self._cond_wait.pop(rec.id, None)
        self._held.pop(rec.id, None)
        self._stop_running(r)
        rec.state = ActionState.FAILED
        rec.message = message
        rec.finished = self.clock.now()
        self._emit("action_failed", r, message=message)
        self._repair(r, facts_true, facts_false)
        from plansys.executor.recovery import on_failure

        on_failure(self, f"({rec.label}) failed: {message}")

    def _repair(self, r: _Run, facts_true=(), facts_false=()) -> None:
        """Bring the KB to what is known to hold after ``r`` stopped early."""
        try:
            if facts_true or facts_false:
                vals = {tuple(k): False for k in facts_false}
                vals.update({tuple(k): True for k in facts_true})
                self._apply_values(vals, {})
            elif r.applied_start and self.rollback:
                facts, fluents = r.prior
                self._apply_values(facts, fluents)
        except Exception as exc:
            r.rec.message += f" (knowledge base repair failed: {type(exc).__name__}: {exc})"

    def _cancel_executor(self, r: _Run) -> None:
        if r.cancel_sent or r.executor is None:
            return
        r.cancel_sent = True
        try:
            r.executor.cancel()
        except Exception as exc:
            r.rec.message = (r.rec.message + f" (cancel() raised {type(exc).__name__}: {exc})").strip()

    def _cancel_all(self, reason: str) -> None:
        self._settle_holds(True, reason)
        for r in list(self._running.values()):
            self._cancel_executor(r)
            self._stop_running(r)
            r.rec.state = ActionState.CANCELLED
            r.rec.finished = self.clock.now()
            r.rec.message = reason
            self._emit("action_cancelled", r, message=reason)
            self._repair(r)
        for r in self._runs:
            if r.timer is not None:
                r.timer.cancel()
                r.timer = None
        self._cond_wait.clear()

    def _stop_running(self, r: _Run) -> None:
        """Leave the running set: timers, over-all watches, tick bookkeeping."""
        if self._running.pop(r.rec.id, None) is not None and getattr(r.executor, "polled", True):
            self._polled -= 1
            if self._polled == 0 and self._tick_handle is not None:
                self._tick_handle.cancel()
                self._tick_handle = None
        self._unwatch(r)
        if r.timer is not None:
            r.timer.cancel()
            r.timer = None

    def _overrun(self, r: _Run, limit: float) -> None:
        r.timer = None
        if r.rec.state != ActionState.RUNNING or r.rec.started is None:
            return
        ran = self.clock.now() - r.rec.started
        self._fail(
            r,
            f"overran its planned duration {r.rec.duration:g} s by more than {self.overrun_pct:g}% (running {ran:.3g} s)",
        )

    def _unwatch(self, r: _Run) -> None:
        for key in (*r.fp.overall_keys, _ANY):
            s = self._watch.get(key)
            if s is not None:
                s.discard(r.rec.id)
                if not s:
                    del self._watch[key]

    # ------------------------------------------------------------------ end of execution
    def _check_done(self) -> None:
        if self.done:
            return
        if self._halted:
            if not self._running:
                from plansys.executor.recovery import replan

                replan(self, self._halt_reason)
            return
        if self._unfinished > 0:
            return
        if self.kb.goal_satisfied():
            self._finish("succeeded", "goal reached")
            return
        from plansys.executor.recovery import on_goal_missed

        on_goal_missed(self)

    def _finish(self, status: str, message: str) -> None:
        if self.done:
            return
        self._settle_holds(True, message)
        self.done = True
        if self._tick_handle is not None:
            self._tick_handle.cancel()
            self._tick_handle = None
        for r in self._runs:
            if r.timer is not None:
                r.timer.cancel()
                r.timer = None
            if r.rec.state == ActionState.WAITING and not r.rec.message:
                r.rec.message = "not started"
        try:
            self._unsub()
        except Exception:
            pass
        ends = [r.finished for r in self.records if r.finished is not None and r.started is not None]
        makespan = (max(ends) - self._t0) if ends else 0.0
        self.result = ExecutionResult(status, self.replans, makespan, list(self.records), message)
        self._emit(
            "finished",
            None,
            message=message,
            data={"status": status, "replans": self.replans, "makespan": round(makespan, 6)},
        )

    def _emit(self, event: str, r: _Run | None, message: str = "", data: dict | None = None) -> None:
        if r is None:
            self.bus.emit(Event(self.clock.now(), event, None, None, (), message, data or {}))
        else:
            self.bus.emit(
                Event(self.clock.now(), event, r.rec.id, r.rec.name, r.rec.args, message, data or {})
            )

    # ------------------------------------------------------------------ planning
    def _solve(self, why: str):
        from plansys.executor.recovery import solve

        return solve(self, why)
