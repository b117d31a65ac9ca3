"""Path abstraction: a subproblem plans moves between the places it cares about as single
steps, expanded to the real moves along the places' graph afterwards.

The *movement analysis* (:func:`movement`) decides whether it is sound: a schema moves an
agent between two places of a graph type and does nothing else. Its parameters are the
agent and the two places; its conditions are the agent's location at the first place, the
graph's edge between the two, and formulas that mention neither place nor the location
predicate; its effects delete the location at the first place and add it at the second; its
duration is a constant; and no other schema changes the location (a jump, PlanSys2 simple's
``askcharge`` to any charging point, would look dearer to the subproblem's planner than a
single abstract step that stands for a long walk). A walk along the graph then reaches every place the single step
reaches, with the same conditions holding at every step (nothing else changes, and what the
other conditions read is only the agent's own facts, which the walk leaves alone), ending in
the same state. The subproblem gets an edge between every two of its places (:data:`ABSTRACT_MAX`
at most); each step the subplan takes along an edge that is not in the graph is replaced by
the walk through the region's tree, one real move per edge, and the subplan is re-timed one
action after another. The merged plan is validated as a whole, as always.

Why: Kairos's search time on a subproblem grows with the length of its plan, and walking a
grid is most of it (cooking at 10,000 objects, one robot, two dishes: 500 moves, 150-400 ms).
"""

from __future__ import annotations

from dataclasses import dataclass

from plansys.pddl import model as m
from plansys.planner.passes.lifted import conditions, needed_atoms
from plansys.planner.passes.roles import Roles, _param_type
from plansys.planner.passes.statics import Statics, actions, all_effects

ABSTRACT_MAX = 24  # at most this many places in an abstracted subproblem (edges: their pairs)
ABSTRACT_GOAL_PLACES = 2  # and at most this many of them subgoals are at


@dataclass(frozen=True, slots=True)
class Movement:
    """A schema that only moves an agent along a graph (see the module docstring)."""

    action: str
    agent: int  # parameter positions
    source: int
    target: int
    location: str
    graph: str
    place_type: str
    duration: float


def _mentions(f, names: set[str]) -> bool:
    """Does formula or expression ``f`` mention a variable in ``names``?"""
    if isinstance(f, m.Variable):
        return f.name in names
    if isinstance(f, (m.Atom, m.FluentExpr)):
        return any(_mentions(t, names) for t in f.args)
    if isinstance(f, (m.And, m.Or)):
        return any(_mentions(g, names) for g in f.args)
    if isinstance(f, m.Not):
        return _mentions(f.arg, names)
    if isinstance(f, m.Negate):
        return _mentions(f.arg, names)
    if isinstance(f, (m.Compare, m.BinaryOp)):
        return _mentions(f.left, names) or _mentions(f.right, names)
    if isinstance(f, m.Equals):
        return _mentions(f.left, names) or _mentions(f.right, names)
    if isinstance(f, m.Imply):
        return _mentions(f.antecedent, names) or _mentions(f.consequent, names)
    if isinstance(f, (m.Exists, m.Forall)):
        return _mentions(f.body, names - {p.name for p in f.params})
    return False


def _predicates(f, out: set[str]) -> None:
    if isinstance(f, m.Atom):
        out.add(f.predicate)
    elif isinstance(f, (m.And, m.Or)):
        for g in f.args:
            _predicates(g, out)
    elif isinstance(f, m.Not):
        _predicates(f.arg, out)
    elif isinstance(f, m.Imply):
        _predicates(f.antecedent, out)
        _predicates(f.consequent, out)
    elif isinstance(f, (m.Exists, m.Forall)):
        _predicates(f.body, out)


def _conjuncts(f) -> list:
    return [c for g in f.args for c in _conjuncts(g)] if isinstance(f, m.And) else [f]


def movement(domain: m.Domain, roles: Roles, st: Statics) -> Movement | None:
    """The domain's pure movement schema, when it has one (see the module docstring)."""
    if roles.agent_type is None or roles.location is None:
        return None
    agent_types = roles.universe.subtypes(roles.agent_type)
    for a in actions(domain):
        if len(a.params) != 3:
            continue
        types = [_param_type(p) for p in a.params]
        agent = [k for k, t in enumerate(types) if t in agent_types]
        places = [k for k, t in enumerate(types) if t in roles.graphs]
        if len(agent) != 1 or len(places) != 2 or types[places[0]] != types[places[1]]:
            continue
        graph = roles.graphs[types[places[0]]]
        names = [p.name for p in a.params]
        if _other_movers(domain, a.name, roles.location):
            return None  # another way to move (a jump) would look dearer than abstract steps
        got = _check(a, names, agent[0], places, roles.location, graph.predicate, st)
        if got is not None:
            source, target, duration = got
            return Movement(
                a.name, agent[0], source, target, roles.location, graph.predicate, graph.type, duration
            )
    return None


def _other_movers(domain: m.Domain, name: str, location: str) -> bool:
    """Does a schema other than ``name`` change the ``location`` predicate?"""
    for a in actions(domain):
        if a.name == name:
            continue
        for e in all_effects(a):
            if isinstance(e, (m.AddEffect, m.DeleteEffect)) and e.atom.predicate == location:
                return True
    return False


def _check(a, names, agent: int, places: list[int], location: str, graph: str, st: Statics):
    """(source, target, duration) when ``a`` is a pure move, else None."""
    r = names[agent]
    atoms = needed_atoms(a)
    source = next(
        (k for k in places for at in atoms if at.predicate == location and _vars(at) == [r, names[k]]), None
    )
    if source is None:
        return None
    target = places[1] if source == places[0] else places[0]
    x, y = names[source], names[target]
    if not any(at.predicate == graph and _vars(at) == [x, y] for at in atoms):
        return None
    for f in conditions(a):
        for c in _conjuncts(f):
            if isinstance(c, m.Atom) and c.predicate in (location, graph) and _vars(c) in ([r, x], [x, y]):
                continue
            used: set[str] = set()
            _predicates(c, used)
            if location in used or _mentions(c, {x, y}):
                return None
    effects = all_effects(a)
    expected = {("del", location, r, x), ("add", location, r, y)}
    seen = set()
    for e in effects:
        if isinstance(e, m.DeleteEffect):
            seen.add(("del", e.atom.predicate, *_vars(e.atom)))
        elif isinstance(e, m.AddEffect):
            seen.add(("add", e.atom.predicate, *_vars(e.atom)))
        else:
            return None
    if seen != expected:
        return None
    if isinstance(a, m.DurativeActionDecl):
        if len(a.duration) != 1 or a.duration[0].op != "=" or not isinstance(a.duration[0].value, m.Number):
            return None
        duration = float(a.duration[0].value.value)
    else:
        duration = 0.0
    if graph not in st.static_predicates:
        return None
    return source, target, duration


def _vars(atom: m.Atom) -> list[str | None]:
    return [t.name if isinstance(t, m.Variable) else None for t in atom.args]


def tree_path(a: str, b: str, parent: dict[str, str | None]) -> list[str]:
    """The places from ``a`` to ``b`` through the tree ``parent`` (both in it)."""
    up_a = [a]
    while parent.get(up_a[-1]) is not None:
        up_a.append(parent[up_a[-1]])
    depth = {node: k for k, node in enumerate(up_a)}
    up_b = [b]
    while up_b[-1] not in depth:
        up_b.append(parent[up_b[-1]])
    lca = up_b[-1]
    return up_a[: depth[lca] + 1] + list(reversed(up_b[:-1]))


def shortest_path(a: str, b: str, adjacent: dict[str, list[str]]) -> list[str] | None:
    """The places of a shortest walk from ``a`` to ``b`` (breadth-first), or None."""
    if a == b:
        return [a]
    parent: dict[str, str | None] = {a: None}
    frontier = [a]
    while frontier:
        nxt_frontier = []
        for node in frontier:
            for nxt in adjacent.get(node, ()):
                if nxt in parent:
                    continue
                parent[nxt] = node
                if nxt == b:
                    walk = [b]
                    while parent[walk[-1]] is not None:
                        walk.append(parent[walk[-1]])
                    return walk[::-1]
                nxt_frontier.append(nxt)
        frontier = nxt_frontier
    return None


def _walk_back(tree: dict[str, str | None], b: str) -> list[str]:
    walk = [b]
    while tree[walk[-1]] is not None:
        walk.append(tree[walk[-1]])
    return walk[::-1]


MAX_TREE_ENTRIES = 250_000


class Walks:
    """:func:`shortest_path` on one graph, a source's whole breadth-first tree kept once a walk
    from it is asked for the second time (at most ``max_trees`` trees, and at most
    ``MAX_TREE_ENTRIES`` places in all: ~40 MB). The same walks as
    :func:`shortest_path`: a breadth-first search that stops at ``b`` gives every place it
    reached, ``b`` among them, the parent the whole search gives it.

    Why: the walks an agent's plan is expanded to start again and again at the few places
    where it acts (the stoves): cooking at 5,000 objects, 5,970 searches, 6 s of CPU."""

    def __init__(self, adjacent: dict[str, list[str]], max_trees: int = 64) -> None:
        self.adjacent = adjacent
        self.max_trees = max(1, min(max_trees, MAX_TREE_ENTRIES // max(1, len(adjacent))))
        self.trees: dict[str, dict[str, str | None]] = {}
        self.asked: set[str] = set()

    def path(self, a: str, b: str) -> list[str] | None:
        tree = self.trees.get(a)
        if tree is None:
            if a not in self.asked or len(self.trees) >= self.max_trees:
                self.asked.add(a)
                return shortest_path(a, b, self.adjacent)
            tree = self.trees[a] = {a: None}
            frontier = [a]
            while frontier:
                nxt_frontier = []
                for node in frontier:
                    for nxt in self.adjacent.get(node, ()):
                        if nxt not in tree:
                            tree[nxt] = node
                            nxt_frontier.append(nxt)
                frontier = nxt_frontier
        if a == b:
            return [a]
        return _walk_back(tree, b) if b in tree else None


def expand(
    plan,
    mv: Movement,
    real: dict[str, list[str]],
    parent: dict[str, str | None],
    eps: float,
    walks: Walks | None = None,
):
    """``plan`` (of an abstracted subproblem) with every run of the agent's consecutive
    steps (no other action between them) replaced by one shortest walk from the run's first
    place to its last (through ``parent``'s tree when there is none; nothing when the run
    ends where it began), re-timed one action after another.

    Why the runs: every abstract edge costs the subproblem's planner the same, so its tour may
    hop through places it does nothing at (cooking at 1,000 objects: 12,910 real moves, 8,934
    along the shortest walks between the places where something is done). Sound for the
    reason the abstraction is (module docstring): a move changes only the agent's location,
    so the run's walk and the shortest walk leave the same state, and nothing acts between.
    ``walks``: the searches on ``real``, shared across calls (:class:`Walks`)."""
    from plansys.planner.plan import Plan, PlanItem

    out = []
    t = 0.0
    ordered = sorted(plan.items, key=lambda i: i.start)
    k = 0
    while k < len(ordered):
        it = ordered[k]
        args = list(it.args)
        if it.name != mv.action:
            out.append(PlanItem.of(t, it.name, args, it.duration))
            t += it.duration + eps
            k += 1
            continue
        end = k + 1  # the run: this agent's moves with nothing between them
        while (
            end < len(ordered)
            and ordered[end].name == mv.action
            and ordered[end].args[mv.agent] == args[mv.agent]
            and ordered[end].args[mv.source] == ordered[end - 1].args[mv.target]
        ):
            end += 1
        source, target = args[mv.source], ordered[end - 1].args[mv.target]
        k = end
        if source == target:
            continue
        walk = (
            walks.path(source, target) if walks is not None else shortest_path(source, target, real)
        ) or tree_path(source, target, parent)
        for u, v in zip(walk, walk[1:]):
            step = list(args)
            step[mv.source], step[mv.target] = u, v
            out.append(PlanItem.of(t, it.name, step, mv.duration))
            t += mv.duration + eps
    return Plan.of(out)
