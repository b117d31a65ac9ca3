"""Dialog requests -> knowledge-base facts -> replanning (the PDDL side of scenario 2).

Why facts and goals instead of calling move_away directly: the point of the PDDL layer is
that the *planner* decides what to do. A request "move away" from person1 becomes the
fact ``(pending_move_away person1 reqN)`` and the goal conjunct ``(answered reqN)``, written
in one KB transaction; the executor then misses its goal (or, when idle, the mission
starts a new execution) and the planner inserts ``move_away`` because it is the only
action that achieves ``(answered reqN)``. A request heard while earlier ones still wait
also gets ``(ahead reqK reqN)`` for each of them, so the plan answers them in the order
heard (the domain's rule).

The non-adaptive robot of the study hears the requests and does not write them to the
knowledge base, so nothing changes in its behaviour.
"""

from __future__ import annotations

from typing import Any

from plansys.pddl.model import And, Atom, ObjectRef

REQUEST_TYPE = "request"


def make_dialog_skill(world: Any, script: list[Any], registry: Any = None) -> Any:
    """Create the ``dialog`` skill plugin for the world's person and route its requests to
    ``world.hear`` (which feeds both the BT leaves and :class:`DialogBridge`)."""
    from plansys.skills_api import SkillRegistry

    reg = registry or SkillRegistry.discover()
    skill = reg.create(
        "dialog",
        world.sim,
        person_id=world.person_id("person1")
        if "person1" in world.people
        else next(iter(world.people.values())),
        script=script,
    )
    skill.subscribe(lambda req: world.hear(req.kind, req.person_id))
    return skill


class DialogBridge:
    """Writes every request the world hears into a ProblemExpert (adaptive robot only)."""

    def __init__(self, world: Any, problem_expert: Any, adaptive: bool = True) -> None:
        self.world = world
        self.pe = problem_expert
        self.adaptive = adaptive
        self.used: list[str] = []
        self.written: list[tuple[str, str, str]] = []  # (kind, person, request object)
        self._unsubscribe = world.on_request(self._heard)

    def close(self) -> None:
        self._unsubscribe()

    def _free_request(self) -> str:
        """A request object no fact and no goal conjunct names (declared, else a new one).
        Why from the knowledge base and not only :attr:`used`: a bridge made for a resumed
        mission starts with nothing used while the journal's requests are in the knowledge
        base; reusing one would merge two requests into one."""
        insts = self.pe.instances()
        named = {a for f in self.pe.state.facts for a in f[1:]} | _goal_objects(self.pe.goal)
        for name in sorted((n for n, t in insts.items() if t == REQUEST_TYPE), key=_natural):
            if name not in self.used and name not in named:
                return name
        n = len(insts) + 1
        while f"req{n}" in insts:
            n += 1
        self.pe.add_instance(f"req{n}", REQUEST_TYPE)
        return f"req{n}"

    def _heard(self, kind: str, person: str) -> None:
        if not self.adaptive:
            return
        with self.pe.caused_by("world", by="dialog", request=kind), self.pe.transaction():
            # a social_nav domain without the rule (a user's older copy) gets no ahead facts
            ordered = "ahead" in self.pe.de.predicates()
            waiting = _waiting_requests(self.pe.state.facts) if ordered else []
            q = self._free_request()
            self.used.append(q)
            self.pe.add_fact((f"pending_{kind}", person, q))
            for o in waiting:  # answered in the order heard (domains/social_nav.pddl: ahead)
                self.pe.add_fact(("ahead", o, q))
            goal = self.pe.goal
            conj = goal.args if isinstance(goal, And) else (goal,)
            self.pe.set_goal(And(tuple(conj) + (Atom("answered", (ObjectRef(q),)),)))
        self.written.append((kind, person, q))


PENDING = ("pending_move_away", "pending_get_close")


def _waiting_requests(facts: Any) -> list[str]:
    """The requests still waiting for their answer to start (a pending fact holds), in
    natural order; a request whose answer runs has lost its pending fact already."""
    return sorted({f[2] for f in facts if f[0] in PENDING and len(f) == 3}, key=_natural)


def _natural(name: str) -> tuple:
    import re

    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


def _goal_objects(goal: Any) -> set[str]:
    """The object names of a goal's atoms (a conjunction of atoms, as the bridge writes)."""
    conj = goal.args if isinstance(goal, And) else (goal,)
    return {a.name for g in conj if isinstance(g, Atom) for a in g.args if isinstance(a, ObjectRef)}
