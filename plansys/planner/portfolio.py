"""The :class:`Planner`: a named strategy or the ``auto`` policy, every plan validated.

The ``auto`` policy is the table :data:`AUTO_POLICY`: strategies in order, each run when its
``runs`` says so given the answers so far, its answer returned when its ``stands`` says so.

==============  ===============================================  ===================================
strategy        runs                                             its answer stands when
==============  ===============================================  ===================================
decompose       the goal decomposes and a grounder would make    solved
                more than ``GROUNDING_LIMIT`` ground actions
                (:mod:`.passes.estimate`; :mod:`.strategies.decompose`)
kairos          unless the decomposition answered; for           solved or a proof; timeout or
                ``KAIROS_SHARE`` of the limit when the           memout when the decomposition
                decomposition may follow (:mod:`.strategies.kairos`)  cannot follow
decompose       the goal decomposes and it has not run yet       solved
self-overlap    Kairos's proof assumes no action overlaps        always (a plan, or "unsolvable"
                itself: aries and tamer, which allow it,         with both explanations)
                ``SELF_OVERLAP_BUDGET_S`` of warm search
native          time is left (:mod:`.strategies.native`,         solved, or a proof
                ``AUTO_NATIVE_BUDGET_S``)
up-race         time is left (:mod:`.strategies.up_race`:        solved
                Fast Downward on the sequentialised problem,
                aries, tamer, pyperplan)
==============  ===============================================  ===================================

Problems under ``DECOMPOSE_MIN_OBJECTS`` objects are not analysed: Kairos takes them whole, as
before. When no answer stood: Kairos's own answer when its search ran to its end (its words
say more than the fallbacks' failures), else the UP race's, else a summary of every attempt.

Why Kairos first: it is the fastest engine on every problem measured
(``benchmarks/bench_planner.py``), proves unsolvability with an explanation, and plans what
the others cannot (required concurrency, numeric fluents, derived predicates, timed initial
literals). The in-process search answers in milliseconds some problems Kairos refuses, where a
UP worker needs seconds. Every plan, whoever found it, passed
:class:`~plansys.planner.validation.PlanCheck` (plansys's validator on the original model, UP's
too with ``validate="up"``; a sequential temporal plan is rescheduled when that is valid and
shorter). Unsolvable / unsupported / timeout / memout are results, never exceptions; only a
bad planner name or configuration raises :class:`~plansys.errors.PlannerError`.
"""

from __future__ import annotations

import atexit
import os
import threading
import time
import weakref
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from plansys.errors import PlannerError
from plansys.planner.outcome import Outcome, summarise
from plansys.planner.strategies.base import Task
from plansys.planner.validation import temporal

NATIVE = "native"
AUTO = "auto"
KAIROS = "kairos"
SELF_OVERLAP = "self-overlap"
UP_RACE = "up-race"
# Kairos proves unsolvability assuming no durative action overlaps itself (as POPF does);
# aries and tamer allow it and get this long, once their worker is warm, to find a plan that needs it
SELF_OVERLAP_BUDGET_S = 3.0
AUTO_NATIVE_BUDGET_S = 0.3  # inside auto: a cheap try before the UP workers
AUTO_NATIVE_MAX_NODES = 20_000
# the UP race's engines, in order, for temporal and for classical problems
UP_ORDER_TEMPORAL = ("fast-downward", "aries", "tamer", "pyperplan")
UP_ORDER_CLASSICAL = ("fast-downward", "tamer", "aries", "pyperplan")
# the largest memory limit: Kairos takes it as a 64-bit count of MB, RLIMIT_AS as bytes
MAX_MEMORY_MB = 2**40
UP_VALIDATE_GRACE_S = 0.1  # how long past the deadline UP's validator may answer (validate="up")


# decomposition (planner.strategies.decompose): tried first when the grounding estimate says
# Kairos's grounding of the whole problem is big. Why that low: from ~10^4 ground actions
# Kairos alone takes ~100 MB and more, the decomposition a fraction, with plans about as
# short (issue 26's suite, peak RSS: road trip over 441 waypoints, 1.3e4: 106 against 38 MB,
# makespan 278.2 against 290.5; patrol at 1,000 objects, 3.8e4: 128 against 69 MB, makespan
# 1825.6 against 1625.3); above ~3e5 Kairos cannot take the problem at all (a factory of 40
# robots and 400 cars: 10^12). Problems this big whose decomposition fails get the rest of the limit with
# Kairos on the whole; smaller ones of DECOMPOSE_MIN_OBJECTS or more get KAIROS_SHARE of the
# limit with Kairos first, the decomposition the rest
DECOMPOSE = "decompose"
DECOMPOSE_MIN_OBJECTS = 300
GROUNDING_LIMIT = 1e4  # estimated ground actions (passes.estimate)
KAIROS_SHARE = 0.5


@dataclass(frozen=True, slots=True)
class Rule:
    """One row of the ``auto`` policy: the strategy's name, when it runs (given the task and
    the answers so far, by strategy name) and when its answer is the call's answer."""

    strategy: str
    runs: Callable[[Task, dict[str, Outcome]], bool]
    stands: Callable[[Task, Outcome], bool]


def analysis(task: Task) -> tuple[str | None, float]:
    """(why the goal does not decompose or None, the estimated ground actions), once per task.
    Problems under ``DECOMPOSE_MIN_OBJECTS`` objects are not analysed (Kairos takes them whole)."""
    got = task.memo.get("analysis")
    if got is None:
        from plansys.planner.passes.decompose import refusal

        domain, problem = task.domain, task.problem
        if len(problem.objects) < DECOMPOSE_MIN_OBJECTS:
            got = (f"fewer than {DECOMPOSE_MIN_OBJECTS} objects", 0.0)
        else:
            why = refusal(domain, problem)
            estimate = 0.0
            if why is None:
                from plansys.planner.passes.estimate import ground_actions
                from plansys.planner.passes.roles import universe_of
                from plansys.planner.passes.statics import statics

                estimate = ground_actions(domain, problem, statics(domain), universe_of(domain, problem))
            got = (why, estimate)
            size = f"{len(problem.objects)} objects, {len(problem.init_facts)} facts"
            if why is not None:
                task.explain.append(f"auto: {size}; not decomposed: {why}")
            elif estimate > GROUNDING_LIMIT:
                task.explain.append(
                    f"auto: {size}; about {estimate:.3g} ground actions (> {GROUNDING_LIMIT:g}): decomposed first"
                )
            else:
                task.explain.append(
                    f"auto: {size}; about {estimate:.3g} ground actions: Kairos first, for "
                    f"{KAIROS_SHARE:.0%} of the limit, then the decomposition"
                )
        task.memo["analysis"] = got
    return got


def _always(task: Task, answers: dict[str, Outcome]) -> bool:
    return True


def _grounding_too_large(task: Task, answers: dict[str, Outcome]) -> bool:
    why, estimate = analysis(task)
    return why is None and estimate > GROUNDING_LIMIT


def _kairos_runs(task: Task, answers: dict[str, Outcome]) -> bool:
    return DECOMPOSE not in answers or time.monotonic() < task.deadline


def _decompose_later(task: Task, answers: dict[str, Outcome]) -> bool:
    return DECOMPOSE not in answers and analysis(task)[0] is None and time.monotonic() < task.deadline


def _kairos_assumed_no_self_overlap(task: Task, answers: dict[str, Outcome]) -> bool:
    kairos = answers.get(KAIROS)
    return kairos is not None and kairos.self_overlap_caveat


def _time_left(task: Task, answers: dict[str, Outcome]) -> bool:
    return time.monotonic() < task.deadline


def _kairos_stands(task: Task, out: Outcome) -> bool:
    """A plan or a proof; a timeout or memout too, unless the decomposition can still run."""
    if out.solved or (out.status == "unsolvable" and out.proved):
        return True
    if out.status in ("timeout", "memout"):
        return not (
            analysis(task)[0] is None and time.monotonic() < task.deadline and DECOMPOSE not in task.memo
        )
    return False


def _solved_or_proved(task: Task, out: Outcome) -> bool:
    return out.solved or (out.status == "unsolvable" and out.proved)


def _stands_always(task: Task, out: Outcome) -> bool:
    return True


def _solved(task: Task, out: Outcome) -> bool:
    return out.solved


AUTO_POLICY: tuple[Rule, ...] = (
    Rule(DECOMPOSE, runs=_grounding_too_large, stands=_solved),
    Rule(KAIROS, runs=_kairos_runs, stands=_kairos_stands),
    Rule(DECOMPOSE, runs=_decompose_later, stands=_solved),
    Rule(SELF_OVERLAP, runs=_kairos_assumed_no_self_overlap, stands=_stands_always),
    Rule(NATIVE, runs=_time_left, stands=_solved_or_proved),
    Rule(UP_RACE, runs=_time_left, stands=_solved),
)


def _no_answer_stood(task: Task, answers: dict[str, Outcome]) -> Outcome:
    """Kairos's own answer when its search ran to its end, else the UP race's, else a summary."""
    kairos = answers.get(KAIROS)
    if kairos is not None and kairos.searched:
        return kairos
    if UP_RACE in answers:
        return answers[UP_RACE]
    return summarise(task.attempts, AUTO)


_LIVE: weakref.WeakSet[Planner] = weakref.WeakSet()


@atexit.register
def _close_all() -> None:  # pragma: no cover - exercised at interpreter exit
    for p in list(_LIVE):
        try:
            p.close()
        except Exception:
            pass


class Planner:
    """Plans with one named engine or the ``auto`` portfolio; owns its warm UP workers.

    ``planner``: ``"auto"`` (default), ``"kairos"`` (Kairos alone), ``"native"`` (the
    in-process search) or any installed UP engine name
    (:func:`plansys.planner.engines.available_engines`). ``timeout``: default seconds per
    :meth:`solve`. ``workers``: number of warm UP worker processes (default 2, one per
    core; started only when a UP engine is needed). ``memory_limit_mb``: each Kairos
    search's memory limit (the LAMA partner that joins a first-plan search still running
    after a fifth of the timeout gets half of it, and joins only while the first search
    holds at most 64 MB or 20 % of this process: ``strategies.kairos.partner_refusal``;
    with ``planner="kairos"`` only within 20 %, which is then its limit too) and
    the address-space limit
    (RLIMIT_AS) of the UP workers. ``threads``: Kairos's
    search threads (1: measured fastest to the first plan on 2 cores).
    ``native_budget_s`` / ``native_max_nodes``: the in-process search's time and node
    budget (default: the whole timeout, unbounded).
    ``validate``: ``"native"`` (every plan is checked by plansys.semantics on the original
    model) or ``"up"`` (it must pass UP's validator as well). ``prestart``: spawn the UP
    workers now so they are warm by the first solve that needs them.
    """

    def __init__(
        self,
        planner: str = AUTO,
        timeout: float = 10.0,
        workers: int = 2,
        validate: str = "native",
        native_budget_s: float | None = None,
        native_max_nodes: int | None = None,
        prestart: bool = False,
        memory_limit_mb: int | None = None,
        threads: int = 1,
    ) -> None:
        from plansys.planner.kairos_engine import DEFAULT_MEMORY_MB

        name = self._check_name(planner)
        if validate not in ("native", "up"):
            raise PlannerError(f"validate must be 'native' or 'up', not {validate!r}")
        if timeout is None or timeout <= 0:
            raise PlannerError(f"timeout must be a positive number of seconds, not {timeout!r}")
        self.planner = name
        self.timeout = float(timeout)
        self.validate = validate
        self.native_budget_s = native_budget_s
        self.native_max_nodes = native_max_nodes
        if memory_limit_mb is not None and not (
            isinstance(memory_limit_mb, int) and 0 < memory_limit_mb <= MAX_MEMORY_MB
        ):
            raise PlannerError(
                f"memory_limit_mb must be a whole number of MB from 1 to {MAX_MEMORY_MB}, not {memory_limit_mb!r}"
            )
        self.memory_limit_mb = memory_limit_mb or DEFAULT_MEMORY_MB
        self.threads = max(1, int(threads))
        self._workers = max(1, int(workers))
        self._pool = None
        self._lock = threading.Lock()
        _LIVE.add(self)
        if prestart:
            self._get_pool().start()

    @staticmethod
    def _check_name(planner: str) -> str:
        if planner in (AUTO, NATIVE, KAIROS):  # no engine table needed (cold `plansys plan`)
            return planner
        from plansys.planner.engines import available_engines, canonical_name, is_known_engine

        name = canonical_name(str(planner))
        if name in (AUTO, NATIVE, KAIROS) or name in available_engines() or is_known_engine(name):
            return name
        raise PlannerError(
            f"unknown planner {planner!r}; installed engines: kairos, {', '.join(available_engines())} "
            f"(or 'auto', the default portfolio, or 'native', the in-process search)"
        )

    # -- lifecycle ---------------------------------------------------------------
    def _get_pool(self):
        with self._lock:
            if self._pool is None:
                from plansys.planner.worker import WorkerPool

                self._pool = WorkerPool(self._workers, memory_limit_mb=self.memory_limit_mb)
            return self._pool

    def warm_up(self, timeout: float = 60.0) -> bool:
        """Start the UP workers and wait until they are warm (UP imported); True when all are."""
        return self._get_pool().wait_ready(time.monotonic() + timeout)

    def worker_pids(self) -> list[int]:
        return self._pool.pids() if self._pool is not None else []

    def close(self) -> None:
        """Stop every worker (and the engines' children); the Planner can be reused after."""
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.close()

    def kill_workers(self) -> None:
        """Kill every UP worker's process group at once (a watchdog's last resort: no wait)."""
        import signal

        for pid in self.worker_pids():
            try:
                os.killpg(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass

    def __enter__(self) -> Planner:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    # -- solving -----------------------------------------------------------------
    def solve(
        self,
        domain,
        problem,
        timeout: float | None = None,
        planner: str | None = None,
        anytime: bool = False,
        quality_budget: float | None = None,
        on_plan: Callable[[Any], None] | None = None,
        pddl_texts: tuple[str, str] | None = None,
    ):
        """Plan for ``problem``: a :class:`~plansys.planner.plan.PlanResult` (never raises
        for unsolvable, unsupported, timeout or memout). Every returned plan is validated.

        ``planner`` overrides the Planner's strategy for this call. ``anytime=True``
        (``auto`` and ``kairos``): keep improving until ``quality_budget`` seconds (default:
        the timeout), call ``on_plan(result)`` for each better validated plan, return the best.
        ``pddl_texts``: the (domain, problem) file texts the models were read from, unchanged
        (``plansys plan`` passes them): Kairos then reads those instead of plansys's
        re-written PDDL, and searches exactly as Kairos alone does (see
        :func:`plansys.planner.kairos_engine.kairos_problem`). Without it, models read from
        files that still match them are handed over the same way
        (:func:`~plansys.planner.kairos_engine.source_texts`).
        """
        t0 = time.monotonic()  # first: the imports below (pydantic: ~0.1-1.7 s cold) count too
        from plansys.planner.plan import PlanResult

        name = self.planner if planner is None else self._check_name(planner)
        limit = float(timeout) if timeout is not None else self.timeout
        deadline = t0 + limit  # the first plan may take all of it
        quality_deadline = deadline  # anytime: when to stop looking for better plans
        if anytime and quality_budget is not None:
            quality_deadline = t0 + min(limit, max(0.0, float(quality_budget)))
        task = Task(
            domain,
            problem,
            t0,
            deadline,
            self._plan_check(domain, problem, deadline),
            quality_deadline=quality_deadline,
            anytime=anytime,
            texts=pddl_texts,
        )

        def result(out: Outcome) -> PlanResult:
            return PlanResult(
                status=out.status,
                planner=name,
                engine=out.engine,
                plan_time_s=time.monotonic() - t0,
                plan=out.plan,
                message="" if out.solved else out.message,
                attempts=task.attempts,
                peak_memory_mb=out.peak_memory_mb,
                peak_concurrency=out.peak_concurrency,
                explain=[*task.explain, *out.explain],
            )

        if on_plan is not None:
            task.report = lambda plan, engine: on_plan(result(Outcome("solved", engine, plan)))
        if name != AUTO:
            strategy, part = self._strategy(name, task)
            return result(strategy.solve(part))
        out, rule = self._auto(task)
        answer = result(out)
        if anytime and on_plan is not None and answer.solved and rule != KAIROS:
            on_plan(answer)  # a fallback's one (validated) plan; Kairos reported its own
        return answer

    def _auto(self, task: Task) -> tuple[Outcome, str]:
        """The answer of :data:`AUTO_POLICY` and the strategy that gave it ('' for none)."""
        answers: dict[str, Outcome] = {}
        for rule in AUTO_POLICY:
            if not rule.runs(task, answers):
                continue
            strategy, part = self._strategy(rule.strategy, task, answers)
            out = answers[rule.strategy] = strategy.solve(part)
            if rule.strategy == DECOMPOSE:
                task.memo[DECOMPOSE] = True
            if rule.stands(task, out):
                return out, rule.strategy
            if rule.strategy == DECOMPOSE:  # why another technique answers (--explain)
                task.explain.append(f"decompose: gave up ({out.status}): {out.message.splitlines()[0]}")
        return _no_answer_stood(task, answers), ""

    def _strategy(self, name: str, task: Task, answers: dict[str, Outcome] | None = None):
        """``(strategy, the task it gets)`` for ``name`` (a policy row or a planner name). In
        ``auto``, Kairos gets ``KAIROS_SHARE`` of the limit when the decomposition may follow."""
        from plansys.planner.strategies.up_race import UpRace

        if name == KAIROS:
            from plansys.planner.strategies.kairos import KairosStrategy

            if answers is not None and DECOMPOSE not in answers and analysis(task)[0] is None:
                # Kairos's share: its own schedule keeps the whole limit (it runs the searches
                # Kairos alone would); no LAMA partner (a second grounding's memory, and the
                # decomposition takes the rest)
                share = task.t0 + KAIROS_SHARE * (task.deadline - task.t0)
                part = replace(task, deadline=share, quality_deadline=min(task.quality_deadline, share))
                strategy = KairosStrategy(
                    self.memory_limit_mb, self.threads, True, horizon=task.deadline, lama_partner=False
                )
                return strategy, part
            strategy = KairosStrategy(
                self.memory_limit_mb,
                self.threads,
                canonical_partner=answers is not None,
                bounded_partner=answers is None,  # planner="kairos": issue 26's bound, strictly
            )
            return strategy, task
        if name == NATIVE:
            from plansys.planner.strategies.native import NativeStrategy

            if answers is None:  # planner="native": the Planner's own budget
                return NativeStrategy(self.native_budget_s, self.native_max_nodes or 10**9), task
            return NativeStrategy(AUTO_NATIVE_BUDGET_S, self.native_max_nodes or AUTO_NATIVE_MAX_NODES), task
        if name == DECOMPOSE:
            from plansys.planner.strategies.decompose import DecomposeStrategy

            return DecomposeStrategy(self.memory_limit_mb), task
        if name == SELF_OVERLAP:
            return _SelfOverlap(self, answers[KAIROS]), task
        if name == UP_RACE:
            return UpRace(self._get_pool(), self._order(task.domain, task.problem), self.validate), task
        return UpRace(self._get_pool(), [name], self.validate), task

    def _plan_check(self, domain, problem, deadline: float):
        """The task's :class:`~plansys.planner.validation.PlanCheck`; with ``validate="up"``,
        UP's validator runs in a warm worker, answering until shortly after ``deadline``."""
        from plansys.planner.validation import PlanCheck

        up = None
        if self.validate == "up":

            def up(plan) -> tuple[bool | None, str]:
                got = self._validate_up(domain, problem, plan, deadline + UP_VALIDATE_GRACE_S)
                return (
                    got if got is not None else (None, "UP's validator gave no verdict before the deadline")
                )

        return PlanCheck(domain, problem, validate=self.validate, up=up)

    def _order(self, domain, problem) -> list[str]:
        """The installed UP engines the race tries, in order."""
        from plansys.planner.engines import available_engines

        installed = set(available_engines())
        order = UP_ORDER_TEMPORAL if temporal(domain, problem) else UP_ORDER_CLASSICAL
        return [e for e in order if e in installed]

    def _validate_up(self, domain, problem, plan, deadline):
        """UP's verdict on ``plan`` from a warm worker, ``(ok, reason)``; None when no worker
        answered before ``deadline``."""
        pool = self._get_pool()
        w = pool.acquire(deadline)
        if w is None:
            return None
        try:
            r = w.call({"op": "validate", "domain": domain, "problem": problem, "plan": plan}, deadline)
        except Exception:  # TimeoutError or WorkerDied: no verdict
            pool.release(w, broken=True)
            return None
        pool.release(w)
        return bool(r.get("ok")), str(r.get("reason", ""))


class _SelfOverlap:
    """The ``self-overlap`` row of the policy: Kairos's proof assumed that no durative action
    overlaps itself, so the engines that allow it (:data:`~plansys.planner.engines.TEMPORAL_ENGINES`)
    get ``SELF_OVERLAP_BUDGET_S`` of search, counted once their worker is warm (a cold start,
    UP's import, ~1.4 s, more under load, is waited for first, up to the deadline). No plan:
    "unsolvable" with Kairos's explanation and theirs."""

    name = SELF_OVERLAP

    def __init__(self, planner: Planner, kairos: Outcome) -> None:
        self.planner, self.kairos = planner, kairos

    def solve(self, task: Task) -> Outcome:
        from plansys.planner.engines import TEMPORAL_ENGINES
        from plansys.planner.strategies.up_race import UpRace

        p = self.planner
        order = [e for e in TEMPORAL_ENGINES if e in p._order(task.domain, task.problem)]
        if order:
            pool = p._get_pool()
            pool.wait_ready(task.deadline)
            until = time.monotonic() + SELF_OVERLAP_BUDGET_S
            out = UpRace(pool, order, p.validate, until=until).solve(task)
            if out.solved:
                return out
        why = (
            f"{self.kairos.message} ({' and '.join(TEMPORAL_ENGINES)}, which allow it, found no plan "
            f"in {SELF_OVERLAP_BUDGET_S:g} s)"
        )
        return Outcome("unsolvable", KAIROS, message=why, peak_memory_mb=self.kairos.peak_memory_mb)


def plan_problem(domain, problem, planner: str = AUTO, timeout: float = 10.0):
    """One-shot convenience: a :class:`Planner` for one solve, closed afterwards."""
    with Planner(planner=planner, timeout=timeout) as p:
        return p.solve(domain, problem)
