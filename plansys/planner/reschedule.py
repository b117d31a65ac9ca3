"""Turn a sequential plan of (durative) actions into the earliest-start temporal plan.

Why: classical planners (Fast Downward, pyperplan, the in-process search) solve the
sequentialised temporal problem much faster than temporal planners, but their plan runs
one action after another. Two actions that do not interact can overlap; two that do
must keep their order with the first one *finished* before the second starts. That is
the causal structure this module computes, on ground read / write sets taken from the
PDDL model:

* ``i`` conflicts with a later ``j`` when ``i`` writes something ``j`` reads or writes,
  or ``j`` writes something ``i`` reads (over-all conditions included, so invariants are
  never broken by an overlapping action, and conflicting effects are mutually exclusive);
* ``j`` starts ``eps`` after the latest end of the earlier actions it conflicts with, and
  at 0 when there is none.

Executing non-conflicting actions concurrently gives the same states as the sequential
order, so the result is valid whenever the sequential plan was; callers still validate
it. Required concurrency (one action must happen *during* another) cannot be produced
this way: that is the temporal planners' job.
"""

from __future__ import annotations

from plansys.pddl import model as m

Key = tuple  # ("p"|"f", name, args with None as a wildcard)
DEFAULT_EPS = 0.001


def _t(term: m.Term, sub: dict[str, str]) -> str | None:
    if isinstance(term, m.Variable):
        return sub.get(term.name)
    return term.name


def _num_reads(e: m.NumExpr, sub: dict[str, str], out: set) -> None:
    if isinstance(e, m.FluentExpr):
        out.add(("f", e.name, tuple(_t(a, sub) for a in e.args)))
    elif isinstance(e, m.BinaryOp):
        _num_reads(e.left, sub, out)
        _num_reads(e.right, sub, out)
    elif isinstance(e, m.Negate):
        _num_reads(e.arg, sub, out)


def _formula_reads(f: m.Formula, sub: dict[str, str], domain: m.Domain, out: set, depth: int = 0) -> None:
    if isinstance(f, m.Atom):
        rules = domain.derived.get(f.predicate)
        if rules:
            if depth > 20:  # recursive derived: every predicate its rules mention, any args
                for r in rules:
                    _formula_reads(r.body, {}, domain, out, depth + 1) if depth < 40 else None
                return
            for r in rules:
                heads = [p.name for p in r.predicate.params]
                inner = {h: _t(a, sub) for h, a in zip(heads, f.args)}
                inner = {k: v for k, v in inner.items() if v is not None}
                _formula_reads(r.body, inner, domain, out, depth + 1)
            return
        out.add(("p", f.predicate, tuple(_t(a, sub) for a in f.args)))
    elif isinstance(f, m.Compare):
        _num_reads(f.left, sub, out)
        _num_reads(f.right, sub, out)
    elif isinstance(f, m.Not):
        _formula_reads(f.arg, sub, domain, out, depth)
    elif isinstance(f, (m.And, m.Or)):
        for a in f.args:
            _formula_reads(a, sub, domain, out, depth)
    elif isinstance(f, m.Imply):
        _formula_reads(f.antecedent, sub, domain, out, depth)
        _formula_reads(f.consequent, sub, domain, out, depth)
    elif isinstance(f, (m.Exists, m.Forall)):
        bound = {p.name for p in f.params}
        _formula_reads(f.body, {k: v for k, v in sub.items() if k not in bound}, domain, out, depth)


def _effects_rw(effs, sub: dict[str, str], domain: m.Domain, reads: set, writes: set) -> None:
    for e in effs:
        if isinstance(e, (m.AddEffect, m.DeleteEffect)):
            writes.add(("p", e.atom.predicate, tuple(_t(a, sub) for a in e.atom.args)))
        elif isinstance(e, m.NumericEffect):
            writes.add(("f", e.fluent.name, tuple(_t(a, sub) for a in e.fluent.args)))
            _num_reads(e.value, sub, reads)
        elif isinstance(e, m.ConditionalEffect):
            _formula_reads(e.condition, sub, domain, reads)
            _effects_rw(e.effects, sub, domain, reads, writes)
        elif isinstance(e, m.ForallEffect):
            bound = {p.name for p in e.params}
            _effects_rw(e.effects, {k: v for k, v in sub.items() if k not in bound}, domain, reads, writes)


def read_write_sets(
    domain: m.Domain, name: str, args: list[str] | tuple[str, ...]
) -> tuple[frozenset, frozenset]:
    """Ground keys an action occurrence reads (conditions, effect conditions and values,
    duration) and writes (effect targets). ``None`` in a key's args is "any object"."""
    act = domain.durative_actions.get(name) or domain.actions.get(name)
    if act is None:
        raise KeyError(f"unknown action {name}")
    sub = {p.name: a for p, a in zip(act.params, args)}
    reads: set = set()
    writes: set = set()
    if isinstance(act, m.DurativeActionDecl):
        for f in (act.condition_start, act.condition_overall, act.condition_end):
            _formula_reads(f, sub, domain, reads)
        for dc in act.duration:
            _num_reads(dc.value, sub, reads)
        _effects_rw(act.effects_start, sub, domain, reads, writes)
        _effects_rw(act.effects_end, sub, domain, reads, writes)
    else:
        _formula_reads(act.precondition, sub, domain, reads)
        _effects_rw(act.effects, sub, domain, reads, writes)
    return frozenset(reads), frozenset(writes)


def _match(a: Key, b: Key) -> bool:
    if a[0] != b[0] or a[1] != b[1] or len(a[2]) != len(b[2]):
        return False
    return all(x is None or y is None or x == y for x, y in zip(a[2], b[2]))


def _index(keys) -> dict:
    idx: dict = {}
    for k in keys:
        idx.setdefault((k[0], k[1]), []).append(k)
    return idx


def _hits(keys, idx: dict) -> bool:
    for k in keys:
        for other in idx.get((k[0], k[1]), ()):
            if _match(k, other):
                return True
    return False


def conflicts(rw_i: tuple[frozenset, frozenset], rw_j: tuple[frozenset, frozenset]) -> bool:
    """True when the two occurrences must not overlap (and must keep their order)."""
    ri, wi = rw_i
    rj, wj = rw_j
    idx_j = _index(rj | wj)
    if _hits(wi, idx_j):
        return True
    return _hits(wj, _index(ri))


_RW_CACHES: list[tuple] = []  # (ModelSnapshot(domain), {(name, args): (reads, writes)}), most recent first
_RW_CACHE_MAX = 4
_RW_ENTRIES_MAX = 1 << 14  # (a 78,245-action plan's entries held 90 MB at 1 << 16)


def _rw_of(domain: m.Domain):
    """``read_write_sets`` of ``domain``, memoised while the domain is unchanged.

    Why: ``auto`` reschedules every first plan Kairos returns with peak concurrency 1 (a
    sequential plan may be a sequentialised one), so a warm caller planning again asks for the
    same ground actions; reading them off the formulas was most of the rescheduling of a
    17-action plan (scaled cooking at 10 objects)."""
    from plansys.pddl.snapshot import ModelSnapshot

    cache: dict | None = None
    for k, (snap, known) in enumerate(_RW_CACHES):
        if snap.matches(domain):
            cache = known
            if k:
                _RW_CACHES.insert(0, _RW_CACHES.pop(k))
            break
    if cache is None:
        cache = {}
        _RW_CACHES.insert(0, (ModelSnapshot(domain), cache))
        del _RW_CACHES[_RW_CACHE_MAX:]

    def rw(name: str, args) -> tuple[tuple[frozenset, frozenset], bool]:
        """(``read_write_sets``, is every key ground, i.e. no wildcard?)"""
        key = (name, tuple(args))
        got = cache.get(key)
        if got is None:
            if len(cache) >= _RW_ENTRIES_MAX:
                cache.clear()
            sets = read_write_sets(domain, name, key[1])
            got = cache[key] = (sets, all(None not in k[2] for k in sets[0] | sets[1]))
        return got

    return rw


def forget_read_write_sets() -> None:
    """Drop the memoised ``read_write_sets`` of every domain (a caller done rescheduling a
    long plan: up to ``_RW_ENTRIES_MAX`` entries a domain)."""
    _RW_CACHES.clear()


def reschedule(domain: m.Domain, problem: m.Problem, plan, eps: float = DEFAULT_EPS):
    """The earliest-start plan keeping the causal order of ``plan`` (items in start order).

    Durations are kept from ``plan``. Timed initial literals pin time, so plans for
    problems with them are returned unchanged (the engine's own times are kept).

    Each action starts ``eps`` after the latest end of the earlier ones it conflicts with.
    When no key is a wildcard (no quantifier), that latest end is read off two tables (the
    latest end of an earlier writer, and of an earlier reader, of each key): linear in the
    plan's keys instead of a comparison of every pair of actions; the same starts."""
    from plansys.planner.plan import Plan, PlanItem

    items = sorted(plan.items, key=lambda it: it.start)
    if problem.timed_literals:
        return Plan(items=[it.model_copy() for it in items])
    rw = _rw_of(domain)
    starts = _starts_by_key(items, rw, eps)
    if starts is None:  # a key with a wildcard: every pair compared
        starts = _starts_by_pairs(items, [rw(it.name, it.args)[0] for it in items], eps)
    out = [
        PlanItem(start=start, name=it.name, args=list(it.args), duration=it.duration)
        for start, it in zip(starts, items)
    ]
    out.sort(key=lambda x: x.start)
    return Plan(items=out)


def _starts_by_key(items: list, rw, eps: float) -> list[float] | None:
    """Earliest starts when every key is ground: ``j`` waits for the earlier writers of what
    it reads or writes and for the earlier readers of what it writes; None as soon as an
    item has a key with a wildcard. ``rw``: :func:`_rw_of`'s lookup, asked item by item (the
    sets of every item held at once were most of rescheduling's memory on long plans)."""
    written: dict[Key, float] = {}  # key -> latest end of an earlier action writing it
    read: dict[Key, float] = {}  # key -> latest end of an earlier action reading it
    starts: list[float] = []
    for it in items:
        (r, w), ground = rw(it.name, it.args)
        if not ground:
            return None
        latest = None
        for k in r:
            e = written.get(k)
            if e is not None and (latest is None or e > latest):
                latest = e
        for k in w:
            e = written.get(k)
            if e is not None and (latest is None or e > latest):
                latest = e
            e = read.get(k)
            if e is not None and (latest is None or e > latest):
                latest = e
        start = 0.0 if latest is None else max(0.0, latest + eps)
        start = round(start, 6)
        starts.append(start)
        end = start + it.duration
        for k in r:
            if read.get(k, end) <= end:
                read[k] = end
        for k in w:
            if written.get(k, end) <= end:
                written[k] = end
    return starts


def _starts_by_pairs(items: list, rws: list, eps: float) -> list[float]:
    """Earliest starts comparing every pair (keys with wildcards match more than one key)."""
    # indexes built once per occurrence (conflicts() builds them per pair)
    touched = [_index(r | w) for r, w in rws]
    read = [_index(r) for r, _ in rws]
    ends: list[float] = []
    starts: list[float] = []
    for j, it in enumerate(items):
        start = 0.0
        wj = rws[j][1]
        for i in range(j):
            if ends[i] + eps <= start:
                continue  # cannot push this start later
            if _hits(rws[i][1], touched[j]) or _hits(wj, read[i]):
                start = max(start, ends[i] + eps)
        start = round(start, 6)
        starts.append(start)
        ends.append(start + it.duration)
    return starts


def left_shift(plan, is_valid, deadline: float, eps: float = DEFAULT_EPS):
    """``plan`` with each action, in start order, moved to the earliest time that keeps the
    whole plan valid (``is_valid(plan) -> bool``, e.g. plansys's validator and Kairos's),
    as long as ``time.monotonic() < deadline``. The same actions and durations; the
    makespan never grows.

    Why, beside :func:`reschedule`: a temporal planner's plan (Kairos's) is already parallel,
    and its causal structure is finer than whole-action read/write sets (an action may need
    another one *running*), so rescheduling it from scratch makes it longer. Moving one
    action at a time and asking the validators keeps every interaction the planner built
    and removes the slack its search left (IPC-style rovers p01: Kairos's first plan
    125.76 -> 118.76; crewplanning p01 2310.0 -> 2145.0). Candidate times are 0 and the
    other actions' ends + ``eps``; validity is not monotone in time, so a binary search over
    the candidates proposes a time and only a validated one is kept."""
    import time

    from plansys.planner.plan import Plan, PlanItem

    items = [
        PlanItem(it.start, it.name, it.args, it.duration) for it in sorted(plan.items, key=lambda i: i.start)
    ]
    moved = False
    for k in range(len(items)):
        if time.monotonic() >= deadline:
            break
        it = items[k]
        ends = {round(o.start + o.duration + eps, 6) for j, o in enumerate(items) if j != k}
        cands = sorted(c for c in ends | {0.0} if c < it.start - 1e-9)
        if not cands:
            continue
        orig, best = it.start, None
        lo, hi = 0, len(cands) - 1
        while lo <= hi and time.monotonic() < deadline:
            mid = (lo + hi) // 2
            it.start = cands[mid]
            if is_valid(Plan(items=sorted(items, key=lambda i: i.start))):
                best, hi = cands[mid], mid - 1
            else:
                lo = mid + 1
        it.start = orig if best is None else best
        moved = moved or best is not None
    if not moved:
        return plan
    return Plan(items=sorted(items, key=lambda i: i.start))


def drop_redundant(
    plan,
    is_valid,
    deadline: float,
    needed: set[int] | frozenset = frozenset(),
    *,
    parts=None,
    budget: int | None = None,
    report: dict | None = None,
):
    """``plan`` without the actions it does not need: each action, from the last to the
    first, is left out when the plan without it is still valid (``is_valid(plan) -> bool``)
    and no longer, as long as ``time.monotonic() < deadline``. Returns ``plan`` itself when
    none could go. ``needed``: indexes, in start order (a stable sort), of actions not to try
    (:func:`plansys.planner.support.needed_actions`).

    ``parts`` (:func:`plansys.planner.plan_parts.plan_parts` of the plan in start order):
    each candidate is judged on its part alone (``is_valid(problem, items)`` then), part by
    part, each from its last action to its first. ``budget``: at most this many actions
    validated in all (each try counts the actions it validates, the first try of a part its
    ``setup_cost`` too); the candidates beyond it are not tried. With a budget that ends the pass before the deadline, the result depends on
    the plan alone, not on the machine's speed. ``report``, when given, receives ``tries``,
    ``dropped``, ``validated`` (actions) and ``cut`` (``"budget"``, ``"time"`` or None: what
    ended the pass before its last candidate).

    Why: an anytime search keeps the first plan's detours its later, better plans inherit;
    an action whose effects nothing needs keeps its place in the schedule and may hold up
    others. Without it, :func:`left_shift` can move them earlier (bench's IPC-style set,
    2 s anytime budget: zenotravel p02 50.249 -> 47.484, depots p03 81.794 -> 81.468; the
    greedy single-action elimination of Nakhost and Müller's plan-improvement work)."""
    import time

    from plansys.planner.plan import Plan

    items = sorted(plan.items, key=lambda i: i.start)
    kept = [True] * len(items)
    if parts is None:
        order = range(len(items) - 1, -1, -1)
    else:
        order = [k for members in parts.members for k in reversed(members)]
    tries = validated = 0
    cut = None
    judged: set[int] = set()  # the parts judged so far (the first try of a part costs more)
    for k in order:
        if k in needed:
            continue
        if time.monotonic() >= deadline:
            cut = "time"
            break
        if parts is None:
            candidate = [it for i, it in enumerate(items) if kept[i] and i != k]
            cost = len(candidate)
        else:
            part = parts.part_of[k]
            cost = sum(1 for i in parts.members[part] if kept[i]) - 1
            if part not in judged:
                cost += parts.setup_cost
        if budget is not None and validated + cost > budget:
            cut = "budget"
            break
        tries += 1
        validated += cost
        if parts is not None:
            judged.add(parts.part_of[k])
        if parts is None:
            ok = is_valid(Plan(items=candidate))
        else:
            ok = parts.valid_without(k, kept, is_valid)
        if ok:
            kept[k] = False
    if report is not None:
        report.update(tries=tries, dropped=kept.count(False), validated=validated, cut=cut)
    if all(kept):
        return plan
    return Plan(items=[it for i, it in enumerate(items) if kept[i]])
