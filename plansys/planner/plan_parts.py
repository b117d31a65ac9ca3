"""The independent parts of a valid plan, so that leaving one action out is judged on its part.

Two actions of a plan are in one *part* when they touch (read or write) a fact or fluent some
action of the plan writes, or are joined so through others; a goal conjunct joins the parts
that write what it reads. Facts only ever added, unconditionally, and read by no action and
by the goal only as plain atoms (*monotone*: a road trip's ``visited``) join nothing: such a
goal fact holds at the end while one action adding it is left (or it held at the start).

Why it is the same verdict: actions of different parts share no changing fact or fluent, so
the state one part's conditions read evolves by that part's actions alone (what no action
writes stays as it started); no two parts can conflict at a happening; the plan without
action ``k`` is valid iff ``k``'s part without ``k`` is valid against the goal conjuncts of
that part, and each monotone goal fact ``k`` adds keeps another adder. The rest is valid as
it was (the plan was). When a key has a wildcard (a quantifier), the domain has derived
predicates or the problem timed literals, there are no parts (callers validate the whole
plan). Why: :func:`~plansys.planner.reschedule.drop_redundant` validated the whole plan per
candidate (road trip over 441 waypoints: 516 actions, 31 ms each, 194 candidates), so it ran
out of its time, and where it stopped depended on the machine's load.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from plansys.pddl import model as m


def _conjuncts(f: m.Formula) -> list[m.Formula]:
    if isinstance(f, m.And):
        return [c for a in f.args for c in _conjuncts(a)]
    return [f]


def _unconditional(effs) -> bool:
    return all(isinstance(e, (m.AddEffect, m.DeleteEffect, m.NumericEffect)) for e in effs)


class PlanParts:
    """The parts of a valid plan's ``items`` (in start order) for ``problem``; build with
    :func:`plan_parts`. ``members[p]``: the indexes of part ``p`` in start order;
    ``part_of[k]``: the part of action ``k``; ``problems[p]``: ``problem`` with part ``p``'s
    goal conjuncts as its goal. ``setup_cost``: what judging a part the first time costs beyond
    its actions, in actions validated (its problem's initial world is built: about a tenth of
    an action a fact or fluent)."""

    def __init__(self, items: list, part_of: list[int], problems: list, adds: dict[int, list], adders: dict):
        self.items = items
        first = problems[0] if problems else None
        self.setup_cost = 0 if first is None else (len(first.init_facts) + len(first.init_fluents)) // 10
        self.part_of = part_of
        self.members: list[list[int]] = [[] for _ in problems]
        for k, p in enumerate(part_of):
            self.members[p].append(k)
        self.problems = problems
        self._adds = adds  # action -> the monotone goal facts it adds (false at the start)
        self._adders = adders  # monotone goal fact -> how many kept actions add it

    def valid_without(self, k: int, kept: list[bool], validate: Callable[[m.Problem, list], bool]) -> bool:
        """Whether the plan of the ``kept`` actions without ``k`` is valid (the plan of the
        kept actions is), judged by ``validate(problem, items)`` on ``k``'s part alone.
        When it is, ``k`` is recorded as left out (``kept`` itself is the caller's)."""
        goal_facts = self._adds.get(k, ())
        if any(self._adders[f] <= 1 for f in goal_facts):
            return False
        p = self.part_of[k]
        rest = [self.items[i] for i in self.members[p] if kept[i] and i != k]
        if not validate(self.problems[p], rest):
            return False
        for f in goal_facts:
            self._adders[f] -= 1
        return True


def plan_parts(domain: m.Domain, problem: m.Problem, items: list) -> PlanParts | None:
    """The parts of the valid plan ``items`` (in start order), or None when there are none to
    tell apart (see the module docstring: a wildcard key, derived predicates, timed literals,
    an unknown action)."""
    from plansys.planner.reschedule import _formula_reads, read_write_sets

    if domain.derived or problem.timed_literals:
        return None
    rws = []
    monotone_bad: set = set()  # keys read, deleted or conditionally written somewhere
    written: set = set()
    for it in items:
        act = domain.durative_actions.get(it.name) or domain.actions.get(it.name)
        if act is None:
            return None
        r, w = read_write_sets(domain, it.name, it.args)
        if any(None in key[2] for key in r | w):
            return None
        rws.append((r, w))
        written |= w
        monotone_bad |= r
        effs = (
            (*act.effects_start, *act.effects_end) if isinstance(act, m.DurativeActionDecl) else act.effects
        )
        if not _unconditional(effs):
            monotone_bad |= w
            continue
        sub = {p.name: a for p, a in zip(act.params, it.args)}
        for e in effs:
            if isinstance(e, m.DeleteEffect):
                monotone_bad.add(("p", e.atom.predicate, tuple(sub.get(t.name, t.name) for t in e.atom.args)))
    goal = _conjuncts(problem.goal)
    goal_keys: list[tuple] = []  # per conjunct: its monotone fact, or None
    for c in goal:
        reads: set = set()
        _formula_reads(c, {}, domain, reads)
        if any(None in key[2] for key in reads):
            return None
        if isinstance(c, m.Atom):
            goal_keys.append(next(iter(reads)))
        else:
            goal_keys.append(None)
            monotone_bad |= reads
    monotone = {key for key in written if key[0] == "p" and key not in monotone_bad}

    parent = list(range(len(items)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(a: int, b: int) -> None:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)

    first: dict = {}  # a written, non-monotone key -> the first action touching it
    writers: dict = {}  # key -> an action writing it
    for k, (r, w) in enumerate(rws):
        for key in r | w:
            if key in written and key not in monotone:
                union(first.setdefault(key, k), k)
        for key in w:
            writers.setdefault(key, k)
    # goal conjuncts: each joins the parts writing what it reads
    owner: list[int | None] = []
    for c, mono in zip(goal, goal_keys):
        if mono is not None and mono in monotone:
            owner.append(None)
            continue
        reads = set()
        _formula_reads(c, {}, domain, reads)
        ks = [writers[key] for key in reads if key in writers]
        for k in ks[1:]:
            union(ks[0], k)
        owner.append(ks[0] if ks else None)  # None: nothing writes it, it holds as it started
    roots: dict[int, int] = {}
    part_of = [roots.setdefault(find(k), len(roots)) for k in range(len(items))]
    conj: list[list[m.Formula]] = [[] for _ in roots]
    for c, k in zip(goal, owner):
        if k is not None:
            conj[part_of[k]].append(c)
    problems = [dataclasses.replace(problem, goal=m.And(tuple(cs))) for cs in conj]
    init = {g.key() for g in problem.init_facts}
    adds: dict[int, list] = {}
    adders: dict = {}
    goal_monotone = {key for key in goal_keys if key is not None and key in monotone}
    for k, (_, w) in enumerate(rws):
        for key in w:
            if key in goal_monotone and (key[1], *key[2]) not in init:
                adds.setdefault(k, []).append(key)
                adders[key] = adders.get(key, 0) + 1
    return PlanParts(items, part_of, problems, adds, adders)
