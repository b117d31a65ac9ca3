"""The native plan validator: replays a (temporal) plan with the one semantics.

Temporal semantics, chosen to agree with unified-planning's ``TimeTriggeredPlanValidator``
(read in ``unified_planning/engines/plan_validator.py``):

* A *happening* is the set of everything scheduled at one time point: action starts,
  action ends, instantaneous actions and timed initial literals. Happenings are
  processed in time order. Within one happening nothing is ordered (UP applies all
  effects at a time together; it neither orders ends before starts nor requires an
  epsilon separation between interfering actions):
  1. every point condition at that time (at-start conditions and the duration
     constraint of starting actions, at-end conditions of ending actions,
     preconditions of instantaneous actions) is checked in the state *before* the
     happening;
  2. all effects of the happening are computed in that same state and applied
     together; two different sources changing one fact, or assigning one fluent, is a
     conflict (UP: "Double effect"); increments of one fluent add up; within one action
     a delete and an add of the same atom leave it true.
* Over-all conditions hold in every state from just after the start happening up to
  (not including) the end happening. (UP skips the check at the start when the action
  has no at-start effects and nothing else happens at that time; we always check -
  PDDL 2.1 semantics.)
* Durations must satisfy the duration constraints evaluated at the start (``=`` with an
  absolute tolerance of 1e-6, since plan files round times).
* Timed initial literals are applied at their times (also after the last action);
  the goal must hold in the final state.

Times on one point of a 1e-9 s grid are the same happening
(:mod:`plansys.semantics.happenings`). A plan of plain-STRIPS actions is first walked with
its facts as bits (:mod:`plansys.semantics.bit_walk`), which only ever accepts. Standard
library only, and below the experts: it takes the model (or anything that grounds actions
and holds a knowledge base, which the experts do) and never imports them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

from plansys.errors import KnowledgeBaseError, PlansysError
from plansys.pddl.model import Domain, Problem
from plansys.semantics.actions import GROUND_MEMO_SIZE, ActionLibrary, GroundAction, type_parents_of
from plansys.semantics.bit_walk import bit_walk, ground_steps
from plansys.semantics.effects import Changes, EffectError, compile_effects
from plansys.semantics.evaluator import Condition
from plansys.semantics.gc_pause import paused_gc
from plansys.semantics.happenings import DURATION_TOLERANCE, EPS, TICKS_PER_S
from plansys.semantics.state import State, Universe


@dataclass
class ValidationReport:
    """Result of :func:`validate_plan`. ``failed_action_index`` indexes ``plan.items``.
    ``peak_concurrency``: the plan's, as ``Plan.peak_concurrency`` counts it, when the walk
    that accepted the plan counted it on the way (the bit walk), else None."""

    ok: bool
    message: str
    failed_action_index: int | None = None
    time: float | None = None
    final_state: State | None = None
    peak_concurrency: int | None = None

    def __bool__(self) -> bool:
        return self.ok


@dataclass(slots=True)
class _Event:
    time: float
    kind: str  # "start" | "end" | "instant" | "til"
    index: int  # plan item index (-1 for a timed literal)
    ground: Any = None  # GroundAction
    duration: float = 0.0
    til: Any = None  # Changes of a timed literal
    sets: Any = None  # the action's SetView when it is plain STRIPS (the fast path)
    phase: Any = None  # then: its start_, end_ or instant_phase, the sets this event checks and applies


def _fmt(t: float) -> str:
    return f"{t:.3f}"


class Grounder(Protocol):
    """What the validator needs of a domain: an :class:`~plansys.semantics.actions.ActionLibrary`
    or a :class:`~plansys.domain_expert.DomainExpert` (which serves one)."""

    domain: Domain

    def ground(self, name: str, args: tuple[str, ...], universe: Universe) -> GroundAction: ...

    def compile(self, formula, param_names=()) -> Condition: ...


class KnowledgeBase(Protocol):
    """What the validator needs of a problem held by a knowledge base
    (:class:`~plansys.problem_expert.ProblemExpert`)."""

    state: State
    universe: Universe

    def goal_condition(self) -> Condition: ...

    def timed_literals(self) -> list[tuple[float, Changes]]: ...


def problem_objects(
    problem: Problem, domain_name: str, constants: dict[str, str | tuple[str, ...]], universe: Universe
) -> dict[str, str | tuple[str, ...]]:
    """The domain ``constants`` (name -> type key, a copy) with the problem's objects added,
    after the checks loading a problem makes wherever it is loaded (the validator and the
    knowledge base must refuse the same problems): it is for this domain, no object clashes
    with a constant of another type, every type is declared in ``universe``."""
    if problem.domain_name != domain_name:
        raise KnowledgeBaseError(
            f"problem {problem.name} is for domain '{problem.domain_name}', not '{domain_name}'"
        )
    objects = dict(constants)
    for o in problem.objects.values():
        old = objects.get(o.name)
        if old is not None and old != o.type_key:
            raise KnowledgeBaseError(
                f"object '{o.name}' of type {o.type} clashes with the domain constant of type {old}"
            )
        for t in o.types:
            if not universe.has_type(t):
                raise KnowledgeBaseError(f"unknown type '{t}' for object '{o.name}'")
        objects[o.name] = o.type_key
    return objects


def initial_world(
    grounder: Grounder, problem: Problem
) -> tuple[State, Universe, Condition, list[tuple[float, Changes]]]:
    """The initial state (with its universe), the compiled goal and the timed initial
    literals (``(time, Changes)`` in time order) of a problem model."""
    domain = grounder.domain
    universe = Universe(type_parents_of(domain), {c.name: c.type_key for c in domain.constants.values()})
    universe.set_objects(problem_objects(problem, domain.name, universe.objects(), universe))
    state = State((g.key() for g in problem.init_facts), problem.init_fluents, universe)
    empty = State(universe=universe)
    tils = [
        (float(tl.time), compile_effects((tl.effect,), (), universe).changes(empty, ()))
        for tl in sorted(problem.timed_literals, key=lambda x: x.time)
    ]
    return state, universe, grounder.compile(problem.goal), tils


_WORLDS: dict[tuple[int, int], tuple] = {}  # (id(grounder), id(problem)) -> (grounder, ModelSnapshot, world)
_WORLDS_MAX = 4


def initial_world_cached(
    grounder: Grounder, problem: Problem
) -> tuple[State, Universe, Condition, list[tuple[float, Changes]]]:
    """:func:`initial_world`, reused while the grounder and the problem are unchanged.

    Why: a warm planner validates every plan it returns, often for the same problem; building
    the initial state and universe again costs ~0.3 ms on the IPC-style problems and, worse,
    a fresh universe defeats the grounder's per-universe memo of ground actions. The state
    handed out is a copy (callers may keep and change a report's state); the universe is
    shared, as it is for every plan validated against one knowledge base."""
    state, universe, goal, tils = _world_of(grounder, problem)
    return state.copy(), universe, goal, tils


def _world_of(grounder: Grounder, problem: Problem) -> tuple:
    """The cached world itself (its state is never changed: callers get copies)."""
    from plansys.pddl.snapshot import ModelSnapshot

    key = (id(grounder), id(problem))
    got = _WORLDS.get(key)
    if got is not None and got[0] is grounder and got[1].matches(problem):
        return got[2]
    world = initial_world(grounder, problem)
    if len(_WORLDS) >= _WORLDS_MAX:
        _WORLDS.clear()
    _WORLDS[key] = (grounder, ModelSnapshot(problem), world)
    return world


def validate_plan(
    domain: Domain | Grounder, problem: Problem | KnowledgeBase, plan, *, expect_valid: bool = True
) -> ValidationReport:
    """Validate ``plan`` (a :class:`~plansys.planner.plan.Plan` or anything with ``items``
    of ``start``/``name``/``args``/``duration``) for ``problem`` (a
    :class:`~plansys.pddl.model.Problem` or a knowledge base such as
    :class:`~plansys.problem_expert.ProblemExpert`, validated from its current state) in
    ``domain`` (a :class:`~plansys.pddl.model.Domain`, or a grounder such as
    :class:`~plansys.domain_expert.DomainExpert`).

    ``expect_valid=False`` (for candidates that often fail, e.g. a planner's plan-improvement
    moves) skips the bit walk (:mod:`plansys.semantics.bit_walk`), which only ever accepts: a
    plan it cannot accept is walked again by the set walk, so on a failing plan it costs
    extra (scaled patrol/10's left shift, 49 of 71 candidates invalid: 10.9 ms with it, 8.8
    without). The verdict is the same either way."""
    with paused_gc():  # (see plansys.semantics.gc_pause: the collector was most of a long plan's first check)
        return _validate(domain, problem, plan, expect_valid)


def _validate(
    domain: Domain | Grounder, problem: Problem | KnowledgeBase, plan, expect_valid: bool = True
) -> ValidationReport:
    de = ActionLibrary(domain) if isinstance(domain, Domain) else domain
    if isinstance(problem, Problem):
        source, universe, goal_cond, tils = _world_of(de, problem)
    else:
        source = problem.state
        universe = problem.universe
        goal_cond = problem.goal_condition()
        tils = problem.timed_literals()
    state = source.copy()

    items = list(getattr(plan, "items", plan))
    if expect_valid and items and not tils:  # plain-STRIPS actions: facts as bits (it only says "valid")
        walked = bit_walk(de, items, state, universe, goal_cond, source)
        if walked is not None:
            makespan, peak = walked
            return ValidationReport(
                True, f"plan valid ({len(items)} actions, makespan {_fmt(makespan)})", None, None, state, peak
            )
    events: list[_Event] = []
    add = events.append
    # a plan longer than the grounder's memo: its events get their ground action and sets
    # when the walk reaches them and drop them after (see _reach); held for all steps at
    # once, they were most of the validator's memory (patrol at 25,000 objects, a
    # 78,245-action plan: ~1.9 KB a step, 230 MB)
    lazy = len(items) > LAZY_STEPS and hasattr(de, "checked")
    if lazy:  # each step only checked here (what grounding it would raise is raised now)
        check = de.checked
        grounded = (check(it.name, it.args, universe) for it in items)
    else:
        grounded = ground_steps(de, items, universe)
    keys: list[int] = []  # the happening of each event (plansys.semantics.happenings), made once
    key = keys.append
    ticks = TICKS_PER_S
    floor = math.floor
    event = _Event
    idx = -1
    last = -math.inf  # the plan's last event, its makespan (for the verdict's message)
    try:
        for idx, ga in enumerate(grounded):
            item = items[idx]
            start = float(item.start)
            if start > last:
                last = start
            durative = ga.durative  # (lazy: ga is the step's compiled action)
            if lazy:
                ga = sets = None
            else:
                sets = ga.set_view()
            key(floor(start * ticks + 0.5))
            if durative:
                dur = float(item.duration)
                end = start + dur
                if end > last:
                    last = end
                add(
                    event(
                        start, "start", idx, ga, dur, None, sets, None if sets is None else sets.start_phase
                    )
                )
                add(event(end, "end", idx, ga, dur, None, sets, None if sets is None else sets.end_phase))
                key(floor(end * ticks + 0.5))
            else:
                add(
                    event(
                        start,
                        "instant",
                        idx,
                        ga,
                        0.0,
                        None,
                        sets,
                        None if sets is None else sets.instant_phase,
                    )
                )
    except PlansysError as err:
        idx += 1  # the step that failed: the one after the last grounded
        item = items[idx]
        return ValidationReport(
            False,
            f"action {idx} {_sig(item)} at {_fmt(item.start)}: {err.message}",
            idx,
            float(item.start),
            state,
        )
    except (ValueError, OverflowError):  # a time that is no finite number has no happening
        item = items[idx]
        return ValidationReport(
            False,
            f"action {idx} {_sig(item)}: its start ({item.start}) and duration ({item.duration}) "
            "must be finite numbers",
            idx,
            None,
            state,
        )
    for t, changes in tils:
        events.append(_Event(float(t), "til", -1, til=changes))
        key(floor(float(t) * ticks + 0.5))
    order = sorted(range(len(events)), key=keys.__getitem__)
    events = [events[k] for k in order]
    keys = [keys[k] for k in order]

    start_states: dict[int, State] = {}
    # index -> (end time, over-all condition, start event, its (pos, neg) fact sets or None)
    # of each running action whose over-all condition is not the empty (and): checked after
    # every happening
    active: dict[int, tuple[float, Any, _Event, Any]] = {}
    eps = EPS
    n_events = len(events)
    i = 0
    live: dict[int, _Event] = {}  # lazy: the start events reached whose end is not
    done: list[_Event] = []  # lazy: the events of this happening to drop their action after it
    while i < n_events:
        t = keys[i]
        j = i + 1
        while j < n_events and keys[j] == t:
            j += 1
        if lazy:
            _reach(events, i, j, de, items, universe, live, done)
        if j == i + 1 and events[i].phase is not None:
            # one plain-STRIPS event (most happenings of a long plan): set operations inline
            ev = events[i]
            i = j
            now = ev.time
            pos, neg, removes, adds, _ = ev.phase
            facts = state.facts
            kind = ev.kind
            if not (pos <= facts and facts.isdisjoint(neg) and (kind != "start" or _duration_ok(ev, state))):
                why = _check_point(ev, state)
                if why is not None:
                    return ValidationReport(False, why, ev.index, now, state)
            if removes or adds:
                facts.difference_update(removes)
                facts.update(adds)
                state.version += 1
            if kind == "start":
                facts_of = ev.sets.over_all
                if facts_of[0] or facts_of[1]:
                    active[ev.index] = (now + ev.duration, ev.ground.over_all, ev, facts_of)
            elif kind == "end" and active:
                active.pop(ev.index, None)
        else:
            group = events[i:j]
            i = j
            now = group[0].time
            fail = _GENERAL
            if all(ev.phase is not None for ev in group):  # plain-STRIPS events only: sets
                fail = _set_happening(group, state, active)
            if fail is _GENERAL:
                fail = _general_happening(group, now, state, start_states, active)
            if fail is not None:
                ev, message = fail
                return ValidationReport(False, message, ev.index if ev.index >= 0 else None, now, state)
        # 3. over-all conditions of running actions in the new state
        facts = state.facts
        for idx, (end, cond, ev, facts_of) in active.items():
            if end <= now + eps:
                continue
            if facts_of is not None:
                if facts_of[0] <= facts and facts.isdisjoint(facts_of[1]):
                    continue
            elif cond.holds(state, ev.duration):
                continue
            if not cond.holds(state, ev.duration):
                why = cond.explain(state, ev.duration)
                return ValidationReport(
                    False,
                    f"{_who(ev)}: over-all condition {why} does not hold at {_fmt(now)} "
                    f"(action runs {_fmt(ev.time)}..{_fmt(ev.time + ev.duration)})",
                    idx,
                    now,
                    state,
                )
        if done:
            for ev in done:
                ev.ground = ev.sets = ev.phase = None
            done.clear()
    if not goal_cond.holds(state, ()):
        why = goal_cond.explain(state, ())
        return ValidationReport(
            False,
            f"the goal does not hold at the end of the plan: {why} is not satisfied",
            None,
            max((e.time for e in events), default=0.0),
            state,
        )
    return ValidationReport(
        True,
        f"plan valid ({len(items)} actions, makespan {_fmt(last if items else 0.0)})",
        None,
        None,
        state,
    )


_GENERAL = object()  # _set_happening's answer when the happening needs the general path
LAZY_STEPS = GROUND_MEMO_SIZE  # longer plans: each event's ground action made when reached


def _reach(
    events: list[_Event], i: int, j: int, grounder, items: list, universe: Universe, live: dict, done: list
) -> None:
    """Give the events ``events[i:j]`` (one happening) their ground action, sets and phase
    (an end event its start's, when that is still held; not memoised: each step is grounded
    once, its checks made before the walk by ``grounder.checked``); each start event is held in
    ``live`` until its end is reached, every other event goes to ``done`` (dropped after the
    happening), so the actions held are the running ones, not the plan's."""
    for k in range(i, j):
        ev = events[k]
        idx = ev.index
        if idx < 0 or ev.ground is not None:
            continue
        kind = ev.kind
        ga = None
        if kind == "end":
            st = live.pop(idx, None)
            if st is not None:
                ga = st.ground
                done.append(st)
        if ga is None:  # (its checks passed before the walk: the ground action is made as ground() makes it)
            item = items[idx]
            ga = GroundAction(grounder.compiled(item.name), tuple(map(str.lower, item.args)), universe)
        sets = ga.set_view()
        ev.ground, ev.sets = ga, sets
        if sets is not None:
            ev.phase = (
                sets.start_phase
                if kind == "start"
                else sets.end_phase
                if kind == "end"
                else sets.instant_phase
            )
        if kind == "start":
            live[idx] = ev
        else:
            done.append(ev)


def _duration_ok(ev: _Event, state: State) -> bool:
    """Does a start event's duration satisfy its action's constraints (in ``state``)?"""
    d = ev.duration
    fixed = ev.sets.fixed_duration
    if fixed is not None:  # (= ?duration NUMBER): no expression to evaluate
        return d >= 0 and abs(d - fixed) <= DURATION_TOLERANCE
    return d >= 0 and ev.ground.duration_violation(state, d, DURATION_TOLERANCE) is None


def _set_point_failure(ev: _Event, state: State) -> str | None:
    """Why a plain-STRIPS event's point condition (and a start's duration) fails in
    ``state``, or None: checked as sets; the general check words a failure."""
    pos, neg = ev.phase[0], ev.phase[1]
    facts = state.facts
    if pos <= facts and facts.isdisjoint(neg) and (ev.kind != "start" or _duration_ok(ev, state)):
        return None
    return _check_point(ev, state)


def _set_happening(group: list[_Event], state: State, active: dict) -> tuple[_Event, str] | None | object:
    """One happening of several plain-STRIPS events (each has its SetView): conditions
    checked and effects applied as set operations, in place. Returns ``(event, why)`` when a
    condition fails, None when done, and ``_GENERAL`` (nothing changed) when two actions
    write one fact: the general path then reports the conflict in its own words.

    Same semantics as :func:`_general_happening`: every condition in the state before; the
    start and end of one action at one time are one source (a delete and an add of one atom
    leave it true); facts written by two sources are a conflict."""
    for ev in group:
        why = _set_point_failure(ev, state)
        if why is not None:
            return ev, why
    written: dict[int, frozenset] = {}
    for ev in group:
        touched = ev.phase[4]
        got = written.get(ev.index)
        written[ev.index] = touched if got is None else got | touched
    seen: set = set()
    for touched in written.values():
        if not seen.isdisjoint(touched):
            return _GENERAL
        seen |= touched
    facts = state.facts
    for ev in group:  # every removal first, then every addition
        facts.difference_update(ev.phase[2])
    for ev in group:
        facts.update(ev.phase[3])
        kind = ev.kind
        if kind == "start":
            facts_of = ev.sets.over_all
            if facts_of[0] or facts_of[1]:
                active[ev.index] = (ev.time + ev.duration, ev.ground.over_all, ev, facts_of)
        elif kind == "end" and active:
            active.pop(ev.index, None)
    if seen:  # (once per happening: the counter only has to move when facts may have)
        state.version += 1
    return None


def _general_happening(
    group: list[_Event], now: float, state: State, start_states: dict[int, State], active: dict
) -> tuple[_Event, str] | None:
    """One happening, any events: conditions in the state before it, then every effect
    computed in that state and applied together (conflicts between sources reported).
    Returns ``(event, why)`` when something fails, else None."""
    # 1. point conditions in the state before the happening; a plain-STRIPS event is
    # checked with set operations (its SetView), and the general check says why it fails
    for ev in group:
        fail = _set_point_failure(ev, state) if ev.phase is not None else _check_point(ev, state)
        if fail is not None:
            return ev, fail
    # 2. effects, all computed in the state before, applied together
    if len(group) == 1:  # most happenings of a long plan: one source, nothing to merge
        ev = group[0]
        try:
            merged = _event_changes(ev, state, start_states)
        except EffectError as err:
            return ev, f"{_who(ev)} at {_fmt(now)}: {err.message}"
    else:
        # the start and end of one action at one time are one source
        per_source: dict[int, tuple[_Event, Changes]] = {}
        til_no = -1
        try:
            for ev in group:
                ch = _event_changes(ev, state, start_states)
                src = ev.index
                if src < 0:
                    src, til_no = til_no, til_no - 1
                if src in per_source:
                    ch = _same_action_union(per_source[src][1], ch, state)
                per_source[src] = (ev, ch)
        except EffectError as err:
            return ev, f"{_who(ev)} at {_fmt(now)}: {err.message}"
        merged = Changes()
        for ev, ch in per_source.values():
            try:
                merged = merged.merge(ch, state)
            except EffectError as err:
                return ev, f"conflicting effects at {_fmt(now)} ({_who(ev)}): {err.message}"
    # the state is changed in place (copying it per happening was most of the time on
    # long plans); a start state is kept, as a copy, only for effects that read it
    before = None
    for ev in group:
        kind = ev.kind
        if kind == "start":
            ga = ev.ground
            sets = ev.sets
            if sets is not None:  # plain adds and deletes read no start state
                facts_of = sets.over_all
                if facts_of[0] or facts_of[1]:
                    active[ev.index] = (ev.time + ev.duration, ga.over_all, ev, facts_of)
                continue
            if ga.effects_end.program.reads_start_state:
                if before is None:
                    before = state.copy()
                start_states[ev.index] = before
            cond = ga.over_all
            if not _always(cond):  # an empty over-all needs no check
                active[ev.index] = (ev.time + ev.duration, cond, ev, None)
        elif kind == "end" and active:
            active.pop(ev.index, None)
    merged.apply(state)
    return None


_ALWAYS: dict[int, tuple[Any, bool]] = {}  # id(compiled condition) -> (it, is it the empty (and)?)


def _always(cond: Any) -> bool:
    """Is a ground condition the empty ``(and)`` (asked once per lifted condition)?"""
    lifted = cond.condition
    got = _ALWAYS.get(id(lifted))
    if got is None or got[0] is not lifted:
        if len(_ALWAYS) > 4096:
            _ALWAYS.clear()
        got = _ALWAYS[id(lifted)] = (lifted, cond.is_trivial())
    return got[1]


def _sig(item) -> str:
    return "(" + " ".join([item.name, *item.args]) + ")"


def _who(ev: _Event) -> str:
    if ev.kind == "til":
        return "timed initial literal"
    ga = ev.ground
    where = {"start": "start of ", "end": "end of ", "instant": ""}[ev.kind]
    return f"{where}action {ev.index} {ga.signature}"


def _check_point(ev: _Event, state: State) -> str | None:
    if ev.kind == "til":
        return None
    ga = ev.ground
    if ev.kind == "start":
        if ev.duration < 0:
            return f"{_who(ev)}: negative duration {ev.duration}"
        bad = ga.duration_violation(state, ev.duration, DURATION_TOLERANCE)
        if bad is not None:
            return f"{_who(ev)} at {_fmt(ev.time)}: duration {ev.duration:g} violates {bad}"
        cond, label = ga.at_start, "at-start condition"
    elif ev.kind == "end":
        cond, label = ga.at_end, "at-end condition"
    else:
        cond, label = ga.at_start, "precondition"
    d = ev.duration if ga.durative else None
    if not cond.holds(state, d):
        return f"{_who(ev)}: {label} {cond.explain(state, d)} does not hold at {_fmt(ev.time)}"
    return None


def _same_action_union(a: Changes, b: Changes, base: State) -> Changes:
    """Start and end effects of one zero-duration action: one source (a delete and an add
    of one atom leave it true, as within one action in UP)."""
    fl = Changes(fluents=a.fluents, increments=a.increments).merge(
        Changes(fluents=b.fluents, increments=b.increments), base
    )
    return Changes(a.adds | b.adds, a.deletes | b.deletes, fl.fluents, fl.increments)


def _event_changes(ev: _Event, state: State, start_states: dict[int, State]) -> Changes:
    if ev.kind == "til":
        return ev.til
    sets = ev.sets
    if sets is not None:  # built once per grounding, shared (never changed: merges copy)
        return sets.start_changes if ev.kind == "start" else sets.end_changes  # an instant's: its end's
    ga = ev.ground
    if ev.kind == "end":  # the effect programs directly (one call level less per event)
        return ga.effects_end.program.changes(state, ga.args, ev.duration, start_states.get(ev.index))
    if ev.kind == "instant":  # an instantaneous action's effects are its end's (at its start's instant)
        return ga.effects_end.program.changes(state, ga.args, None)
    return ga.effects_start.program.changes(state, ga.args, ev.duration)
