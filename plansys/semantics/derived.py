"""Derived predicates (``:derived``): a stratified least fixpoint, cached per state version.

Why a fixpoint: rules may be recursive (``(reachable ?a ?b)`` from ``connected`` and
``reachable``), so "evaluate the body" alone is not a definition; the meaning of a
stratified rule set is its least model. We split the derived predicates into strata
(strongly connected components of the dependency graph, in dependency order); a
predicate may only depend *negatively* (under ``not`` after NNF) on lower strata,
otherwise the domain is rejected. Each stratum is saturated by naive iteration over
the ground heads (objects of the head parameter types from the state's universe).

The result, the set of true derived atoms, is computed on demand - only the strata
the asked predicate depends on - the first time a condition asks in a state, and cached in ``state.cache`` keyed by the state's (and the
universe's) version, so repeated checks in an unchanged state are dictionary lookups.
A rule body that reads an undefined fluent simply does not fire for that grounding.
Standard library only.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import product

from plansys.errors import PDDLSemanticError
from plansys.pddl.model import DerivedDecl
from plansys.pddl.visit import signed_atoms
from plansys.semantics.state import State, Universe


class _Rule:
    __slots__ = ("head", "types", "cond")

    def __init__(self, head: str, types: tuple[tuple[str, ...], ...], cond) -> None:
        self.head = head
        self.types = types
        self.cond = cond


class DerivedPredicates:
    """The compiled ``:derived`` rules of a domain.

    ``facts(state)`` is the set of true derived atoms (keys like facts);
    ``holds(state, key)`` tests one. ``strata`` lists the predicate groups in evaluation
    order.
    """

    def __init__(
        self, rules: Mapping[str, tuple[DerivedDecl, ...]], universe: Universe | None = None
    ) -> None:
        from plansys.semantics.evaluator import compile_condition

        self.universe = universe
        self._names = frozenset(rules)
        self._rules: dict[str, list[_Rule]] = {}
        graph: dict[str, list[tuple[str, bool]]] = {}
        for pred, decls in rules.items():
            compiled = []
            edges: list[tuple[str, bool]] = []
            for decl in decls:
                params = decl.predicate.params
                cond = compile_condition(decl.body, tuple(p.name for p in params), universe, derived=self)
                compiled.append(_Rule(pred, tuple(tuple(p.types) for p in params), cond))
                edges += [
                    (a.predicate, pos) for a, pos in signed_atoms(decl.body) if a.predicate in self._names
                ]
            self._rules[pred] = compiled
            graph[pred] = edges
        self.strata: list[tuple[str, ...]] = []
        self._recursive: list[bool] = []
        for comp in _sccs(graph):
            members = set(comp)
            for p in comp:
                for q, pos in graph[p]:
                    if q in members and not pos:
                        raise PDDLSemanticError(
                            f"derived predicates are not stratified: {p} depends negatively on {q} "
                            "in the same recursive group"
                        )
            self.strata.append(tuple(comp))
            self._recursive.append(len(comp) > 1 or any(q == comp[0] for q, _ in graph[comp[0]]))
        self._stratum_of = {p: i for i, comp in enumerate(self.strata) for p in comp}
        self._all = tuple(range(len(self.strata)))
        self._needs: dict[str, tuple[int, ...]] = {}
        for p in self._names:
            seen, todo = set(), [p]
            while todo:
                q = todo.pop()
                if q in seen:
                    continue
                seen.add(q)
                todo.extend(r for r, _ in graph[q])
            self._needs[p] = tuple(sorted({self._stratum_of[q] for q in seen}))

    def is_derived(self, predicate: str) -> bool:
        return predicate in self._names

    def predicates(self) -> frozenset[str]:
        return self._names

    def holds(self, state: State, key: tuple) -> bool:
        return key in self.facts(state, key[0])

    def facts(self, state: State, predicate: str | None = None) -> set[tuple]:
        """The true derived atoms in ``state``: of every derived predicate, or (on demand)
        at least of ``predicate`` and the strata it depends on. Cached per state and
        universe version; strata computed once per version are not recomputed.

        While a stratum saturates, nested look-ups from rule bodies see the partial set;
        stratification makes that sound (lower strata are complete, the current one only
        grows)."""
        u = state.universe if state.universe is not None else self.universe
        uver = u.version if u is not None else -1
        entry = state.cache.get(id(self))
        if entry is None or entry[0] != state.version or entry[1] != uver or entry[3] is not u:
            entry = (state.version, uver, set(), u, set())
            state.cache[id(self)] = entry
        working, done = entry[2], entry[4]
        needed = self._all if predicate is None else self._needs.get(predicate, ())
        if len(done) >= len(self.strata) or all(i in done for i in needed):
            return working
        try:
            for i in needed:
                if i not in done:
                    done.add(i)  # before saturating: nested look-ups must not re-enter
                    self._saturate(state, u, self.strata[i], self._recursive[i], working)
        except BaseException:
            state.cache.pop(id(self), None)
            raise
        return working

    def _saturate(self, state: State, u: Universe | None, stratum, recursive: bool, working: set) -> None:
        changed = True
        while changed:
            changed = False
            for pred in stratum:
                for rule in self._rules[pred]:
                    doms = [u.objects_of_type(t) if u is not None else () for t in rule.types]
                    holds = rule.cond.holds
                    for combo in product(*doms):
                        key = (pred, *combo)
                        if key in working:
                            continue
                        if holds(state, combo):
                            working.add(key)
                            changed = True
            if not recursive:
                break


def _sccs(graph: dict[str, list[tuple[str, bool]]]) -> list[list[str]]:
    """Tarjan's algorithm (iterative); components come out dependencies first."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    counter = 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(graph[root]))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, it = work[-1]
            advanced = False
            for w, _ in it:
                if w not in graph:
                    continue
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(graph[w])))
                    advanced = True
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                out.append(comp)
    return out
