"""Which actions of a plan the goal surely needs: its sole supports, and theirs, and so on.

An action *supports* a condition when it makes a fact true that was false just before it,
and that condition (a positive atom of a conjunction of another action, or of the goal) reads
the fact before any other action adds it again: leaving the action out leaves the fact false
there, so the condition fails. The *needed* actions are the goal's supports, the supports of
their conditions, and so on; while they are all in the plan, leaving out any one of them
alone breaks the plan. The others may be needed too (for a number, or only until a later
unneeded action goes). Happenings are taken in time order (an action's start effects at its
start, its end effects at its end; over-all conditions read just after the start). Only
unconditional add and delete effects and positive atoms of conjunctions are followed:
anything else (conditional or quantified effects, disjunctions, numbers) makes no action
needed, so the answer may miss needed actions but a needed one is needed on every plan the
tracked effects describe.

Why: :func:`~plansys.planner.reschedule.drop_redundant` validates the whole plan once per
action it tries to leave out (a 3,239-action patrol plan: 50 ms each, 17 tries in the 1 s it
was given, none of them removable); the actions this pass names need no try (every action
of that plan), which leaves the tries for the candidates (a car refuelling where no later
drive needs it: numbers, never named here).
"""

from __future__ import annotations

from collections.abc import Iterable

from plansys.pddl import model as m

_READ, _WRITE, _OVERALL = 0, 1, 2  # phases of a happening: conditions, effects, over-all start


def _atoms(f: m.Formula, sub: dict[str, str], out: list[tuple]) -> None:
    """The ground positive atoms of ``f``'s top-level conjunction into ``out``."""
    if isinstance(f, m.And):
        for a in f.args:
            _atoms(a, sub, out)
    elif isinstance(f, m.Atom):
        args = []
        for t in f.args:
            name = sub.get(t.name) if isinstance(t, m.Variable) else t.name
            if name is None:
                return
            args.append(name)
        out.append((f.predicate, *args))


def _effects(effs: Iterable, sub: dict[str, str]) -> tuple[list[tuple], list[tuple]]:
    """(adds, deletes) among the unconditional effects ``effs``, ground."""
    adds: list[tuple] = []
    dels: list[tuple] = []
    for e in effs:
        if isinstance(e, (m.AddEffect, m.DeleteEffect)):
            got: list[tuple] = []
            _atoms(e.atom, sub, got)
            (adds if isinstance(e, m.AddEffect) else dels).extend(got)
    return adds, dels


def needed_actions(domain: m.Domain, problem: m.Problem, items: list) -> set[int]:
    """Indexes into ``items`` (plan items: start, name, args, duration) of the actions
    ``problem``'s goal surely needs (see the module docstring); an unknown action name makes
    none needed."""
    events: list[tuple] = []  # (time, phase, index, reads, adds, deletes)
    for k, it in enumerate(items):
        act = domain.durative_actions.get(it.name) or domain.actions.get(it.name)
        if act is None:
            return set()
        sub = {p.name: a for p, a in zip(act.params, it.args)}
        if isinstance(act, m.DurativeActionDecl):
            end = it.start + it.duration
            r0: list[tuple] = []
            _atoms(act.condition_start, sub, r0)
            events.append((it.start, _READ, k, r0, (), ()))
            events.append((it.start, _WRITE, k, (), *_effects(act.effects_start, sub)))
            over: list[tuple] = []
            _atoms(act.condition_overall, sub, over)
            if over:
                events.append((it.start, _OVERALL, k, over, (), ()))
            r1: list[tuple] = list(over)
            _atoms(act.condition_end, sub, r1)
            events.append((end, _READ, k, r1, (), ()))
            events.append((end, _WRITE, k, (), *_effects(act.effects_end, sub)))
        else:
            r: list[tuple] = []
            _atoms(act.precondition, sub, r)
            events.append((it.start, _READ, k, r, (), ()))
            events.append((it.start, _WRITE, k, (), *_effects(act.effects, sub)))
    events.sort(key=lambda e: (e[0], e[1], e[2]))
    true = {g.key() for g in problem.init_facts}
    support: dict[tuple, int] = {}  # fact -> the action that made it true from false, last
    supporters: dict[int, set[int]] = {}  # action -> the actions its conditions need
    for _, _, k, reads, adds, dels in events:
        for f in reads:
            s = support.get(f)
            if s is not None and s != k:
                supporters.setdefault(k, set()).add(s)
        if not (adds or dels):
            continue
        was = {f for f in adds if f in true}
        for f in dels:
            true.discard(f)
            support.pop(f, None)
        for f in adds:
            true.add(f)
            if f in was:
                support.pop(f, None)  # true already: leaving this action out keeps it true
            else:
                support[f] = k
    goal: list[tuple] = []
    _atoms(problem.goal, {}, goal)
    todo = [s for s in (support.get(f) for f in goal) if s is not None]
    needed: set[int] = set()
    while todo:  # the goal's supporters, their supporters, and so on
        k = todo.pop()
        if k not in needed:
            needed.add(k)
            todo.extend(supporters.get(k, ()))
    return needed
