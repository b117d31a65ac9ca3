"""The validator's walk for plans whose every action is plain STRIPS: facts as bits of one int.

Why: a warm planner validates every plan Kairos returns, and on the scaled patrol problem at
100 objects (a 237-action plan) that check was most of plansys's time after Kairos's search
(``benchmarks/bench_planner.py --only ratio``). The set walk of
:func:`~plansys.semantics.validate.validate_plan` hashes every fact tuple of every condition
and effect against the state's set, touching memory Kairos's search has just pushed out of
the caches. Here each fact the plan's actions mention gets one bit (per universe, kept
between plans); a condition is two masks, an effect a mask of what it keeps and one of
what it adds, and the state is one int: a check is ``facts & pos == pos`` on a few machine
words.

Same semantics as the set walk (happenings in time order, every condition in the state
before the happening, removals then additions, two sources writing one fact a conflict,
over-all conditions after every happening up to the end, the goal in the final state). It
only ever answers "valid": anything else (a condition that fails, a conflict, the goal not
reached, an action that is not plain STRIPS, a grounding error, timed initial literals, too
many facts for small ints) answers ``None`` with the state untouched, and the general walk
runs and words the verdict. So a plan is accepted here exactly when the set walk accepts it,
and every message comes from one place.
"""

from __future__ import annotations

from math import floor
from typing import Any

from plansys.errors import PlansysError
from plansys.semantics.happenings import DURATION_TOLERANCE, EPS, TICKS_PER_S
from plansys.semantics.state import State, Universe

# beyond this many facts a mask is so long that set operations on the few facts of a
# condition are cheaper (measured: still 7 % faster at 3,620 facts, patrol at 1,000 objects)
MAX_BITS = 4096


class FactBits:
    """One bit per fact: the fact -> bit table of one universe, grown as plans mention facts."""

    __slots__ = ("bit", "facts")

    def __init__(self) -> None:
        self.bit: dict[tuple, int] = {}
        self.facts: list[tuple] = []

    def mask(self, facts) -> int:
        m = 0
        bit = self.bit
        for f in facts:
            b = bit.get(f)
            if b is None:
                b = bit[f] = 1 << len(self.facts)
                self.facts.append(f)
            m |= b
        return m


_BITS: dict[int, tuple[Universe, FactBits]] = {}  # id(universe) -> (it, its bits)
_BITS_MAX = 8


def _bits_of(universe: Universe) -> FactBits:
    got = _BITS.get(id(universe))
    if got is not None and got[0] is universe and len(got[1].facts) <= MAX_BITS:
        return got[1]
    if len(_BITS) >= _BITS_MAX:
        _BITS.clear()
    fb = FactBits()  # (a table past MAX_BITS starts again: the next plans' facts only)
    _BITS[id(universe)] = (universe, fb)
    return fb


def _phase(fb: FactBits, phase: tuple) -> tuple[int, int, int, int, int, int]:
    """(must hold, must not hold, keep = ~removed, added, written, removed) of a SetView phase."""
    pos, neg, removes, adds, written = phase
    rm = fb.mask(removes)
    return fb.mask(pos), fb.mask(neg), ~rm, fb.mask(adds), fb.mask(written), rm


def _masks(fb: FactBits, sets: Any) -> tuple:
    """A SetView's phases and over-all condition as masks of ``fb`` (cached on the SetView)."""
    got = sets.masks
    if got is not None and got[0] is fb:
        return got
    over_pos, over_neg = sets.over_all
    op, on = fb.mask(over_pos), fb.mask(over_neg)
    got = (fb, _phase(fb, sets.start_phase), _phase(fb, sets.end_phase), op, on, bool(op or on))
    sets.masks = got
    return got


def bit_walk(grounder: Any, items: list, state: State, universe: Universe, goal: Any) -> float | None:
    """Validate ``items`` from ``state`` when every action is plain STRIPS: the plan's makespan
    when it is valid (``state`` is then the final state), else None (``state`` unchanged:
    the general walk decides and says why). ``grounder`` as for ``validate_plan``; ``goal``
    the compiled goal condition."""
    fb = _bits_of(universe)
    bulk = getattr(grounder, "ground_each", None)
    calls = [(item.name, item.args) for item in items]
    grounded = (
        bulk(calls, universe)
        if bulk is not None
        else (grounder.ground(n, tuple(a), universe) for n, a in calls)
    )
    events: list[tuple] = []
    add = events.append
    ticks = TICKS_PER_S
    last = float("-inf")  # the plan's last event: its makespan
    tol = DURATION_TOLERANCE
    try:
        for idx, ga in enumerate(grounded):
            sets = ga.set_view()
            if sets is None:
                return None
            m = sets.masks
            if m is None or m[0] is not fb:
                m = _masks(fb, sets)
            item = items[idx]
            start = float(item.start)
            if start > last:
                last = start
            if ga.durative:
                dur = float(item.duration)
                fixed = sets.fixed_duration
                if dur < 0:
                    return None
                if fixed is not None:
                    if abs(dur - fixed) > tol:
                        return None
                elif ga.duration_violation(state, dur, tol) is not None:
                    return None  # (fluents never change in such a plan: the start's state has them)
                end = start + dur
                if end > last:
                    last = end
                add((floor(start * ticks + 0.5), idx, 1, start, m[1], (end, m[3], m[4]) if m[5] else None))
                add((floor(end * ticks + 0.5), idx, 2, end, m[2], None))
            else:
                add((floor(start * ticks + 0.5), idx, 0, start, m[1], None))
    except (PlansysError, ValueError, OverflowError):  # (a time that is no finite number: ValueError)
        return None
    if len(fb.facts) > MAX_BITS:
        return None
    # (time, plan index, start < end): the order of the set walk's stable sort by time
    events.sort()
    bit = fb.bit
    init = 0
    for f in state.facts & bit.keys():  # (after the masks: a fact first seen above has its bit)
        init |= bit[f]
    facts = init
    active: dict[int, tuple[float, int, int]] = {}
    n = len(events)
    i = 0
    while i < n:
        ev = events[i]
        t = ev[0]
        j = i + 1
        if j == n or events[j][0] != t:  # one event (most happenings of a long plan)
            i = j
            now = ev[3]
            pos, neg, keep, adds, _, _ = ev[4]
            if facts & pos != pos or facts & neg:
                return None
            facts = (facts & keep) | adds
            kind = ev[2]
            if kind == 1:
                if ev[5] is not None:
                    active[ev[1]] = ev[5]
            elif kind == 2 and active:
                active.pop(ev[1], None)
        else:
            while j < n and events[j][0] == t:
                j += 1
            group = events[i:j]
            i = j
            now = group[0][3]
            written: dict[int, int] = {}
            for ev in group:
                pos, neg, _, _, w, _ = ev[4]
                if facts & pos != pos or facts & neg:
                    return None
                written[ev[1]] = written.get(ev[1], 0) | w
            seen = 0
            for w in written.values():
                if seen & w:
                    return None  # two sources write one fact: the general walk reports it
                seen |= w
            removed = added = 0
            for ev in group:
                phase = ev[4]
                removed |= phase[5]
                added |= phase[3]
                kind = ev[2]
                if kind == 1:
                    if ev[5] is not None:
                        active[ev[1]] = ev[5]
                elif kind == 2 and active:
                    active.pop(ev[1], None)
            facts = (facts & ~removed) | added
        if active:
            until = now + EPS
            for end, op, on in active.values():
                if end > until and (facts & op != op or facts & on):
                    return None
    changed = init ^ facts
    if changed:
        _apply(state, fb, changed, facts)
    if not goal.holds(state, ()):
        if changed:
            _apply(state, fb, changed, init)
        return None
    return last


def _apply(state: State, fb: FactBits, changed: int, facts: int) -> None:
    """Make ``state``'s facts agree with ``facts`` on the bits in ``changed``."""
    table = fb.facts
    s = state.facts
    bits = bin(changed)[:1:-1]  # least significant first
    now = bin(facts)[:1:-1]
    k = bits.find("1")
    while k >= 0:
        if k < len(now) and now[k] == "1":
            s.add(table[k])
        else:
            s.discard(table[k])
        k = bits.find("1", k + 1)
    state.version += 1
