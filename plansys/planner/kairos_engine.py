"""Kairos (``kairos-planner``, PlanSys2's default planner) as a plansys engine, in this process.

Path: plansys's model -> PDDL text (:mod:`plansys.pddl.writer`) -> ``kairos.parse_domain`` /
``parse_problem`` -> a ``kairos.Planner`` search -> each plan mapped back onto plansys's
names (lower case) as a :class:`~plansys.planner.plan.Plan`. The caller validates it.

Why in this process and not in a warm worker (measured on this machine, 2 shared cores,
``benchmarks/bench_planner.py``): the whole path costs ~0.6 ms on PlanSys2's small problems
and ~13 ms on the 3-robot factory, where a worker round trip alone costs ~1-2 ms plus the
pickling of the model. Kairos honours its own time limit in every phase we measured
(grounding millions of facts included, 2-40 ms late), and a search that has not stopped
yet when plansys's deadline comes is simply left behind: :meth:`KairosSearch.abandon` asks
it to stop and returns at once (the C++ thread ends by itself; the longest measured
was 1.5 s, inside the SAS+ translation of a large factory). The memory limit is Kairos's own
``memory_limit_mb`` (it counts its allocations; RLIMIT_AS would limit the whole Python
process, the caller's data included).

Why ``Planner.start`` + ``wait_first`` and not ``Planner.solve``: ``solve`` returns ~5 ms
after the search ends (its wait loop), ``wait_first`` as soon as the plan exists (0.6 ms
against 5.2 ms on PlanSys2's ``simple`` problem).

Parsed problems are cached by their PDDL text (the writer is ~0.1-0.3 ms, Kairos's parser
about the same): a warm caller that plans the same knowledge base twice parses once.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from typing import Any

from plansys.pddl import model as m
from plansys.planner.outcome import Outcome

KAIROS = "kairos"
CACHE_SIZE = 8
DEFAULT_MEMORY_MB = 2048
_CACHE: OrderedDict[tuple[str, str], Any] = OrderedDict()
_CACHE_LOCK = threading.Lock()
_DOMAINS: OrderedDict[str, Any] = OrderedDict()  # domain text -> kairos.Domain


class KairosInputError(Exception):
    """Kairos rejected plansys's PDDL text (a feature or quirk it reads differently)."""


class KairosOutOfTime(Exception):
    """Getting the task into Kairos (writing it, parsing it) would end past the deadline."""


# kairos.parse_problem holds the GIL for the whole parse (measured: a 5 ms ticker thread
# waits 0.56 s while it reads 6.1 MB), so nothing in the process (the CLI's watchdog
# included) can act until it returns: a parse that cannot end before the deadline is not
# started. Its throughput here: 11 MB/s at load 6, ~5.5 MB/s at load 12; the slow end is
# assumed, so a parse that is started ends in time on a loaded machine too.
PARSE_BYTES_PER_S = 4e6
# models this big are written in a helper thread the deadline can abandon (the writer is
# pure Python: 2.4 s for road_trip at 20,000 objects); smaller ones are written inline
WRITE_IN_THREAD_ABOVE = 5000


def _written(domain: m.Domain, problem: m.Problem, deadline: float | None) -> tuple[str, str]:
    """plansys's canonical PDDL text of the model (:func:`plansys.planner.canonical.canonical_texts`:
    the same whatever order a knowledge base was filled in); ``KairosOutOfTime`` when writing
    passes ``deadline`` (the writing thread is left to finish by itself; it changes nothing)."""
    from plansys.planner.canonical import canonical_texts

    size = len(problem.init_facts) + len(problem.init_fluents) + len(problem.objects)
    if deadline is None or size <= WRITE_IN_THREAD_ABOVE:
        return canonical_texts(domain, problem)
    import time

    box: list = []
    th = threading.Thread(
        target=lambda: box.append(canonical_texts(domain, problem)),
        name="plansys-pddl-writer",
        daemon=True,
    )
    th.start()
    th.join(max(0.0, deadline - time.monotonic()))
    if not box:
        raise KairosOutOfTime(
            f"writing the model ({size} objects and initial values) as PDDL for Kairos did not finish in time"
        )
    return box[0]


def available() -> bool:
    import importlib.util

    return importlib.util.find_spec("kairos") is not None


def _diagnostics_text(diags) -> str:
    return "; ".join(str(d) for d in diags)


def kairos_problem(
    domain: m.Domain, problem: m.Problem, texts: tuple[str, str] | None = None, deadline: float | None = None
):
    """The parsed ``kairos.Problem`` for plansys's model (cached by PDDL text).

    ``texts``: the domain and problem files the model was read from, unchanged; Kairos then
    reads exactly them; without them, plansys's canonical text
    (:func:`plansys.planner.canonical.canonical_texts`). Why it matters: Kairos's search
    breaks ties in the order of the text's declarations, so the same problem in another
    order can take Kairos a different path (bench's IPC-style set: depots p02 first plan
    makespan 53.2 from a text with sorted facts, 43.4 from the file; depots p03 the other way
    round, 67.3 against 82.3). With ``texts``, ``planner="kairos"`` returns the plans Kairos
    alone returns. Raises :class:`KairosInputError` with Kairos's
    diagnostics when it rejects the text. ``deadline`` (monotonic s): raise
    :class:`KairosOutOfTime` instead of writing or parsing past it (see
    ``PARSE_BYTES_PER_S``)."""
    import kairos

    key = texts if texts is not None else _written(domain, problem, deadline)
    with _CACHE_LOCK:
        got = _CACHE.get(key)
        if got is not None:
            _CACHE.move_to_end(key)
            return got
    if deadline is not None:
        import time

        need = (len(key[0]) + len(key[1])) / PARSE_BYTES_PER_S
        left = deadline - time.monotonic()
        if need > left:
            raise KairosOutOfTime(
                f"Kairos's parser would need ~{need:.2f} s for {len(key[1]) / 1e6:.1f} MB of PDDL; "
                f"{max(0.0, left):.2f} s were left"
            )
    try:
        with _CACHE_LOCK:
            kd = _DOMAINS.get(key[0])
        if kd is None:  # a knowledge base's next problem has the same domain: parse it once
            kd = kairos.parse_domain(key[0], "domain.pddl")
            with _CACHE_LOCK:
                _DOMAINS[key[0]] = kd
                while len(_DOMAINS) > 4:
                    _DOMAINS.popitem(last=False)
        kp = kairos.parse_problem(key[1], kd, "problem.pddl")
    except kairos.PddlError as exc:
        raise KairosInputError(f"Kairos does not read plansys's PDDL: {exc}") from None
    with _CACHE_LOCK:
        _CACHE[key] = kp
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
    return kp


def kairos_accepts(kproblem, plan) -> bool:
    """Does ``kairos.validate`` (VAL's semantics) accept plansys's ``plan`` for ``kproblem``?

    Used where plansys changes a plan Kairos found (:func:`~plansys.planner.reschedule.left_shift`):
    plansys's validator reads happenings as UP does and accepts two interfering actions at
    one instant, which VAL rejects; a changed plan must satisfy both."""
    import kairos

    try:
        return bool(kairos.validate(kproblem, kairos.parse_plan(plan.to_text())).valid)
    except Exception:  # a plan Kairos cannot read back is not one to hand out
        return False


def plan_from_kairos(kplan, temporal: bool):
    """A Kairos plan as plansys's :class:`~plansys.planner.plan.Plan` (lower-case names).

    Classical plans keep Kairos's step order with starts 0, 1, 2, ... (plansys's
    convention for sequential plans) and duration 0."""
    from plansys.planner.plan import Plan, PlanItem

    items = []
    add = items.append
    make = PlanItem.of  # (a memo of the lower-cased names measured slower than str.lower)
    last = -math.inf
    ordered = True  # Kairos lists a plan's steps by start: no sort then
    for k, st in enumerate(kplan.steps):
        name, args = st.name, st.args
        if not name.islower():  # (a check, not a copy: names are lower case in most files)
            name = name.lower()
        if not all(map(str.islower, args)):
            args = [a.lower() for a in args]
        if temporal:
            start = float(st.time)
            if start < last:
                ordered = False
            last = start
            add(make(start, name, args, float(st.duration)))
        else:
            add(make(float(k), name, args, 0.0))
    if not ordered:
        items.sort(key=_start)
    return Plan.of(items)


def _start(item) -> float:
    return item.start


def _outcome(result) -> Outcome:
    """A finished ``kairos.Search``'s result as an :class:`Outcome` (its statistics in
    ``stats``, Kairos's own status name as ``stats["kairos_status"]``)."""
    import kairos

    S = kairos.Status
    st = result.status
    text = _diagnostics_text(result.diagnostics)
    stats = result.stats
    peak = stats.peak_memory_bytes / 1e6 if stats.peak_memory_bytes else None
    info = {
        "kairos_status": st.name.lower(),
        "ground_ms": stats.ground_ms,
        "search_ms": stats.search_ms,
        "total_ms": stats.total_ms,
        "expanded": stats.expanded,
        "actions": stats.actions,
    }
    status, proved = "error", False
    if st == S.SOLVED:
        status = "solved"
    elif st == S.UNSOLVABLE:
        status, proved = "unsolvable", True
        text = text or "Kairos proved that no plan exists"
    elif st == S.NO_PLAN_FOUND:
        status = "unsolvable"
        text = f"Kairos found no plan (not a proof): {text}" if text else "Kairos found no plan (not a proof)"
    elif st == S.TIMEOUT:
        status = "timeout"
    elif st in (S.OUT_OF_MEMORY, S.GROUNDING_TOO_LARGE):
        status = "memout"
    elif st in (S.UNSUPPORTED, S.INVALID_INPUT):
        status = "unsupported"
    elif st == S.CANCELLED:
        status = "timeout"
    caveat = status == "unsolvable" and "overlapping itself" in text
    if caveat:  # "no plan ... with no durative action overlapping itself (as in POPF)"
        proved = False
    return Outcome(
        status,
        KAIROS,
        message=text,
        proved=proved,
        self_overlap_caveat=caveat,
        peak_memory_mb=peak,
        stats=info,
    )


class KairosSearch:
    """One Kairos search running in its own (C++) thread.

    ``anytime=False``: stop at the first plan (:meth:`first`); ``anytime=True``: keep
    improving until ``timeout`` (:meth:`next_plan` returns each better plan). ``search``:
    one of Kairos's searches (``lama``, ``ff``, ...) instead of its time-sliced default."""

    def __init__(
        self,
        kproblem,
        timeout: float,
        anytime: bool = False,
        memory_limit_mb: int = DEFAULT_MEMORY_MB,
        threads: int = 1,
        search: str | None = None,
    ) -> None:
        import time

        import kairos

        _bury_finished()
        self.kproblem = kproblem
        self.timeout = max(0.001, float(timeout))
        self._planner = kairos.Planner()
        extra = {"search": search} if search else {}
        with _START_LOCK:  # (the threads that appear during start() are this search's)
            before = _thread_ids()
            self.started = time.monotonic()
            self._search = self._planner.start(
                kproblem,
                timeout=self.timeout,
                anytime=anytime,
                threads=threads,
                memory_limit_mb=int(memory_limit_mb),
                **extra,
            )
            after = _thread_ids() if before is not None else None
        # (a search of more threads starts its helpers later: its CPU time is not measured)
        measured = threads == 1 and after is not None and before is not None
        self._threads = sorted(after - before) if measured else None
        self._cpu_seen: dict[int, float] = {}

    def cpu_s(self) -> float | None:
        """CPU seconds the search's own threads have used so far (what each stopped thread had
        last time it was asked, for one that has ended); None where it is not measured (a
        search of more than one thread, no per-thread CPU clock, or no thread appeared while it
        started).

        Why: Kairos's schedule hands its searches their shares of the time limit by the wall
        clock, so a search beside another on a shared core gets less work done in each; its
        CPU time says how much it really got (see ``strategies.kairos.race_partner``)."""
        if not self._threads:
            return None
        import time

        total = 0.0
        for tid in self._threads:
            try:
                self._cpu_seen[tid] = time.clock_gettime(_thread_cpu_clock(tid))
            except (OSError, OverflowError, ValueError):
                pass  # ended: its last reading stands
            total += self._cpu_seen.get(tid, 0.0)
        return total

    def cpu_share(self) -> float | None:
        """:meth:`cpu_s` per second of wall time since the search started (1.0: a core of its
        own); None when not measurable."""
        import time

        cpu = self.cpu_s()
        wall = time.monotonic() - self.started
        return None if cpu is None or wall <= 0 else cpu / wall

    def first(self, timeout: float):
        """The first plan, waiting at most ``timeout`` s; None when there is none (yet)."""
        if self._search is None:
            return None
        return self._search.wait_first(max(0.0, timeout))

    def has_plan(self) -> bool:
        """Has the search found a plan yet (without waiting)?"""
        return self._search is not None and self._search.best() is not None

    def next_plan(self, timeout: float):
        """The next better plan (anytime), waiting at most ``timeout`` s; None when none came."""
        if self._search is None:
            return None
        return self._search.next_plan(max(0.0, timeout))

    def running(self) -> bool:
        """Is the search still running (not stopped, not ended)?"""
        return self._search is not None and self._search.running()

    def outcome(self) -> Outcome:
        """How the search ended (waits for its end: call when :meth:`running` is False)."""
        if self._search is None:
            return Outcome("error", KAIROS, message="the search was released")
        return _outcome(self._search.wait())

    def release(self) -> None:
        """:meth:`abandon`, and drop this object's hold on Kairos's search (its grounded task)
        so that its memory goes before another search of the same problem grounds: then
        :meth:`running` is False and :meth:`outcome` says it was released."""
        if self._search is None:
            return
        self.abandon()
        self._search = self._planner = None

    def abandon(self) -> None:
        """Ask the search to stop and return at once (it ends by itself in its thread).

        A search still running is kept in ``_ABANDONED`` until it has ended: dropping the
        last reference to a running ``kairos.Search`` waits for its thread (measured: 0.44 s
        past a 1 s limit on a 10-car factory, in the SAS+ translation)."""
        if self._search is None:
            return
        self._search.stop()
        if self._search.running():
            with _ABANDONED_LOCK:
                _ABANDONED.append((self._search, self._planner))


_ABANDONED: list = []
_ABANDONED_LOCK = threading.Lock()
_START_LOCK = threading.Lock()


def _thread_ids() -> set[int] | None:
    """This process's thread ids (Linux ``/proc/self/task``), None where there is none."""
    import os

    try:
        return {int(t) for t in os.listdir("/proc/self/task")}
    except (OSError, ValueError):
        return None


def _thread_cpu_clock(tid: int) -> int:
    """The clock id of thread ``tid``'s CPU-time clock (Linux: the kernel's
    ``MAKE_THREAD_CPUCLOCK(tid, CPUCLOCK_SCHED)``, which ``clock_gettime`` reads for any thread
    of this process)."""
    return ((~tid) << 3) | 6


def wait_abandoned(until: float) -> bool:
    """Wait until every abandoned search has ended (monotonic ``until`` at the latest) and
    drop them; whether all had. Why: a search told to stop still holds its grounded task
    until its thread ends (patrol at 1,000 objects: 135 MB held, 46 MB once they ended)."""
    import time

    while True:
        _bury_finished()
        with _ABANDONED_LOCK:
            if not _ABANDONED:
                return True
        if time.monotonic() >= until:
            return False
        time.sleep(0.005)


def _bury_finished() -> None:
    with _ABANDONED_LOCK:
        _ABANDONED[:] = [(s, p) for s, p in _ABANDONED if s.running()]


SOURCE_CHECK_MAX_BYTES = 1 << 20
_SOURCES: OrderedDict[tuple, tuple] = OrderedDict()
# (file key, ModelSnapshot(domain), ModelSnapshot(problem), texts) of models found equal to their files
_VERIFIED: list[tuple] = []


def source_texts(domain: m.Domain, problem: m.Problem) -> tuple[str, str] | None:
    """The files ``domain`` and ``problem`` were read from, when the models still say exactly
    what those files say (compared with a fresh read, cached by path, size and mtime); else None.

    Why: Kairos then reads the user's own files and searches as Kairos alone does (see
    :func:`kairos_problem`), also for library callers that pass only the models. Files over
    ``SOURCE_CHECK_MAX_BYTES`` are not re-read (the check would cost more than it saves)."""
    import os

    from plansys.pddl import parse_domain, parse_problem
    from plansys.pddl.snapshot import text_as_read

    dt, pt = text_as_read(domain), text_as_read(problem)
    if dt is not None and pt is not None:  # read by plansys's reader and unchanged since
        return dt, pt
    ds, ps = domain.source, problem.source
    if not ds or not ps:
        return None
    try:
        st_d, st_p = os.stat(ds), os.stat(ps)
    except OSError:
        return None
    if st_d.st_size + st_p.st_size > SOURCE_CHECK_MAX_BYTES:
        return None
    key = (ds, ps, st_d.st_size, st_d.st_mtime_ns, st_p.st_size, st_p.st_mtime_ns)
    for vkey, dsnap, psnap, texts in _VERIFIED:  # the same models as last time: no deep comparison
        if vkey == key and dsnap.matches(domain) and psnap.matches(problem):
            return texts
    got = _SOURCES.get(key)
    if got is None:
        try:
            with open(ds, encoding="utf-8") as f:
                dt = f.read()
            with open(ps, encoding="utf-8") as f:
                pt = f.read()
            d2 = parse_domain(dt, file=ds)
            p2 = parse_problem(pt, file=ps, domain=d2)
        except Exception:  # unreadable now: plansys's own text will do
            got = (None, None, None, None)
        else:
            got = (dt, pt, d2, p2)
        _SOURCES[key] = got
        while len(_SOURCES) > 4:
            _SOURCES.popitem(last=False)
    dt, pt, d2, p2 = got
    if d2 is None or not (domain is d2 or domain == d2) or not (problem is p2 or problem == p2):
        return None
    from plansys.pddl.snapshot import ModelSnapshot

    _VERIFIED.insert(0, (key, ModelSnapshot(domain), ModelSnapshot(problem), (dt, pt)))
    del _VERIFIED[4:]
    return dt, pt
