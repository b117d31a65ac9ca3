"""The :class:`Planner`: named engines or the ``auto`` portfolio, always validated.

Why a portfolio: no single engine is good everywhere here. The in-process search solves
the study's small problems in ~1 ms; Fast Downward on the timed-to-sequential
compilation (then rescheduled) solves PlanSys2's factory in a fraction of a second where
aries needs seconds and tamer does not finish; only aries / tamer find plans that need
required concurrency. ``auto`` therefore tries, in order:

1. ``native``: :mod:`plansys.planner.native_search` in this process (node/time budget),
   rescheduled, checked by the team's validator; it also proves unsolvability when the
   goal is unreachable in the delete relaxation;
2. the UP strategies in warm workers, two at a time (one per core), each with a real
   deadline: temporal problems ``fast-downward`` (sequentialised + rescheduled),
   ``aries``, ``tamer``, ``pyperplan``; classical ones ``fast-downward``, ``tamer``,
   ``aries``, ``pyperplan``. The first *validated* plan wins; the others are killed.

On a big problem (more than ``BIG_PROBLEM_OPS`` useful ground operators) step 2 starts
as soon as grounding is done, in parallel with step 1, and the in-process search then
also gives up on a heuristic plateau (``AUTO_PLATEAU_NODES`` expansions without a new
best h) instead of running out its 0.3 s budget: on a 2-core machine it would otherwise
hold the core the first UP strategy needs (measured: the 2-car factory took 0.50 s under
``auto`` against 0.43 s for Fast Downward alone).

Unsolvable / unsupported / timeout are results, never exceptions; only a bad planner
name or configuration raises :class:`~plansys.errors.PlannerError`.
"""

from __future__ import annotations

import atexit
import queue
import threading
import time
import weakref
from typing import Any

from plansys.errors import PlannerError

NATIVE = "native"
AUTO = "auto"
_TEMPORAL_ORDER = ("fast-downward", "aries", "tamer", "pyperplan")
_CLASSICAL_ORDER = ("fast-downward", "tamer", "aries", "pyperplan")

_LIVE: weakref.WeakSet[Planner] = weakref.WeakSet()


@atexit.register
def _close_all() -> None:  # pragma: no cover - exercised at interpreter exit
    for p in list(_LIVE):
        try:
            p.close()
        except Exception:
            pass


def _precheck(domain, problem) -> str | None:
    from plansys.planner.up_convert import precheck

    return precheck(domain, problem)


def _native_validate(domain, problem, plan) -> tuple[bool, str] | None:
    """The team's validator, or None while it is not available."""
    try:
        from plansys.semantics.validate import validate_plan
    except ImportError:
        return None
    rep = validate_plan(domain, problem, plan)
    return bool(rep.ok), str(getattr(rep, "message", "") or "")


class Planner:
    """Plans with one named engine or the ``auto`` portfolio; owns its warm workers.

    ``planner``: ``"auto"`` (default), ``"native"`` or any installed UP engine name
    (:func:`plansys.planner.engines.available_engines`). ``timeout``: default seconds per
    :meth:`solve`. ``workers``: number of warm worker processes (default 2, one per core).
    ``native_budget_s``: time for the in-process search (default 0.3 s inside ``auto``,
    the whole timeout for ``"native"``); ``native_max_nodes``: its node budget (20 000
    inside ``auto``, unbounded for ``"native"``).
    ``validate``: ``"native"`` (every plan, native or from a UP engine, is checked by
    plansys.semantics on the original model; UP's validator is consulted only to report a
    disagreement when that check fails) or ``"up"`` (every plan must pass UP's validator
    as well). ``prestart``: spawn the workers
    now so they are warm by the first solve that needs them.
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
    ) -> None:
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
        self._workers = max(1, int(workers))
        self._pool = None
        self._lock = threading.Lock()
        _LIVE.add(self)
        if prestart:
            self._get_pool().start()

    @staticmethod
    def _check_name(planner: str) -> str:
        from plansys.planner.engines import available_engines, canonical_name

        name = canonical_name(str(planner))
        if name not in (AUTO, NATIVE) and name not in available_engines():
            from plansys.planner.engines import is_known_engine

            if not is_known_engine(name):
                raise PlannerError(
                    f"unknown planner {planner!r}; installed engines: {', '.join(available_engines())} "
                    f"(or 'auto', the default portfolio, or 'native', the in-process search)"
                )
        return name

    # -- lifecycle ---------------------------------------------------------------
    def _get_pool(self):
        with self._lock:
            if self._pool is None:
                from plansys.planner.worker import WorkerPool

                self._pool = WorkerPool(self._workers)
            return self._pool

    def warm_up(self, timeout: float = 60.0) -> bool:
        """Start the UP workers and wait until they are warm (UP imported); True when all are.

        For callers that know they will need UP engines soon (benchmarks, a mission that
        plans big problems) and want the first solve to be warm."""
        return self._get_pool().wait_ready(time.monotonic() + timeout)

    def worker_pids(self) -> list[int]:
        return self._pool.pids() if self._pool is not None else []

    def close(self) -> None:
        """Stop every worker (and the engines' children); the Planner can be reused after."""
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.close()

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
    def solve(self, domain, problem, timeout: float | None = None, planner: str | None = None):
        """Plan for ``problem``: a :class:`~plansys.planner.plan.PlanResult` (never raises
        for unsolvable, unsupported or timeout). Every returned plan has been validated.

        ``planner`` overrides the Planner's strategy for this call (same names as the
        constructor), so one set of warm workers serves every engine."""
        from plansys.planner.plan import PlanResult

        name = self.planner if planner is None else self._check_name(planner)
        limit = float(timeout) if timeout is not None else self.timeout
        t0 = time.monotonic()
        deadline = t0 + limit
        attempts: list[dict] = []

        def done(status, planner, plan=None, message=""):
            return PlanResult(
                status=status,
                planner=planner,
                plan_time_s=time.monotonic() - t0,
                plan=plan,
                message=message,
                attempts=attempts,
            )

        if name not in (AUTO, NATIVE):
            why = _precheck(domain, problem)
            if why:
                attempts.append({"strategy": name, "status": "unsupported", "time_s": 0.0, "message": why})
                return done("unsupported", name, message=why)
            race = _Race(
                self._get_pool(),
                domain,
                problem,
                [name],
                deadline,
                attempts,
                stagger_s=0.0,
                validate=self.validate,
            )
            return done(*race.run_inline())  # one strategy: no scheduler / runner threads
        race: _Race | None = None

        def on_grounded(n_ops: int) -> int | None:
            # A big problem: the UP strategies start now, in their processes, while the
            # in-process search goes on; whichever validates first wins. The search then
            # gives up on a heuristic plateau instead of holding a core for its whole
            # budget (on 2 cores it would slow the UP strategy down; PlanSys2's 2- and 3-car
            # factories plateau after ~25 expansions and never recover within the budget).
            nonlocal race
            if name == AUTO and n_ops > self.BIG_PROBLEM_OPS and not _precheck(domain, problem):
                race = _Race(
                    self._get_pool(),
                    domain,
                    problem,
                    self._order(domain, problem),
                    deadline,
                    attempts,
                    self.stagger_s,
                    validate=self.validate,
                )
                race.start()
                return self.AUTO_PLATEAU_NODES
            return None

        res = self._native(
            domain,
            problem,
            deadline,
            attempts,
            on_grounded,
            stop=lambda: race is not None and race.finished(),
            name=name,
        )
        if res is not None:
            if race is not None:
                race.cancel()
            return done(*res)
        if name == NATIVE:
            last = attempts[-1]
            status = {"budget": "timeout"}.get(last["status"], last["status"])
            return done(
                status if status in ("unsolvable", "unsupported", "timeout", "error") else "error",
                NATIVE,
                message=last["message"],
            )
        if race is None:
            why = _precheck(domain, problem)
            if why:
                attempts.append({"strategy": "up", "status": "unsupported", "time_s": 0.0, "message": why})
                return done("unsupported", AUTO, message=why)
            race = _Race(
                self._get_pool(),
                domain,
                problem,
                self._order(domain, problem),
                deadline,
                attempts,
                self.stagger_s,
                validate=self.validate,
            )
            race.start()
        return done(*race.wait())

    BIG_PROBLEM_OPS = 150
    AUTO_PLATEAU_NODES = 32  # expansions without heuristic progress, once UP strategies race
    AUTO_NATIVE_BUDGET_S = 0.3
    AUTO_NATIVE_MAX_NODES = 20_000
    stagger_s = 1.0

    @staticmethod
    def _order(domain, problem) -> list[str]:
        from plansys.planner.engines import available_engines

        temporal = bool(domain.durative_actions) or bool(problem.timed_literals)
        installed = set(available_engines())
        return [e for e in (_TEMPORAL_ORDER if temporal else _CLASSICAL_ORDER) if e in installed]

    def _native(self, domain, problem, deadline, attempts, on_grounded=None, stop=None, name=AUTO):
        """Try the in-process strategy; a result tuple for ``done`` or None to go on."""
        t = time.monotonic()
        # 'native' alone gets the whole time limit; inside 'auto' it is the cheap first try
        default = self.AUTO_NATIVE_BUDGET_S if name == AUTO else float("inf")
        budget = max(
            0.0, min(self.native_budget_s if self.native_budget_s is not None else default, deadline - t)
        )
        try:
            from plansys.planner.native_search import plan_natively

            nodes = self.native_max_nodes or (self.AUTO_NATIVE_MAX_NODES if name == AUTO else 10**9)
            res, plan = plan_natively(domain, problem, nodes, budget, on_grounded=on_grounded, stop=stop)
        except ImportError as exc:  # the semantics package is not complete yet
            attempts.append(
                {
                    "strategy": NATIVE,
                    "status": "unsupported",
                    "time_s": time.monotonic() - t,
                    "message": f"in-process search unavailable: {exc}",
                }
            )
            return None
        except Exception as exc:
            attempts.append(
                {
                    "strategy": NATIVE,
                    "status": "error",
                    "time_s": time.monotonic() - t,
                    "message": f"{type(exc).__name__}: {exc}",
                }
            )
            return None
        att = {
            "strategy": NATIVE,
            "status": res.status,
            "time_s": time.monotonic() - t,
            "message": res.message,
            "expanded": res.expanded,
        }
        attempts.insert(0, att)
        if res.status == "unsolvable" and res.proof:
            return ("unsolvable", NATIVE, None, res.message)
        if res.status != "solved" or plan is None:
            return None
        verdict = _native_validate(domain, problem, plan)
        if verdict is None or self.validate == "up":
            up_verdict = self._validate_up(domain, problem, plan, deadline)
            if up_verdict is None:
                att.update(
                    status="error", message="plan found but no validator available before the deadline"
                )
                return None
            if verdict is not None and verdict[0] != up_verdict[0]:
                att["validators_disagree"] = {"native": verdict, "up": up_verdict}
            verdict = (
                up_verdict if verdict is None else (verdict[0] and up_verdict[0], verdict[1] or up_verdict[1])
            )
        ok, why = verdict
        att["time_s"] = time.monotonic() - t
        if not ok:
            att.update(status="error", message=f"rescheduled plan failed validation: {why}")
            return None
        att["status"] = "solved"
        return ("solved", NATIVE, plan, "")

    def _validate_up(self, domain, problem, plan, deadline):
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


class _Race:
    """UP strategies in warm workers, at most ``pool.size`` at a time, first valid plan wins.

    The scheduler runs in its own thread so the in-process search can run meanwhile.
    Strategies start in ``order``; while the first one runs, the next waits ``stagger_s``
    (a fast first strategy then never costs a killed worker), but starts at once when an
    earlier one ends without a plan. Losers and late runners are killed with their
    process group; the pool replaces them in the background.
    """

    def __init__(
        self,
        pool,
        domain,
        problem,
        order: list[str],
        deadline: float,
        attempts: list[dict],
        stagger_s: float = 1.0,
        validate: str = "native",
    ) -> None:
        self.pool, self.domain, self.problem = pool, domain, problem
        self.order, self.deadline, self.attempts = list(order), deadline, attempts
        self.stagger_s = stagger_s
        self.validate = validate
        self._key: tuple[bytes, bytes] | None = None
        self._key_lock = threading.Lock()
        self.results: queue.Queue = queue.Queue()
        self.cancelled = threading.Event()
        self.running: dict[str, Any] = {}
        self.lock = threading.Lock()
        self.final: tuple | None = None
        self.won_elsewhere = False
        self._inline = False
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._schedule, daemon=True)

    def start(self) -> None:
        self._thread.start()

    def run_inline(self) -> tuple:
        """Run a one-strategy race in the calling thread and return its result.

        Same scheduling, deadline and attempt records as :meth:`start` + :meth:`wait`,
        without the two threads (starting them costs ~1 ms, a fifth of a warm small solve).
        """
        assert len(self.order) == 1, "inline races run one strategy"
        self._inline = True
        self._schedule()
        assert self.final is not None
        return self.final

    def finished(self) -> bool:
        return self._done.is_set() and self.final is not None and self.final[0] == "solved"

    def cancel(self) -> None:
        """Another strategy won: stop everything (called from the solving thread)."""
        self.won_elsewhere = True
        self.cancelled.set()
        self._thread.join(timeout=5.0)

    def wait(self) -> tuple:
        self._thread.join()
        assert self.final is not None
        return self.final

    def _run_one(self, strategy: str) -> None:
        from plansys.planner.worker import WorkerDied

        t = time.monotonic()
        w = self.pool.acquire(self.deadline)
        if w is None:
            self.results.put(
                (strategy, {"status": "timeout", "message": "no free worker before the deadline"}, t)
            )
            return
        with self.lock:
            if self.cancelled.is_set():
                self.pool.release(w)
                return
            self.running[strategy] = w
        with self._key_lock:  # one digest (and pickle) per race, shared by its strategies
            if self._key is None:
                from plansys.planner.engines import model_key

                self._key = model_key(self.domain, self.problem)
        key, blob = self._key
        remaining = max(0.01, self.deadline - time.monotonic())
        req = {"engine": strategy, "timeout": remaining, "validate": self.validate}
        try:
            reply, broken = w.solve(key, blob, req, self.deadline), False
        except TimeoutError:
            reply, broken = (
                {"status": "timeout", "message": f"{strategy} did not finish in time; worker killed"},
                True,
            )
        except WorkerDied as exc:
            reply, broken = {"status": "error", "message": str(exc)}, True
        with self.lock:
            self.running.pop(strategy, None)
        self.pool.release(w, broken=broken)
        self.results.put((strategy, reply, t))

    def _schedule(self) -> None:
        from plansys.planner.plan import Plan, PlanItem

        todo = list(self.order)
        launched: list[str] = []
        finished: set[str] = set()
        threads = []
        active = 0
        last_launch = 0.0
        final = None
        while (todo or active) and final is None and not self.cancelled.is_set():
            now = time.monotonic()
            if now >= self.deadline and self.results.empty():  # a reply already queued arrived in time
                break
            if todo and active < self.pool.size and (active == 0 or now - last_launch >= self.stagger_s):
                s = todo.pop(0)
                if self._inline:
                    launched.append(s)
                    self._run_one(s)  # its result is in self.results when it returns
                    active += 1
                    last_launch = now
                    continue
                th = threading.Thread(target=self._run_one, args=(s,), daemon=True)
                th.start()
                threads.append(th)
                launched.append(s)
                active += 1
                last_launch = now
                continue
            wait = self.deadline - now + 0.5
            if todo and active < self.pool.size:
                wait = min(wait, max(0.0, last_launch + self.stagger_s - now))
            try:
                strategy, reply, t = self.results.get(timeout=min(wait, 0.05) if wait > 0 else 0.0)
            except queue.Empty:
                continue
            active -= 1
            finished.add(strategy)
            att = {
                "strategy": strategy,
                "status": reply.get("status", "error"),
                "time_s": time.monotonic() - t,
                "message": reply.get("message", ""),
                "steps": reply.get("steps", []),
            }
            for k in ("engine_time_s", "validated_by", "validators_disagree"):
                if k in reply:
                    att[k] = reply[k]
            self.attempts.append(att)
            st = att["status"]
            if st == "solved" and reply.get("plan") is not None:
                final = ("solved", strategy, Plan(items=[PlanItem(**it) for it in reply["plan"]]), "")
            elif st == "unsolvable" and (reply.get("proof") or len(self.order) == 1):
                final = ("unsolvable", strategy, None, att["message"])
        # stop whatever still runs: kill its worker group (a fresh worker replaces it)
        with self.lock:
            self.cancelled.set()
            victims = list(self.running.items())
        for _, w in victims:
            w.kill()
        for th in threads:
            th.join(timeout=2.0)
        while True:  # replies that arrived while stopping still count as attempts
            try:
                strategy, reply, t = self.results.get_nowait()
            except queue.Empty:
                break
            finished.add(strategy)
            stopped = final is not None or self.won_elsewhere
            self.attempts.append(
                {
                    "strategy": strategy,
                    "status": "cancelled" if stopped else reply.get("status", "error"),
                    "time_s": time.monotonic() - t,
                    "message": reply.get("message", ""),
                }
            )
        stopped = final is not None or self.won_elsewhere
        for s in launched:
            if s not in finished:
                self.attempts.append(
                    {
                        "strategy": s,
                        "status": "cancelled" if stopped else "timeout",
                        "time_s": None,
                        "message": "stopped: another strategy won"
                        if stopped
                        else "deadline reached; worker killed",
                    }
                )
        for s in todo:
            self.attempts.append({"strategy": s, "status": "not-run", "time_s": None, "message": ""})
        self.final = final if final is not None else _summarise(self.attempts, self.order)
        self._done.set()


def _summarise(attempts: list[dict], order: list[str]) -> tuple:
    sts = [a["status"] for a in attempts if a["strategy"] != NATIVE]
    msgs = "; ".join(
        f"{a['strategy']}: {a['status']}" + (f" ({a['message']})" if a.get("message") else "")
        for a in attempts
    )
    name = order[0] if len(order) == 1 else AUTO
    if any(s == "timeout" for s in sts):
        return ("timeout", name, None, msgs)
    if any(s == "unsolvable" for s in sts):
        return ("unsolvable", name, None, msgs)
    if sts and all(s in ("unsupported", "not-run") for s in sts):
        return ("unsupported", name, None, msgs)
    return ("error", name, None, msgs)


def plan_problem(domain, problem, planner: str = AUTO, timeout: float = 10.0):
    """One-shot convenience: a :class:`Planner` for one solve, closed afterwards."""
    with Planner(planner=planner, timeout=timeout) as p:
        return p.solve(domain, problem)
