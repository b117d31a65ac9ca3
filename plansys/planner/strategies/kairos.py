"""Kairos in this process as a strategy: the first plan (a LAMA partner joins a slow one), or
anytime improvement (each better plan reported, then left-shifted and stripped of redundant
actions).

Why in this process and not in a worker: see :mod:`plansys.planner.kairos_engine`. Why the
anytime mode keeps one search for the first plan too: Kairos's anytime runs its phases on
several threads at once and finds first plans a one-thread first-plan search does not
(scaled factory at 50 objects: 1.0 s against a timeout).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

from plansys.planner.kairos_engine import KAIROS, KairosSearch
from plansys.planner.outcome import Outcome
from plansys.planner.strategies.base import Task
from plansys.planner.validation import Verdict, prepare, temporal

DEADLINE_GRACE_S = 0.1  # how long after the deadline Kairos's own timeout may still report
PARSE_GRACE_S = 0.2  # how far past the deadline Kairos's parser (which holds the GIL) may end
# a first plan not found after PARTNER_SHARE of the time limit (at least PARTNER_AFTER_S) gets a
# partner Kairos search, LAMA alone (see race_partner). Why that share: Kairos's default
# schedule runs LAMA first for 20 % (temporal engine M3) to 25 % (M2) of its limit; a partner
# started earlier only competes with a LAMA search that may still finish in time
PARTNER_AFTER_S = 0.5
PARTNER_SHARE = 0.2
PARTNER_POLL_S = 0.005
# a search whose LAMA phase ran on less than FULL_CPU_SHARE of a core (beside the other
# text's search, or on a loaded machine: its CPU time per wall second when its partner
# joins) did not get the CPU Kairos alone on an idle core gives LAMA; its partner's LAMA plan
# is then waited for when the search's later phases answer first, until the partner has had
# LAMA_CPU_SHARE of the search's time limit in CPU seconds (Kairos's schedule: 20-25 %),
# within the deadline. Why: which plan came first depended on the load (IPC-style floortile
# p02: 77.009 from the later phase against LAMA's 57.006; satellite p03 1055.9 against 613.7)
FULL_CPU_SHARE = 0.9
LAMA_CPU_SHARE = 0.25
# ... and for at most this share of the time the search took to its own plan: on a heavily
# loaded machine the partner's CPU comes slowly (IPC-style depots p03 at load 7: 9.8 s to the
# answer, waiting to the limit, against 1.2 s)
OWED_WAIT_SHARE = 1.0
# the partner grounds the task a second time beside the first search, so it joins only when
# what the first search has grown the C heap by so far (its grounding: what the partner would
# allocate again) is at most PARTNER_FREE_MB or PARTNER_MEMORY_SHARE of the process's resident
# size, whichever is more, and within the partner's own limit (half the search's). Why that
# share: issue 26's bound, plansys adds at most 20 % to the peak of the engine that solves;
# why the floor: a small task's partner costs a few MB (IPC-style depots p03: 15-25 MB), where
# the Python process alone is more than 20 % of Kairos's peak, and it keeps that task's better
# first plan (67.3 against 82.3). A big task gets none (simple 32 x 32 grid: ~900 MB grounded,
# the partner doubled the peak: 2,122 against Kairos alone's 1,002 MB). See partner_refusal.
PARTNER_MEMORY_SHARE = 0.2
PARTNER_FREE_MB = 64.0
# planner="kairos" (Kairos alone has no partner) keeps to the bound itself: no floor, and the
# partner's own Kairos memory limit is that share of the process (see KairosStrategy's
# ``bounded_partner``). Why: under the floor the partner doubled a small task's grounding and
# then grew its own search (IPC-style zenotravel p03 56 against Kairos alone's 38 MB,
# floortile p03 295 against 175) without changing a plan of planner="kairos" on that set
# a problem read from files this small also gets a first-plan search on its canonical text
# (plansys.planner.canonical), beside the search on the files: both first plans are waited for
# within the time limit and the better one taken (the canonical one on a tie), so a file's
# order never costs plan quality against the knowledge base's. Bigger problems: the canonical
# text's search runs after the files' first plan, once that search's grounding is gone (two at
# once nearly doubled the peak: patrol at 1,000 objects 139 -> 235 MB, one after the other
# 161 MB, benchmarks/bench_canonical_after.py), within the time limit, and the better first
# plan is taken all the same.
ORDER_PARTNER_MAX_SIZE = 2000  # objects + initial facts + initial fluents


def plan_quality(domain, problem, plan, kairos_cost: float | None = None) -> float:
    """Lower is better: the problem's metric (Kairos's cost of it), else the makespan of a
    temporal plan, else the number of actions."""
    if problem.metric is not None and problem.metric.expr is not None and kairos_cost is not None:
        return kairos_cost if problem.metric.direction == "minimize" else -kairos_cost
    if temporal(domain, problem):
        return plan.makespan
    return float(len(plan))


class KairosStrategy:
    """Kairos on the task: its first plan, or (``task.anytime``) its better plans until the
    quality deadline, each accepted by ``task.check``.

    ``memory_limit_mb``: the search's memory limit (Kairos counts its own allocations; a
    LAMA partner gets half). ``threads``: the first-plan search's threads (anytime uses the
    cores, up to 4, as the ``kairos`` command does). ``canonical_partner``: a small problem
    read from files is also searched on its canonical text and the better first plan taken
    (``auto``; ``planner="kairos"`` reads the files alone, as Kairos alone does). ``horizon``
    (monotonic s): the time limit Kairos's own schedule is given when it is later than the
    task's deadline (Kairos divides its limit among its searches: given the call's whole
    limit, it runs the searches Kairos alone would by the time plansys stops waiting).
    ``lama_partner``: whether a slow first plan gets the LAMA partner. ``bounded_partner``:
    the partner keeps to issue 26's bound (no ``PARTNER_FREE_MB`` floor; its memory limit
    ``PARTNER_MEMORY_SHARE`` of the process's resident size when it joins): ``planner="kairos"``.

    The outcome's ``searched`` is False when Kairos refused plansys's PDDL or every plan it
    found was rejected: the portfolio then asks the other strategies."""

    name = KAIROS

    def __init__(
        self,
        memory_limit_mb: int,
        threads: int = 1,
        canonical_partner: bool = False,
        horizon: float | None = None,
        lama_partner: bool = True,
        bounded_partner: bool = False,
    ) -> None:
        self.memory_limit_mb = memory_limit_mb
        self.threads = threads
        self.canonical_partner = canonical_partner
        self.horizon = horizon
        self.lama_partner = lama_partner
        self.bounded_partner = bounded_partner
        self._partner_mb: int | None = None  # _room_for_partner: a bounded partner's memory limit
        self._from_files = False
        self._canonical_after = False  # _parse: the canonical text searched after the files' plan
        self._start_mb: float | None = None  # _search: heap MB in use before the first search

    def solve(self, task: Task) -> Outcome:
        t = time.monotonic()
        parsed = self._parse(task, self.canonical_partner)
        if isinstance(parsed, Outcome):
            out = parsed
        else:
            out = self._search(task, *parsed)
        out.time_s = time.monotonic() - t
        p = task.problem
        texts = "the files' text" if self._from_files else "plansys's canonical text"
        if out.stats.get("canonical_order"):
            texts += " and the canonical text (the better first plan taken)"
        out.explain.insert(
            0,
            f"kairos: the whole task ({len(p.objects)} objects, {len(p.init_facts)} facts, "
            f"{len(p.init_fluents)} fluents), read from {texts}",
        )
        for key in ("partner_decision", "canonical_partner_decision"):  # (see _room_for_partner)
            if key in out.stats:
                out.explain.append(f"kairos: {out.stats[key]}")
        task.attempts.append(out)
        return out

    def _parse(self, task: Task, canonical_partner: bool):
        """``(problem, canonical problem or None)`` parsed by Kairos, or the outcome when
        there can be none. The first is the files' text when the models came from files
        (``task.texts``, or :func:`~plansys.planner.kairos_engine.source_texts`), else the
        canonical text; the second, for a small problem read from files, the canonical text
        when it differs from the files' (see ``ORDER_PARTNER_MAX_SIZE``)."""
        from plansys.planner.kairos_engine import (
            KairosInputError,
            KairosOutOfTime,
            kairos_problem,
            source_texts,
        )

        domain, problem = task.domain, task.problem
        texts = task.texts if task.texts is not None else source_texts(domain, problem)
        self._from_files = texts is not None
        try:  # a parse may end a little past the deadline: the call's own grace
            kp = kairos_problem(domain, problem, texts, deadline=task.deadline + PARSE_GRACE_S)
        except KairosInputError as exc:
            return Outcome("unsupported", KAIROS, message=str(exc), searched=False)
        except KairosOutOfTime as exc:  # no plan can come before the deadline
            return Outcome("timeout", KAIROS, message=str(exc))
        size = len(problem.objects) + len(problem.init_facts) + len(problem.init_fluents)
        self._canonical_after = False
        if not canonical_partner or texts is None or task.anytime:
            return kp, None
        if size > ORDER_PARTNER_MAX_SIZE:  # the canonical text after the files' first plan
            self._canonical_after = True
            return kp, None
        try:
            canonical = kairos_problem(domain, problem, None, deadline=task.deadline)
        except (KairosInputError, KairosOutOfTime):  # the files' text alone, as Kairos alone reads it
            return kp, None
        return kp, (canonical if canonical is not kp else None)

    def _search(self, task: Task, kp, canonical_kp=None) -> Outcome:
        from plansys.planner.memory_use import in_use_mb

        anytime = task.anytime
        self._start_mb = in_use_mb()  # (the LAMA partners' room is measured from here)
        search = KairosSearch(
            kp,
            timeout=max(0.001, max(task.deadline, self.horizon or 0.0) - time.monotonic()),
            anytime=anytime,
            memory_limit_mb=self.memory_limit_mb,
            threads=max(self.threads, min(4, os.cpu_count() or 1)) if anytime else self.threads,
        )
        plans = _Plans(task, kp)
        partners: list[KairosSearch] = []
        ordered = None
        ordered_at = time.monotonic()
        if canonical_kp is not None:  # the canonical text's search, on the other core
            ordered = KairosSearch(
                canonical_kp,
                timeout=max(0.001, task.deadline - ordered_at),
                memory_limit_mb=self.memory_limit_mb,
                threads=1,
            )
            partners.append(ordered)
        try:
            prepare(task.domain, task.problem, search.has_plan)  # meanwhile: Kairos searches
            if anytime:
                _improve(search, plans, task)
            else:
                watch = None
                if ordered is not None:  # the canonical text's plan is validated (and handed to
                    # on_plan) as soon as it comes, while the files' search still runs
                    watch = _EarlyPlan(ordered, plans)
                kplan = self._first(search, task, plans.stats, partners, watch, found=plans.consider)
                if kplan is not None:
                    # the plan the other of the search and its LAMA partner has by now is looked
                    # at too: which comes first depends on how the cores are shared
                    rivals = [search.first(0.0)]
                    search.abandon()
                    for other in partners:  # the files' LAMA partner, if one joined
                        if other is not ordered:
                            rivals.append(other.first(0.0))
                            other.abandon()
                    # validated now, while the canonical text's search may still run
                    plans.consider(kplan)
                    for other in rivals:  # (the same plan is judged once)
                        if other is not None:
                            plans.consider(other)
                if ordered is not None:
                    # its first plan too, within the time limit (a search that ends without
                    # one returns at its end): the better of the two is a guarantee, not a race
                    others = self._canonical_first(
                        ordered,
                        ordered_at,
                        task,
                        plans.stats,
                        partners,
                        lambda k: plans.consider(k, wins_tie=True),
                    )
                    ordered.abandon()
                    if others:
                        plans.stats["canonical_order"] = "found" if kplan is None else "compared"
                    for other in others:
                        plans.consider(other, wins_tie=True)
                elif kplan is not None and self._canonical_after:
                    for other in partners:  # (a LAMA partner's grounding goes too)
                        other.release()
                    search.release()
                    other = self._canonical_search(task, kp)
                    if other is not None:
                        plans.stats["canonical_order"] = "compared after"
                        plans.consider(other, wins_tie=True)
            return _conclude(search, plans, task)
        finally:
            search.abandon()
            for other in partners:
                other.abandon()

    def _canonical_search(self, task: Task, files_kp):
        """The canonical text's first plan within the time limit (None: none came, or the
        canonical text is the files'), searched once the files' search is released.

        Why after and not beside: a second grounding at once nearly doubles the peak memory
        on a big problem (see ``ORDER_PARTNER_MAX_SIZE``); one after the other, the peak is
        the larger of the two."""
        from plansys.planner.kairos_engine import (
            KairosInputError,
            KairosOutOfTime,
            kairos_problem,
            wait_abandoned,
        )
        from plansys.semantics.heap_trim import trim_heap

        if task.deadline - time.monotonic() <= 0:
            return None
        # the released searches end in their threads (their grounding with them), then the
        # heap goes back to the system before the next grounding grows
        wait_abandoned(task.deadline)
        trim_heap()
        try:
            ck = kairos_problem(task.domain, task.problem, None, deadline=task.deadline)
        except (KairosInputError, KairosOutOfTime):
            return None
        if ck is files_kp:
            return None  # (the canonical text is the files' byte for byte: the same search)
        later = KairosSearch(
            ck,
            timeout=max(0.001, task.deadline - time.monotonic()),
            memory_limit_mb=self.memory_limit_mb,
            threads=self.threads,
        )
        try:
            return later.first(task.deadline - time.monotonic() + DEADLINE_GRACE_S)
        finally:
            later.release()

    def _canonical_first(
        self, ordered: KairosSearch, started: float, task: Task, stats: dict, partners: list, found=None
    ) -> list:
        """The canonical text's first plans (none; or the first to come and whatever the other
        of the canonical search and its LAMA partner has found by then), waited for within the
        time limit, with the LAMA partner joining on the schedule :meth:`_first` gives it: the
        searches the knowledge base's own solve runs (``auto`` on models without files).

        Why the partner: without it, a canonical text whose LAMA search Kairos's default
        schedule stops (bench's IPC-style depots p03: no plan in 10 s; LAMA alone 1.8-3.1 s at
        load 10-13) held the answer until the time limit and then gave the files' longer plan
        (82.3 against 67.3). Called once the files' searches are done or abandoned: at most
        the canonical search and its partner are running then (a partner joining beside the
        files' own as well, four searches on two cores, made slow problems time out under
        load: IPC-style floortile p02 and tms p03 at load 8-10)."""
        deadline = task.deadline
        until = started + max(PARTNER_AFTER_S, PARTNER_SHARE * (deadline - started))
        kplan = ordered.first(min(until, deadline + DEADLINE_GRACE_S) - time.monotonic())
        if kplan is not None or not ordered.running():
            kplan = kplan if kplan is not None else ordered.first(0.0)
            return [kplan] if kplan is not None else []
        if not (self.lama_partner and deadline - time.monotonic() > PARTNER_AFTER_S):
            kplan = ordered.first(deadline - time.monotonic() + DEADLINE_GRACE_S)
            return [kplan] if kplan is not None else []
        if not self._room_for_partner(stats, "canonical_partner_decision", "the canonical text's search"):
            stats["canonical_partner"] = "refused"
            kplan = ordered.first(deadline - time.monotonic() + DEADLINE_GRACE_S)
            return [kplan] if kplan is not None else []
        partner = lama_partner(ordered.kproblem, deadline, self.memory_limit_mb, partners, self._partner_mb)
        own: dict = {}
        race_partner(ordered, deadline, self.memory_limit_mb, own, partners, partner, found=found)
        if "partner_waited_s" in own:
            stats["canonical_partner_waited_s"] = own["partner_waited_s"]
        own_plan, partner_plan = ordered.first(0.0), partner.first(0.0)
        stats["canonical_partner"] = "found" if partner_plan is not None else "lama"
        return [p for p in (own_plan, partner_plan) if p is not None]  # (the same plan is judged once)

    def _first(self, search: KairosSearch, task: Task, stats: dict, partners: list, watch=None, found=None):
        """Kairos's first plan (or None): the partner joins when Kairos's own schedule is
        about to stop LAMA. ``watch`` (an :class:`_EarlyPlan` or None) is polled meanwhile;
        ``found`` is :func:`race_partner`'s."""
        deadline = task.deadline
        wait = max(PARTNER_AFTER_S, PARTNER_SHARE * (deadline - time.monotonic()))
        if not self.lama_partner:
            return _first_watching(search, deadline - time.monotonic() + DEADLINE_GRACE_S, watch)
        kplan = _first_watching(search, min(wait, deadline - time.monotonic() + DEADLINE_GRACE_S), watch)
        if kplan is None and search.running() and deadline - time.monotonic() > PARTNER_AFTER_S:
            if not self._room_for_partner(stats, "partner_decision", "first search"):
                stats["partner"] = "refused"
                return _first_watching(search, deadline - time.monotonic() + DEADLINE_GRACE_S, watch)
            partner = lama_partner(
                search.kproblem, deadline, self.memory_limit_mb, partners, self._partner_mb
            )
            kplan = race_partner(
                search, deadline, self.memory_limit_mb, stats, partners, partner, watch=watch, found=found
            )
        return kplan

    def _room_for_partner(self, stats: dict, key: str, searched: str) -> bool:
        """Whether a LAMA partner may join now: :func:`partner_refusal` on what this process's
        heap has grown by since the first search started (the canonical text's search beside
        the files' counts too: the process holds both). The decision goes to ``stats[key]``,
        the sentence ``--explain`` prints."""
        from plansys.planner.memory_use import in_use_mb, resident_mb

        now_mb, rss_mb = in_use_mb(), resident_mb()
        grown = None if now_mb is None or self._start_mb is None else max(0.0, now_mb - self._start_mb)
        floor = 0.0 if self.bounded_partner else PARTNER_FREE_MB
        why = partner_refusal(grown, rss_mb, self.memory_limit_mb, floor)
        self._partner_mb = None
        if why is None and self.bounded_partner and rss_mb is not None:
            self._partner_mb = max(1, int(PARTNER_MEMORY_SHARE * rss_mb))
            if grown is not None and 2 * grown > self._partner_mb:  # its grounding alone fills it
                why = (
                    f"the searches so far hold {grown:.0f} MB: a partner within {PARTNER_MEMORY_SHARE:.0%} "
                    f"of the process's {rss_mb:.0f} MB ({self._partner_mb} MB) would have no room to search"
                )
        if why is not None:
            stats[key] = f"{searched} slow, no LAMA partner: {why}"
            return False
        held = (
            "" if grown is None else f" (the searches hold {grown:.0f} MB of the process's {rss_mb or 0:.0f})"
        )
        if self._partner_mb is not None:
            held += f", its memory limit {self._partner_mb} MB"
        stats[key] = f"{searched} slow, a LAMA partner search joined it{held}"
        return True


def partner_refusal(
    grown_mb: float | None, rss_mb: float | None, memory_limit_mb: int, floor_mb: float = PARTNER_FREE_MB
) -> str | None:
    """Why a LAMA partner may not join a first search now, or None when it may.

    ``grown_mb``: what the first search has grown this process's heap by since it started
    (None: not measured, the partner joins as it always did); ``rss_mb``: the process's
    resident size now (None: unknown); ``memory_limit_mb``: the first search's limit (the
    partner gets half); ``floor_mb``: room whatever the share (``PARTNER_FREE_MB``; 0 keeps to
    the share alone). Refused when ``grown_mb`` (what the partner would allocate again) is
    more than ``floor_mb`` and more than ``PARTNER_MEMORY_SHARE`` of ``rss_mb``, or
    more than the partner's own limit. Deterministic in its arguments; see
    ``PARTNER_MEMORY_SHARE`` for why."""
    if grown_mb is None:
        return None
    room = max(floor_mb, PARTNER_MEMORY_SHARE * (rss_mb or 0.0))
    if grown_mb > partner_limit_mb(memory_limit_mb):
        return (
            f"the searches so far hold {grown_mb:.0f} MB, more than the partner's "
            f"{partner_limit_mb(memory_limit_mb)} MB limit"
        )
    if grown_mb > room:
        return (
            f"the searches so far hold {grown_mb:.0f} MB of the process's {rss_mb or 0:.0f}: a second "
            f"grounding would add more than {PARTNER_MEMORY_SHARE:.0%}"
            + (f" (or {floor_mb:.0f} MB)" if floor_mb > 0 else "")
        )
    return None


def partner_limit_mb(memory_limit_mb: int) -> int:
    """The LAMA partner's memory limit: half the first search's (at least 64 MB)."""
    return max(64, memory_limit_mb // 2)


def lama_partner(
    kproblem, deadline: float, memory_limit_mb: int, partners: list, limit_mb: int | None = None
) -> KairosSearch:
    """A Kairos search of ``kproblem`` running LAMA alone until ``deadline`` on one thread (half
    the memory limit, or ``limit_mb`` when that is less), appended to ``partners`` (the caller
    abandons it)."""
    own = partner_limit_mb(memory_limit_mb)
    partner = KairosSearch(
        kproblem,
        timeout=max(0.001, deadline - time.monotonic()),
        anytime=False,
        memory_limit_mb=own if limit_mb is None else min(own, limit_mb),
        threads=1,
        search="lama",
    )
    partners.append(partner)
    return partner


def race_partner(
    search: KairosSearch,
    deadline: float,
    memory_limit_mb: int,
    stats: dict,
    partners: list,
    partner: KairosSearch | None = None,
    watch: _EarlyPlan | None = None,
    found: Callable[[Any], None] | None = None,
):
    """The first plan of ``search`` or of a partner Kairos search running LAMA alone (None:
    neither found one before ``deadline``, or the main search's own answer stands).

    Why: Kairos's default schedule gives its first search (LAMA) a fixed share of the time
    limit (20-25 %), then moves on to others; a problem whose LAMA search needs a little
    longer than that share (a loaded machine, a short limit) loses LAMA's plan (IPC-style
    turnandopen p03 needs LAMA for 2.2-2.9 s; with a 6 s limit LAMA is stopped at 1.2 s).
    The partner runs on the second core and finds the plan LAMA finds. When ``search`` ran on
    less than ``FULL_CPU_SHARE`` of a core until the partner joined (its LAMA phase got less
    CPU than Kairos alone on an idle core gives it) and its later phases answer first, the
    partner is waited for until it has had ``LAMA_CPU_SHARE`` of the search's limit in CPU
    time (:func:`_lama_owed`; the caller looks at both plans), so the load does not decide
    whether LAMA's plan is seen, for at most ``OWED_WAIT_SHARE`` of the time the search took.
    The partner (``partner`` when one already runs, else :func:`lama_partner`) is appended to ``partners`` (the caller abandons it); ``stats``
    records it; ``watch`` is polled meanwhile; ``found`` (the caller's validation) gets the
    search's plan before the partner is waited for, so the wait cannot make it late."""
    share = search.cpu_share()  # (before the partner takes a core)
    if partner is None:
        partner = lama_partner(search.kproblem, deadline, memory_limit_mb, partners)
    stats["partner"] = "lama"
    if share is not None:
        stats["cpu_share_at_partner"] = round(share, 2)
    owed = share is not None and share < FULL_CPU_SHARE
    main_alive = True
    while time.monotonic() < deadline + DEADLINE_GRACE_S:
        if watch is not None:
            watch()
        if main_alive:
            kplan = search.first(PARTNER_POLL_S)
            if kplan is not None:
                if owed:
                    if found is not None:
                        found(kplan)
                    took = time.monotonic() - search.started
                    until = min(deadline, time.monotonic() + OWED_WAIT_SHARE * took)
                    _lama_owed(partner, LAMA_CPU_SHARE * search.timeout, until, stats)
                return kplan
            kplan = partner.first(0.0)
        else:
            kplan = partner.first(min(0.1, deadline + DEADLINE_GRACE_S - time.monotonic()))
        if kplan is not None:
            stats["partner_found"] = True
            return kplan
        if main_alive and not search.running():
            main_alive = False
            out = search.outcome()
            if out.status != "timeout" and not (out.status == "unsolvable" and not out.proved):
                return None  # a proof, unsupported, memout: the main search's answer stands
        if not main_alive and not partner.running():  # its plan, if any, came between polls
            kplan = partner.first(0.0)
            if kplan is not None:
                stats["partner_found"] = True
            return kplan
    return None


WATCH_POLL_S = 0.002  # how often a wait for one search looks whether another has a plan


class _EarlyPlan:
    """Polled while the files' search is waited for: the canonical text's first plan is
    considered (validated, kept when better, handed to ``on_plan``) as soon as it exists,
    once. Why: a caller's first validated plan then comes with the first of the two texts'
    first plans, not with the files' (``solve`` still returns with the better of the two)."""

    def __init__(self, other: KairosSearch, plans: _Plans) -> None:
        self.other, self.plans, self.done = other, plans, False

    def __call__(self) -> None:
        if self.done or not self.other.has_plan():
            return
        self.done = True
        kplan = self.other.first(0.0)
        if kplan is not None:
            self.plans.consider(kplan, wins_tie=True)


def _first_watching(search: KairosSearch, timeout: float, watch: _EarlyPlan | None):
    """``search.first(timeout)``, calling ``watch`` every ``WATCH_POLL_S`` meanwhile until it
    has seen its plan (the files' plan is returned the moment it exists either way)."""
    if watch is None:
        return search.first(timeout)
    until = time.monotonic() + timeout
    while not watch.done:
        left = until - time.monotonic()
        kplan = search.first(min(WATCH_POLL_S, max(0.0, left)))
        if kplan is not None or left <= 0.0:
            return kplan
        watch()
        if not search.running():
            return search.first(0.0)
    return search.first(max(0.0, until - time.monotonic()))


def _lama_owed(partner: KairosSearch, budget_s: float, until: float, stats: dict) -> None:
    """Wait for ``partner``'s first plan (the caller looks at it) until it has one, it ends,
    its CPU time reaches ``budget_s`` (the CPU the search's own LAMA phase would have had on
    a core of its own) or ``until`` (monotonic s) comes. ``stats`` records the wait."""
    t = time.monotonic()
    while time.monotonic() < until and partner.running():
        cpu = partner.cpu_s()
        if cpu is None or cpu >= budget_s:
            break
        if partner.first(min(0.05, until - time.monotonic())) is not None:
            break
    stats["partner_waited_s"] = round(time.monotonic() - t, 3)


def _improve(search: KairosSearch, plans: _Plans, task: Task) -> None:
    """Anytime: each better plan until the quality deadline; when that ends before any plan,
    the same search goes on to its first plan or the deadline (the budget bounds the search
    for *better* plans, never the first one)."""
    until = task.quality_deadline + DEADLINE_GRACE_S
    while time.monotonic() < until:
        kplan = search.next_plan(min(0.25, until - time.monotonic()))
        if kplan is not None:
            plans.consider(kplan)
            if plans.best is not None and time.monotonic() > task.quality_deadline:
                break  # the budget is spent: the grace lets a plan found by then in, no better one
        elif not search.running():
            kplan = search.next_plan(0.0)
            if kplan is None:
                break
            plans.consider(kplan)
    if plans.best is None and not plans.rejected and not plans.late and search.running():
        kplan = search.first(task.deadline - time.monotonic() + DEADLINE_GRACE_S)
        if kplan is not None:
            plans.consider(kplan)


def _conclude(search: KairosSearch, plans: _Plans, task: Task) -> Outcome:
    """The outcome once the waiting is over: the best plan, else why there is none."""
    limit = task.deadline - task.t0
    stats = plans.stats
    if plans.best is None and plans.late:  # no validated plan in time: the limit decides
        return Outcome("timeout", KAIROS, message=plans.late[0], stats=stats)
    if plans.best is not None:
        best = plans.best
        return Outcome(
            "solved",
            KAIROS,
            best.plan,
            peak_concurrency=best.peak_concurrency,
            validated_by=best.validated_by,
            rejected_plans=plans.rejected,
            stats=stats,
        )
    if plans.rejected:
        return Outcome(
            "error",
            KAIROS,
            message=f"Kairos's plan failed validation: {plans.rejected[0]}",
            searched=False,
            rejected_plans=plans.rejected,
            stats=stats,
        )
    if search.running():  # our deadline came first: leave it to stop by itself
        return Outcome("timeout", KAIROS, message=f"Kairos found no plan in {limit:.3g} s", stats=stats)
    out = search.outcome()
    out.stats.update(stats)
    return out


class _Plans:
    """Kairos's plans as they come: each accepted by ``task.check`` (the one place plans are
    validated), the best kept; rejected and late ones remembered with why."""

    def __init__(self, task: Task, kp) -> None:
        self.task, self.kp = task, kp
        self.temporal = temporal(task.domain, task.problem)
        self.shift = task.anytime and task.check.reschedulable
        self.best: Verdict | None = None
        self.quality = float("inf")
        self.rejected: list[str] = []
        self.late: list[str] = []  # plans whose validation did not end before the deadline
        self.stats: dict = {}
        self._seen: set[tuple] = set()  # the plans considered (the same plan twice: judged once)

    def consider(self, kplan, wins_tie: bool = False) -> None:
        """Validate ``kplan`` and keep it when it is the first or better (``wins_tie``: or as
        good: the canonical text's plan, considered after the files', wins a tie)."""
        from plansys.planner.kairos_engine import plan_from_kairos

        task = self.task
        found = plan_from_kairos(kplan, self.temporal)
        sig = tuple((i.start, i.name, tuple(i.args), i.duration) for i in found.items)
        if sig in self._seen:
            return
        self._seen.add(sig)
        try:
            verdict = task.check.accept(found, deadline=task.deadline)
        except TimeoutError:
            self.late.append(
                f"Kairos found a plan of {len(found)} actions, but validating it did not end "
                f"within the {task.deadline - task.t0:.3g} s limit"
            )
            return
        if not verdict.ok:
            self.rejected.append(verdict.message)
            return
        q = plan_quality(task.domain, task.problem, verdict.plan, kplan.cost)
        if self.best is None and task.anytime and time.monotonic() > task.quality_deadline:
            self.stats["first_plan_after_budget"] = True
        if self.best is None or q < self.quality - 1e-9 or (wins_tie and q <= self.quality + 1e-9):
            self._take(verdict, q)
        if self.shift:  # after reporting Kairos's plan: the shift takes validations
            shifted = self._shifted(verdict.plan)
            if shifted is not None and shifted.plan.makespan < self.quality - 1e-9:
                self._take(shifted, shifted.plan.makespan)
                self.stats["shifted"] = self.stats.get("shifted", 0) + 1

    def _take(self, verdict: Verdict, quality: float) -> None:
        self.best, self.quality = verdict, quality
        self.stats["plans"] = self.stats.get("plans", 0) + 1
        if self.task.report is not None:
            self.task.report(verdict.plan, KAIROS)

    def _shifted(self, plan) -> Verdict | None:
        """``plan`` with its slack removed (:func:`~plansys.planner.reschedule.left_shift`),
        then its redundant actions (:func:`~plansys.planner.reschedule.drop_redundant`) and
        the slack that leaves, when shorter and both plansys's validator and Kairos's accept
        it (the verdict of ``task.check``); else None."""
        from plansys.planner.kairos_engine import kairos_accepts
        from plansys.planner.reschedule import drop_redundant, left_shift

        check, kp, until = self.task.check, self.kp, self.task.quality_deadline

        def candidate(p) -> bool:  # (most candidates fail: no bit walk)
            return check.native(p, expect_valid=False)[0] and kairos_accepts(kp, p)

        def accepted(p) -> Verdict | None:
            verdict = check.judge(p)
            return verdict if verdict.ok and kairos_accepts(kp, p) else None

        best = None
        shifted = left_shift(plan, candidate, until)
        if shifted is not plan and shifted.makespan < plan.makespan - 1e-9:
            best = accepted(shifted)
        base = best.plan if best is not None else plan
        lean = drop_redundant(base, candidate, until)
        if lean is not base:
            lean = left_shift(lean, candidate, until)
            if lean.makespan < base.makespan - 1e-9:
                best = accepted(lean) or best
        return best
