"""Planning at scale by decomposition: the goal split into subproblems, each planned by
Kairos on the few objects it needs, the subplans merged into one temporal plan.

The passes (:mod:`plansys.planner.passes`) decide whether and how: the decomposition
analysis refuses goals it cannot split soundly (:func:`~plansys.planner.passes.decompose.refusal`);
the roles pass finds the agents and the places; each subgoal goes to an agent; each
subproblem keeps its agent, the objects its subgoals need and the ways between the places it
mentions (:mod:`~plansys.planner.passes.select`). The subproblems are planned in turn, each
from the state the earlier subplans leave (an *incremental goal agenda*: a subgoal an
earlier subproblem achieved and a later one undid is planned again), and each subplan is
checked by plansys's validator on its subproblem, which also gives the state it leaves.
The subplans, one after the other, are a valid plan; rescheduling it to the earliest starts
(:func:`~plansys.planner.reschedule.reschedule`: an action waits for what it reads or writes,
so agents that share nothing run at once and shared objects, a zone or a piece, are taken
in turn) gives the parallel plan, taken when valid. Every plan this strategy returns passed
:class:`~plansys.planner.validation.PlanCheck` on the full problem and Kairos's validator.

Why: a grounder that enumerates every combination of objects is the wall on large PlanSys2
problems (a factory of 40 robots and 400 cars: 64 million reachable facts), while each car,
each robot's trip, each waypoint needs a handful of objects.
"""

from __future__ import annotations

import gc
import time
from collections import deque
from dataclasses import replace

from plansys.pddl import model as m
from plansys.planner.kairos_engine import KairosSearch
from plansys.planner.outcome import Outcome
from plansys.planner.strategies.base import Task
from plansys.semantics.heap_trim import trim_heap

DECOMPOSE = "decompose"
STEP_EPS = 0.001  # between two subplans of the sequence
CHUNK = 2  # subgoals per subproblem (see passes.decompose)
# subgoals at places per subproblem, at least (one agent's tour). Why that many: fewer, larger
# tours are both faster and shorter (patrol at 1,000 objects, 11 robots, warm: 16 a tour 67
# subproblems, 1.0 s, makespan 1590.3; 128: 11 subproblems, 0.27 s, 1365.3; at 5,000 objects
# 4.6 -> 2.5 s, 3615.7 -> 3280.7), Kairos's time on one robot's tour of ~100 places ~7 ms
PLACE_CHUNK = 128
MAX_SUBPROBLEMS = 400  # the tours grow so that about this many are planned
SUBPROBLEM_LIMIT_S = (3.0, 10.0, 10.0, 10.0)  # at most this long for one subproblem's plan, by level
# a subproblem of several subgoals is split once Kairos has searched it SPLIT_FACTOR times as long
# as the median subproblem planned so far took (at least SPLIT_AFTER_MIN_S, once SPLIT_SAMPLES
# were planned): road trip at 10,000 objects, the 4 of 158 that found no plan in the 3 s took
# 12 s of its ~87 s, their halves a fraction of a second each; the median subproblem ~0.05 s.
# Both sides are the search thread's CPU seconds where the platform measures them (else wall
# seconds), so whether a subproblem is split does not follow the machine's load
SPLIT_FACTOR = 20.0
SPLIT_AFTER_MIN_S = 0.5
SPLIT_SAMPLES = 5
NUMERIC_PLACE_CHUNK = 4  # tours when conditions compare numbers (fuel): Kairos is slower there
MAX_REPAIRS = 50  # subgoals planned again after a later subproblem undid them
MAX_RETURN_PASSES = 3  # rounds of planning again the goals true at the start that subplans undid
REASSIGN = 3  # other agents tried for subgoals their agent cannot achieve
MAX_SHAPES = 4096  # subproblem shapes whose plans are kept for their copies
RESTRICT_SHARE = 0.8  # Kairos judges the merged plan on its objects when they are at most this share
# the merged plan's actions no subgoal needs (a car refuelling where it need not) are left out
# while at most REDUNDANT_BUDGET actions are validated in all (each candidate is judged on its
# independent part of the plan: planner.plan_parts), so the plan depends on the problem, not on
# the machine's speed; REDUNDANT_SHARE of the time left is only a safety net (the explanation
# says when it ended the pass)
REDUNDANT_BUDGET = 60_000  # road trip at 1,000 objects: 30,909 (1.3 s at load 8.8)
REDUNDANT_SHARE = 0.1
NEEDED_S_PER_ACTION = 3e-5  # planner.support.needed_actions's time (cooking: 10,313 actions 0.18 s)


class DecomposeStrategy:
    """The decomposition strategy (see the module docstring). ``memory_limit_mb``: each
    subproblem's Kairos search's limit. The outcome is ``unsupported`` (with the analysis's
    reason) when the goal does not decompose, ``error`` when a subproblem finds no plan at any
    level, ``timeout`` when the deadline comes first."""

    name = DECOMPOSE

    def __init__(self, memory_limit_mb: int) -> None:
        self.memory_limit_mb = memory_limit_mb

    def solve(self, task: Task) -> Outcome:
        t = time.monotonic()
        out = self._solve(task)
        out.time_s = time.monotonic() - t
        task.attempts.append(out)
        return out

    def _solve(self, task: Task) -> Outcome:
        from plansys.planner.passes.decompose import decompose, refusal
        from plansys.planner.passes.lifted import quantified_types
        from plansys.planner.passes.roles import roles
        from plansys.planner.passes.select import FactIndex, Selector
        from plansys.planner.passes.statics import statics

        domain, problem = task.domain, task.problem
        why = refusal(domain, problem)
        if why is not None:
            return Outcome("unsupported", DECOMPOSE, message=f"not decomposed: {why}", searched=False)
        lines = [
            f"task: {len(problem.objects)} objects, {len(problem.init_facts)} facts, "
            f"{len(problem.init_fluents)} fluents"
        ]
        st = statics(domain)
        lines.append(st.explain())
        r = roles(domain, problem, st)
        lines.append(r.explain())
        whole = quantified_types(domain, problem.goal)
        if whole:
            lines.append(f"kept whole (quantified over): {', '.join(sorted(whole))}")
        n_goals = len(problem.goal.args) if hasattr(problem.goal, "args") else 1
        from plansys.planner.passes.lifted import needed_fluents

        numeric = any(
            needed_fluents(a) for a in (*domain.actions.values(), *domain.durative_actions.values())
        )
        tour = max(NUMERIC_PLACE_CHUNK if numeric else PLACE_CHUNK, -(-n_goals // MAX_SUBPROBLEMS))
        dec = decompose(problem, r, CHUNK, tour)
        lines += dec.lines
        from plansys.planner.passes.paths import movement

        mv = movement(domain, r, st)
        if mv is not None:
            lines.append(
                f"paths: {mv.action} only moves a {r.agent_type} along {mv.graph}: subproblems with few places "
                "plan steps between them, expanded to walks"
            )
        selector = Selector(domain, problem, r, whole, mv, dec.owner)
        run = _Agenda(task, selector, FactIndex(problem, selector.base), self.memory_limit_mb, lines)
        from plansys.semantics.gc_pause import paused_gc

        # the collector off while the subproblems are planned: each one's objects live on (the
        # world, the subplans) and the collector's walks of the heap they grow were about half
        # the CPU at 25,000 objects
        with paused_gc():
            try:
                return run.plan(dec.subtasks)
            finally:
                # what the agenda made moves to the oldest generation unscanned: resuming the
                # collector would otherwise start with a young collection of all of it (a
                # second and more past the deadline on a loaded machine, 25,000 objects)
                gc.freeze()
                gc.unfreeze()


class _Agenda:
    """One run of the goal agenda: subproblems in turn, the state carried from one to the next."""

    def __init__(self, task: Task, selector, world, memory_limit_mb: int, lines: list[str]) -> None:
        from plansys.planner.validation import domain_expert

        self.task, self.selector, self.world = task, selector, world
        self.memory_limit_mb = memory_limit_mb
        self.lines = lines
        self.de = domain_expert(task.domain)
        self.items: list = []
        self.offset = 0.0
        self.sizes: list[int] = []
        self.levels = [0, 0, 0, 0]
        self.abstracted = 0
        self.splits = 0
        self.gone: set[tuple] = set()  # the facts the last subplan made false
        self.reassigned = 0
        self.kairos_s = 0.0
        self.planned_s: list[float] = []  # Kairos's time on each subproblem it planned
        self.walks: dict = {}  # passes.paths.Walks of each place type's graph
        self.shapes: dict[tuple, tuple] = {}  # a plan for each subproblem shape planned (passes.shapes)
        self.reused = 0
        self.redundant: dict | None = None  # what drop_redundant did (see _lean)
        self.started = time.monotonic()

    def plan(self, subtasks) -> Outcome:
        from plansys.planner.passes.decompose import SubTask

        task = self.task
        queue = deque(subtasks)
        achieved: dict[tuple, object] = {}  # the subgoals achieved so far, by fact, in order
        repairs = 0
        count = 0
        # goals that hold at the start are no subtask; a subplan may undo them (a robot that
        # must be back at its base): once the queue is empty, those that no longer hold are
        # planned again, for the agent they name
        held = [g for g in dict.fromkeys(self._goal_facts()) if g.key() in self.world.facts]
        returned = passes = 0
        while True:
            if not queue:
                lost = [g for g in held if g.key() not in self.world.facts]
                if not lost:
                    break
                passes += 1
                if passes > MAX_RETURN_PASSES:
                    return self._fail("error", "goals true at the start kept being undone by other subgoals")
                returned += len(lost)
                queue.extend(self._by_agent(lost))
            if time.monotonic() >= task.deadline:
                return self._fail("timeout", f"the deadline came after {count} of the subproblems")
            sub = queue.popleft()
            count += 1
            got = self._subplan(sub, count)
            if got == "split":  # no plan for them together at the tightest level: halves first
                half = len(sub.goals) // 2
                queue.appendleft(SubTask(sub.agent, sub.goals[half:]))
                queue.appendleft(SubTask(sub.agent, sub.goals[:half]))
                self.splits += 1
                continue
            if isinstance(got, Outcome) and not sub.named and sub.agent is not None:
                got = self._other_agent(sub, count, got)
            if isinstance(got, Outcome):
                return got
            gone = self.gone
            hit = gone & achieved.keys() if gone else ()
            undone = [achieved.pop(k) for k in [k for k in achieved if k in hit]] if hit else []
            for g in sub.goals:
                achieved.setdefault(g.key(), g)
            if undone:
                repairs += len(undone)
                if repairs > MAX_REPAIRS:
                    return self._fail("error", f"subgoals kept undoing each other ({repairs} planned again)")
                queue.appendleft(SubTask(sub.agent, undone))
        if repairs:
            self.lines.append(f"agenda: {repairs} subgoals planned again after a later subproblem undid them")
        if returned:
            self.lines.append(
                f"agenda: {returned} goals true at the start planned again after subplans undid them"
            )
        return self._merge(count)

    def _goal_facts(self) -> list:
        from plansys.planner.passes.decompose import goal_facts

        return goal_facts(self.task.problem.goal) or []

    def _by_agent(self, goals: list) -> list:
        """``goals`` as subtasks: those naming an agent together for it, the others for none."""
        from plansys.planner.passes.decompose import SubTask

        agents = set(self.selector.roles.agents)
        mine: dict = {}
        for g in goals:
            agent = next((a for a in g.args if a in agents), None)
            mine.setdefault(agent, []).append(g)
        return [SubTask(a, gs, named=a is not None) for a, gs in mine.items()]

    def _subplan(self, sub, count: int):
        """Plan ``sub`` (escalating the selection level until a plan comes); progress the
        world; append the subplan to the sequence. An Outcome when it cannot."""
        from plansys.planner.kairos_engine import plan_from_kairos
        from plansys.planner.passes.select import LEVELS
        from plansys.planner.passes.shapes import (
            abstract_plan,
            abstract_state,
            concrete_plan,
            concrete_state,
            shape_of,
        )
        from plansys.semantics.validate import validate_plan

        why = ""
        for level in range(LEVELS):
            sel = self.selector.select(sub, self.world, level)
            if sel is None:  # too wide to be worth planning apart
                break
            problem, initial = self.selector.subproblem(sub, self.world, sel, f"sub{count}")
            shape = shape_of(problem)
            known = self.shapes.get(shape.key)
            final = None
            if known is not None:
                # a copy of a subproblem planned before: its plan and final state, renamed (the
                # copy's plan is that plan up to names, so it leaves that state up to names;
                # the merged plan is validated whole below)
                steps, end = known
                plan = concrete_plan(steps, shape)
                final = concrete_state(end, shape)
                self.reused += 1
            if final is None:
                kplan, why = self._kairos(
                    problem, self._limit(level, len(sub.goals)), SUBPROBLEM_LIMIT_S[level]
                )
                if kplan is None:
                    if time.monotonic() >= self.task.deadline:
                        return self._fail("timeout", f"subproblem {count}: {why}")
                    if level == 0 and len(sub.goals) > 1:
                        return "split"
                    continue
                plan = plan_from_kairos(kplan, True)
                rep = validate_plan(self.de, problem, plan)
                if not rep.ok:
                    why = f"Kairos's subplan failed plansys's validation: {rep.message}"
                    continue
                final = (rep.final_state.facts, rep.final_state.fluents)
                if len(self.shapes) < MAX_SHAPES:
                    self.shapes[shape.key] = (abstract_plan(plan, shape), abstract_state(final, shape))
            self.sizes.append(len(sel.keep))
            self.levels[level] += 1
            facts, fluents = final
            self.gone = self.world.replace_part(initial, facts - sel.fake if sel.fake else facts, fluents)
            if sel.fake:
                from plansys.planner.passes.paths import Walks, expand

                mv = self.selector.movement
                graph = self.selector.roles.graphs[mv.place_type]
                walks = self.walks.get(mv.place_type)
                if walks is None:
                    walks = self.walks[mv.place_type] = Walks(graph.adjacent)
                plan = expand(plan, mv, graph.adjacent, sel.tree, STEP_EPS, walks)
                self.abstracted += 1
            make = _item
            for it in plan.items:
                self.items.append(make(it.start + self.offset, it.name, it.args, it.duration))
            self.offset += plan.makespan + STEP_EPS
            return None
        goals = " ".join("(" + " ".join(g.key()) + ")" for g in sub.goals[:3])
        return self._fail(
            "error", f"no plan for subgoals {goals}{' ...' if len(sub.goals) > 3 else ''}: {why}"
        )

    def _limit(self, level: int, n_goals: int) -> float:
        """How long Kairos may search a subproblem of ``n_goals`` subgoals at ``level``: a
        splittable one at the tightest level ``SPLIT_FACTOR`` times the median so far (see
        ``SPLIT_FACTOR``; search CPU seconds where measured, see :meth:`_kairos`), within
        ``SUBPROBLEM_LIMIT_S``."""
        limit = SUBPROBLEM_LIMIT_S[level]
        if level == 0 and n_goals > 1 and len(self.planned_s) >= SPLIT_SAMPLES:
            median = sorted(self.planned_s)[len(self.planned_s) // 2]
            limit = min(limit, max(SPLIT_AFTER_MIN_S, SPLIT_FACTOR * median))
        return limit

    def _other_agent(self, sub, count: int, failed: Outcome):
        """``sub``'s subgoals planned for another agent (the next ``REASSIGN`` in order after
        its own) when its agent cannot achieve them from where the earlier subplans left it (a
        car whose fuel the last subplan spent); ``failed`` when none can."""
        from plansys.planner.passes.decompose import SubTask

        agents = self.selector.roles.agents
        start = agents.index(sub.agent) + 1 if sub.agent in agents else 0
        for other in [*agents[start:], *agents[:start]][:REASSIGN]:
            if other == sub.agent or time.monotonic() >= self.task.deadline:
                continue
            got = self._subplan(SubTask(other, sub.goals), count)
            if got is None:
                self.reassigned += 1
                return None
        return failed

    def _kairos(self, problem, limit_s: float, wall_s: float | None = None):
        """Kairos's first plan of a subproblem and why there is none: the search may use
        ``limit_s`` seconds of its thread's CPU time (where the platform measures it; else of
        wall time), and never more than ``wall_s`` (default ``limit_s``) wall seconds or past
        the task's deadline. Records the CPU (else wall) seconds a planned subproblem took in
        ``planned_s``.

        Why: the early split compares a subproblem's search with the median one (see
        ``SPLIT_FACTOR``); by the wall clock a loaded machine made more subproblems look slow,
        split them and changed the merged plan from run to run."""
        from plansys.planner.kairos_engine import KairosInputError, KairosOutOfTime, kairos_problem

        task = self.task
        t = time.monotonic()
        try:
            kp = kairos_problem(task.domain, problem, None, deadline=task.deadline)
        except (KairosInputError, KairosOutOfTime) as exc:
            return None, str(exc)
        wall = max(0.001, min(max(limit_s, wall_s or 0.0), task.deadline - time.monotonic()))
        search = KairosSearch(kp, timeout=wall, memory_limit_mb=self.memory_limit_mb, threads=1)
        try:
            kplan, out_of_budget = _first_within(search, limit_s, wall + 0.1)
            why = ""
            if kplan is None:
                if out_of_budget:
                    why = f"no plan in {limit_s:.2f} s of search"
                elif search.running():
                    why = "no plan in time"
                else:
                    why = search.outcome().message or "no plan"
            else:
                cpu = search.cpu_s()
                self.planned_s.append(cpu if cpu is not None else time.monotonic() - t)
            return kplan, why
        finally:
            search.abandon()
            self.kairos_s += time.monotonic() - t

    def _merge(self, count: int) -> Outcome:
        """The sequence of subplans, rescheduled, accepted by both validators."""
        from plansys.planner.kairos_engine import kairos_accepts
        from plansys.planner.plan import Plan

        task = self.task
        seq = Plan.of(self.items)
        self.items = []
        # what only the agenda needed goes before the merged plan is judged, and the heap
        # they held back to the system: the validations below then grow from less
        self.shapes.clear()
        self.world = None
        self.walks.clear()
        trim_heap()
        t = time.monotonic()
        try:
            verdict = task.check.accept(seq, sequentialised=True, deadline=task.deadline)
        except TimeoutError:
            return self._fail(
                "timeout", f"validating the merged plan of {len(seq)} actions did not end in time"
            )
        if not verdict.ok:
            return self._fail("error", f"the merged plan failed validation: {verdict.message}")
        merged = verdict.plan
        lean = self._lean(verdict, time.monotonic() - t)
        from plansys.planner.validation import VALIDATE_GRACE_S, within

        # the plan without what it does not need, else (Kairos rejects it) the merged plan
        # plansys's walks of the merged plan are done: their memos and the sequence go, and the
        # heap back to the system, before Kairos's parse and validation
        n_seq, seq_makespan = len(seq), seq.makespan
        del seq
        self.de.library.forget_ground()
        from plansys.planner.reschedule import forget_read_write_sets

        forget_read_write_sets()
        trim_heap()
        for chosen in [v for v in (lean, verdict) if v is not None]:
            verdict = chosen
            kp, judged = self._validation_problem(verdict.plan)
            if isinstance(kp, str):
                return self._fail("timeout", kp)
            try:
                accepted = within(
                    task.deadline + VALIDATE_GRACE_S, lambda v=verdict, k=kp: kairos_accepts(k, v.plan)
                )
            except TimeoutError:
                return self._fail(
                    "timeout", f"Kairos's validator did not end in time on the {len(verdict.plan)} actions"
                )
            if accepted:
                break
        if not accepted:
            return self._fail("error", "Kairos's validator rejects the merged plan")
        sizes = sorted(self.sizes)
        self.lines.append(
            f"subproblems: {count}, {self.reused} of them copies of one planned before (its plan renamed), "
            f"the others planned by Kairos in {self.kairos_s:.2f} s; objects per subproblem "
            f"median {sizes[len(sizes) // 2]}, largest {sizes[-1]} (of {len(task.problem.objects)}); "
            f"selection levels {self.levels}; {self.abstracted} planned on abstract paths; {self.splits} split; "
            f"{self.reassigned} given to another agent"
        )
        lines = f"merged: {n_seq} actions, sequence makespan {seq_makespan:.3f}, rescheduled {merged.makespan:.3f}"
        if verdict.plan is not merged:
            lines += f"; without the {len(merged) - len(verdict.plan)} actions it does not need {verdict.plan.makespan:.3f}"
        lines += self._redundant_line()
        self.lines.append(f"{lines}; validated by plansys and Kairos ({judged})")
        return Outcome(
            "solved",
            DECOMPOSE,
            verdict.plan,
            validated_by=(*verdict.validated_by, "kairos"),
            peak_concurrency=verdict.peak_concurrency,
            stats={"subproblems": count, "kairos_s": self.kairos_s},
            explain=self.lines,
        )

    def _redundant_line(self) -> str:
        """What the pass leaving out unneeded actions did, for the explanation ('' if none)."""
        r = self.redundant
        if r is None:
            return ""
        if r["tries"] == 0 and r["cut"] == "time":
            return (
                "; no action tried to leave out: the time limit was too near (this plan depends on the time)"
            )
        text = f"; {r['tries']} of {r['candidates']} candidates tried to leave out ({r['parts']} independent parts)"
        if r["cut"] == "time":
            text += ", stopped by the time limit (this plan depends on the machine's speed)"
        elif r["cut"] == "budget":
            text += f", stopped at the budget of {REDUNDANT_BUDGET} actions validated"
        return text

    def _lean(self, verdict, judged_s: float):
        """The merged plan without the actions it does not need
        (:func:`~plansys.planner.reschedule.drop_redundant`, each candidate judged on its
        independent part (:func:`~plansys.planner.plan_parts.plan_parts`), at most
        ``REDUNDANT_BUDGET`` actions validated; ``REDUNDANT_SHARE`` of the time left as a
        safety net), rescheduled, as its verdict from ``task.check``, when it is valid and
        shorter; else None. ``judged_s``: how long judging the merged plan took (no candidate
        is tried when one, after finding the actions not to try, would not fit the time). The
        actions the goal surely needs (:func:`~plansys.planner.support.needed_actions`) are
        not tried. What ended the pass goes into ``self.redundant``.

        Why: each subplan ends where its subproblem allows the next to begin (a car at a gas
        station, refuelled), and the sequence keeps every such step a later subplan made
        unnecessary; road trip over 441 waypoints: 516 actions, makespan 299.1 -> 472 actions,
        290.5 (Kairos alone on the whole problem: 278.2)."""
        from plansys.planner.plan import Plan
        from plansys.planner.reschedule import drop_redundant
        from plansys.planner.validation import domain_expert, native_report

        check = self.task.check
        now = time.monotonic()
        until = now + REDUNDANT_SHARE * max(0.0, self.task.deadline - now)
        plan = verdict.plan
        if now + judged_s + NEEDED_S_PER_ACTION * len(plan) >= until:
            self.redundant = {"cut": "time", "tries": 0}
            return None
        from plansys.planner.plan_parts import plan_parts
        from plansys.planner.support import needed_actions

        order = sorted(plan.items, key=lambda i: i.start)
        needed = needed_actions(self.task.domain, self.task.problem, order)
        if len(needed) == len(order):
            return None
        parts = plan_parts(self.task.domain, self.task.problem, order)
        if parts is None:
            is_valid = lambda p: check.native(p, expect_valid=False)[0]  # noqa: E731
        else:
            de = domain_expert(self.task.domain)
            is_valid = lambda problem, items: native_report(de, problem, Plan.of(items), False).ok  # noqa: E731
        report: dict = {
            "candidates": len(order) - len(needed),
            "parts": 0 if parts is None else len(parts.members),
        }
        lean = drop_redundant(
            plan, is_valid, until, needed, parts=parts, budget=REDUNDANT_BUDGET, report=report
        )
        self.redundant = report
        if lean is plan:
            return None
        try:
            got = check.accept(lean, sequentialised=True, deadline=self.task.deadline)
        except TimeoutError:
            return None
        if not got.ok or got.plan.makespan > plan.makespan - 1e-9:
            return None
        return got

    def _validation_problem(self, plan):
        """``(the problem Kairos's validator judges the merged plan on, parsed by Kairos, or why
        it cannot be; what that problem is)``: the full problem restricted to the objects the
        plan and the goal name and the objects every subproblem keeps, when that leaves out at
        least ``1 - RESTRICT_SHARE`` of them, and without the static facts and fluents none of
        the plan's actions reads (:func:`~plansys.planner.passes.relevant.static_reads`); the
        full problem as read when neither leaves anything out.

        Why it is the same verdict: the object restriction is the one each subproblem is (see
        :mod:`~plansys.planner.passes.select`): no quantifier loses objects and there are no
        derived predicates, so each action of the plan, the goal and the state they read mean
        the same in both; a static fact or fluent no action of the plan reads has no part in
        any state the plan is judged on (a quantified mention keeps its predicate whole). Why
        restrict: Kairos's validator takes time in proportion to the plan's happenings times
        the state's size (road trip at 5,000 objects, a 4,427-action plan: 11 s of CPU on the
        full problem), and most of a large state is static (the roads, their distances)."""
        from plansys.planner.kairos_engine import KairosInputError, KairosOutOfTime, kairos_problem
        from plansys.planner.passes.decompose import goal_facts
        from plansys.planner.passes.relevant import static_reads
        from plansys.planner.passes.select import FactIndex
        from plansys.planner.passes.statics import statics

        task = self.task
        problem = task.problem
        base = self.selector.base
        keep = set(base)
        goal = goal_facts(problem.goal) or ()
        for g in goal:
            keep.update(g.args)
        for it in plan.items:
            keep.update(it.args)
        if len(keep) > RESTRICT_SHARE * len(problem.objects):
            objects = problem.objects
            facts = {g.key() for g in problem.init_facts}
            fluents = dict(problem.init_fluents)
        else:
            objects = {n: o for n, o in problem.objects.items() if n in keep}
            facts, fluents = FactIndex(problem, base).restricted(keep)
        st = statics(task.domain)
        reads = static_reads(task.domain, st, plan.items)
        goal_keys = {g.key() for g in goal}
        n_facts, n_fluents = len(facts), len(fluents)
        static_p, static_f = st.static_predicates, st.static_functions
        facts = {k for k in facts if k[0] not in static_p or reads.keeps_fact(k) or k in goal_keys}
        fluents = {k: v for k, v in fluents.items() if k[0] not in static_f or reads.keeps_fluent(k)}
        dropped = (n_facts - len(facts)) + (n_fluents - len(fluents))
        if objects is problem.objects and not dropped:
            return self._full_kairos_problem(), "the full problem"
        restricted = replace(
            problem,
            objects=objects,
            init_facts=frozenset(m.GroundAtom(k[0], k[1:]) for k in facts),
            init_fluents=fluents,
            source=None,
        )
        what = (
            "the full problem"
            if objects is problem.objects
            else f"the problem on the {len(objects)} objects the plan and the goal name"
        )
        what += f" without the {dropped} static facts and fluents no action of the plan reads"
        try:
            return kairos_problem(task.domain, restricted, None, deadline=task.deadline + 0.2), what
        except KairosOutOfTime as exc:
            return f"Kairos's validator could not read the problem in time: {exc}", what
        except KairosInputError as exc:
            return f"Kairos's validator cannot read the problem: {exc}", what

    def _full_kairos_problem(self):
        """The full problem parsed by Kairos (for its validator), or why it cannot be."""
        from plansys.planner.kairos_engine import (
            KairosInputError,
            KairosOutOfTime,
            kairos_problem,
            source_texts,
        )

        task = self.task
        texts = task.texts if task.texts is not None else source_texts(task.domain, task.problem)
        try:
            return kairos_problem(task.domain, task.problem, texts, deadline=task.deadline + 0.2)
        except KairosOutOfTime as exc:
            return f"Kairos's validator could not read the problem in time: {exc}"
        except KairosInputError as exc:
            return f"Kairos's validator cannot read the problem: {exc}"

    def _fail(self, status: str, message: str) -> Outcome:
        return Outcome(status, DECOMPOSE, message=message, searched=False, explain=self.lines)


def _item(start: float, name: str, args, duration: float):
    from plansys.planner.plan import PlanItem

    return PlanItem.of(start, name, list(args), duration)


POLL_S = 0.02  # how often a search's CPU time is read against its budget


def _first_within(search, budget_s: float, wall_s: float) -> tuple[object | None, bool]:
    """``search``'s first plan once it has used at most ``budget_s`` CPU seconds of its own
    threads (:meth:`KairosSearch.cpu_s`; wall seconds where that is not measured), waiting at
    most ``wall_s`` wall seconds. Returns ``(plan or None, True when the budget ran out)``.

    Why: a search's CPU time is its work, which the machine's load does not change."""
    end = time.monotonic() + wall_s
    if search.cpu_s() is None:
        plan = search.first(min(budget_s, wall_s))
        return plan, plan is None and search.running() and budget_s < wall_s
    while True:
        plan = search.first(max(0.0, min(POLL_S, end - time.monotonic())))
        if plan is not None or not search.running():
            return plan, False
        if (search.cpu_s() or 0.0) >= budget_s:
            return search.first(0.0), True
        if time.monotonic() >= end:
            return None, False
