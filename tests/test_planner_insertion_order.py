"""Plans do not depend on the order a knowledge base was filled in, and the plan from a
knowledge base is the plan from a well-ordered file (PlanSys2's executor tests)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from plansys.pddl import parse_problem, read_domain, read_problem
from plansys.planner import Planner
from plansys.planner.canonical import canonical_texts, natural
from plansys.problem_expert import ProblemExpert
from tests.corpus import corpus_file
from tests.insertion_orders import filled_in_random_order

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from factory_problems import plansys2_factory_problem_text  # noqa: E402

# PlanSys2's executor_client_ordered_sub_goals: the charging domain, patrol wp1 and wp2; the
# test expects wp1 first (move 5, patrol 5, move 5, patrol 5: makespan 20)
ORDERED_SUB_GOALS = """(define (problem ordered_sub_goals) (:domain charging)
  (:objects r2d2 - robot wp0 wp1 wp2 - waypoint)
  (:init (robot_at r2d2 wp0)
    (connected wp0 wp1) (connected wp1 wp0) (connected wp0 wp2) (connected wp2 wp0)
    (connected wp1 wp2) (connected wp2 wp1)
    (= (speed r2d2) 1.0) (= (max_range r2d2) 100.0) (= (state_of_charge r2d2) 100.0)
    (= (distance wp0 wp1) 5.0) (= (distance wp1 wp0) 5.0) (= (distance wp0 wp2) 15.0)
    (= (distance wp2 wp0) 15.0) (= (distance wp1 wp2) 5.0) (= (distance wp2 wp1) 5.0))
  (:goal (and (patrolled wp1) (patrolled wp2))))"""


@pytest.fixture(scope="module")
def planner():
    with Planner(timeout=20.0) as p:
        yield p


def _file(domain_name: str, text: str, tmp_path: Path):
    """A well-ordered problem file and the models read from it (as ``plansys plan`` reads them)."""
    d = read_domain(corpus_file(domain_name))
    f = tmp_path / "problem.pddl"
    f.write_text(text)
    return d, read_problem(f, d)


def _filled(domain, problem, seed: int) -> ProblemExpert:
    return filled_in_random_order(domain, problem, seed)


def _steps(result) -> list[str]:
    assert result.solved, result.message
    return [item.to_text() for item in result.plan.items]


def test_names_compare_in_natural_order():
    assert sorted(["wp10", "wp2", "wp1", "car_10", "car_9"], key=natural) == [
        "car_9",
        "car_10",
        "wp1",
        "wp2",
        "wp10",
    ]


def test_the_canonical_text_is_the_same_for_every_insertion_order(tmp_path):
    d, p = _file("plansys2_executor__test__pddl__domain_charging.pddl", ORDERED_SUB_GOALS, tmp_path)
    texts = {canonical_texts(d, _filled(d, p, seed).to_problem())[1] for seed in range(5)}
    assert len(texts) == 1
    (text,) = texts
    assert text.index("(robot_at r2d2 wp0)") < text.index("(connected wp0 wp1)")  # what changes, first


def test_ordered_sub_goals_from_the_knowledge_base_patrol_wp1_then_wp2(planner, tmp_path):
    d, p = _file("plansys2_executor__test__pddl__domain_charging.pddl", ORDERED_SUB_GOALS, tmp_path)
    from_file = _steps(planner.solve(d, p))
    for seed in range(3):
        res = planner.solve(d, _filled(d, p, seed).to_problem())
        assert _steps(res) == from_file
        assert res.makespan == pytest.approx(20.0)  # POPF's plan in PlanSys2's test
    patrols = [s for s in from_file if "(patrol" in s]
    assert patrols[0].endswith("(patrol r2d2 wp1)  [5.000]") and "wp2" in patrols[1]


def test_ten_insertion_orders_of_the_factory_give_one_plan_the_files(planner, tmp_path):
    d, p = _file(
        "plansys2_domain_expert__test__pddl__factory.pddl", plansys2_factory_problem_text(3, 3), tmp_path
    )
    from_file = _steps(planner.solve(d, p))
    plans = {tuple(_steps(planner.solve(d, _filled(d, p, seed).to_problem()))) for seed in range(10)}
    assert plans == {tuple(from_file)}
    assert planner.solve(d, p).makespan <= 45.008 + 1e-9


@pytest.mark.parametrize("problem", ["problem_simple_1"])
def test_the_executor_tests_problems_plan_the_same_from_a_knowledge_base(planner, problem):
    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_simple.pddl"))
    p = read_problem(corpus_file(f"plansys2_executor__test__pddl__{problem}.pddl"), d)
    from_file = _steps(planner.solve(d, p))
    for seed in range(3):
        assert _steps(planner.solve(d, _filled(d, p, seed).to_problem())) == from_file


def test_the_in_process_search_plans_the_same_for_every_insertion_order(planner, tmp_path):
    d, p = _file(
        "plansys2_domain_expert__test__pddl__factory.pddl", plansys2_factory_problem_text(2, 1), tmp_path
    )  # 14 actions, a quarter of a second (the 2 x 2 factory took the search 19 s on a loaded machine)
    plans = {
        tuple(_steps(planner.solve(d, _filled(d, p, seed).to_problem(), planner="native")))
        for seed in range(4)
    }
    assert len(plans) == 1


def test_a_problem_from_files_gets_the_better_of_the_files_order_and_the_canonical_one(planner, tmp_path):
    # the charging problem with its facts listed by name: Kairos's first plan on this text goes
    # to wp2 first (makespan 30); the canonical text's plan (makespan 20) is taken
    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(ORDERED_SUB_GOALS, domain=d)
    from plansys.pddl.writer import write_domain, write_problem

    sorted_text = write_problem(p, d)  # the writer's default: facts sorted by name
    res = planner.solve(d, p, pddl_texts=(write_domain(d), sorted_text))
    alone = planner.solve(d, p, pddl_texts=(write_domain(d), sorted_text), planner="kairos")
    assert res.makespan == pytest.approx(20.0) and res.attempts[0].stats["canonical_order"] == "compared"
    assert alone.makespan == pytest.approx(
        30.0
    )  # planner="kairos" reads the text alone, as Kairos alone does


def test_a_big_problem_from_files_gets_the_canonical_texts_plan_searched_after_the_files(
    planner, monkeypatch
):
    # the same case as a problem above the concurrent partner's size: the canonical text is
    # searched once the files' search is released (one grounding at a time), and its better
    # plan (makespan 20 against the files' 30) is still taken
    from plansys.pddl.writer import write_domain, write_problem
    from plansys.planner import kairos_engine
    from plansys.planner.strategies import kairos as kairos_strategy

    monkeypatch.setattr(kairos_strategy, "ORDER_PARTNER_MAX_SIZE", 0)
    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(ORDERED_SUB_GOALS, domain=d)
    live: list = []
    start = kairos_engine.KairosSearch.__init__

    def counted(self, kproblem, *args, **kwargs):
        start(self, kproblem, *args, **kwargs)
        live.append(self)
        assert sum(s._search is not None for s in live) == 1  # never two searches held at once

    monkeypatch.setattr(kairos_engine.KairosSearch, "__init__", counted)
    res = planner.solve(d, p, pddl_texts=(write_domain(d), write_problem(p, d)))
    assert res.makespan == pytest.approx(20.0)
    assert res.attempts[0].stats["canonical_order"] == "compared after"
    assert len(live) == 2


def test_the_canonical_texts_first_plan_is_waited_for_however_late_it_comes(planner, tmp_path, monkeypatch):
    # the same case with the canonical search's first plan handed over 0.5 s late (a slower
    # search): the files' plan (makespan 30) is in long before; the answer still waits for the
    # canonical one (makespan 20) within the time limit, not for a share of the files' time
    import time

    from plansys.pddl.writer import write_domain, write_problem
    from plansys.planner import kairos_engine

    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(ORDERED_SUB_GOALS, domain=d)
    texts = (write_domain(d), write_problem(p, d))
    canonical = kairos_engine.kairos_problem(d, p, None)
    first = kairos_engine.KairosSearch.first
    start = kairos_engine.KairosSearch.__init__

    def late_start(self, kproblem, *args, **kwargs):
        self.ready_at = time.monotonic() + (0.5 if kproblem is canonical else 0.0)
        start(self, kproblem, *args, **kwargs)

    def late_first(self, timeout):
        wait = self.ready_at - time.monotonic()
        if wait > timeout:  # not handed over within this wait
            time.sleep(max(0.0, timeout))
            return None
        time.sleep(max(0.0, wait))
        return first(self, timeout - max(0.0, wait))

    monkeypatch.setattr(kairos_engine.KairosSearch, "__init__", late_start)

    monkeypatch.setattr(kairos_engine.KairosSearch, "first", late_first)
    res = planner.solve(d, p, pddl_texts=texts, timeout=10.0)
    assert res.makespan == pytest.approx(20.0) and res.attempts[0].stats["canonical_order"] == "compared"


def test_the_executor_tests_bathroom_case_plans_the_same_from_a_knowledge_base(planner):
    # PlanSys2's executor test: domain_simple_2, leia to the bathroom; POPF's plan there is the
    # 6 actions of tests/corpus.SIMPLE2_PLAN, makespan 30.005
    from tests.corpus import SIMPLE2, simple2

    d = read_domain(corpus_file(SIMPLE2))
    _, pe = simple2()
    p = pe.to_problem()
    from_file = planner.solve(
        d, read_problem(Path(__file__).parent / "data/executor/simple2_bathroom.pddl", d)
    )
    assert _steps(from_file)[0].endswith("(askcharge leia entrance chargingroom)  [5.000]")
    assert from_file.makespan <= 30.005 + 1e-9
    for seed in range(3):
        assert _steps(planner.solve(d, _filled(d, p, seed).to_problem())) == _steps(from_file)


def test_a_canonical_search_that_kairos_schedule_stops_gets_its_lama_partner(planner, monkeypatch):
    # the charging case with the canonical text's default-schedule search never handing out a
    # plan (as Kairos's schedule does when it stops LAMA early): the LAMA partner joins it
    # after PARTNER_AFTER_S and its plan (makespan 20 against the files' 30) is taken long
    # before the time limit
    import time

    from plansys.pddl.writer import write_domain, write_problem
    from plansys.planner import kairos_engine
    from plansys.planner.strategies import kairos as kairos_strategy

    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(ORDERED_SUB_GOALS, domain=d)
    canonical = kairos_engine.kairos_problem(d, p, None)
    start, first, running = (
        kairos_engine.KairosSearch.__init__,
        kairos_engine.KairosSearch.first,
        kairos_engine.KairosSearch.running,
    )

    def marked_start(self, kproblem, *args, **kwargs):
        self.stuck = kproblem is canonical and kwargs.get("search") is None
        start(self, kproblem, *args, **kwargs)

    def stuck_first(self, timeout):
        if self.stuck:
            time.sleep(max(0.0, timeout))
            return None
        return first(self, timeout)

    monkeypatch.setattr(kairos_engine.KairosSearch, "__init__", marked_start)
    monkeypatch.setattr(kairos_engine.KairosSearch, "first", stuck_first)
    monkeypatch.setattr(kairos_engine.KairosSearch, "running", lambda s: s.stuck or running(s))
    t = time.monotonic()
    res = planner.solve(d, p, pddl_texts=(write_domain(d), write_problem(p, d)), timeout=10.0)
    took = time.monotonic() - t
    stats = res.attempts[0].stats
    assert res.makespan == pytest.approx(20.0) and stats["canonical_order"] == "compared"
    assert stats["canonical_partner"] == "found"
    assert kairos_strategy.PARTNER_AFTER_S <= took < 5.0


def test_the_lama_partners_plan_is_looked_at_when_the_main_search_answers_first(planner, monkeypatch):
    # the knowledge base's charging case with its search slow and handing over a longer plan
    # (makespan 30) at the moment its LAMA partner has the makespan-20 one: which of the two
    # is polled first is chance, so both are looked at and the better one taken
    import time

    from plansys.pddl.writer import write_domain, write_problem
    from plansys.planner import kairos_engine
    from plansys.planner.strategies import kairos as kairos_strategy

    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(ORDERED_SUB_GOALS, domain=d)
    files_kp = kairos_engine.kairos_problem(d, p, (write_domain(d), write_problem(p, d)))
    canonical = kairos_engine.kairos_problem(d, p, None)
    longer = kairos_engine.KairosSearch(files_kp, timeout=5.0).first(5.0)
    assert longer is not None and longer.makespan() == pytest.approx(30.0)
    start, first, running, has_plan = (
        kairos_engine.KairosSearch.__init__,
        kairos_engine.KairosSearch.first,
        kairos_engine.KairosSearch.running,
        kairos_engine.KairosSearch.has_plan,
    )

    def marked_start(self, kproblem, *args, **kwargs):
        self.main = kwargs.get("search") is None
        self.staged = kproblem is canonical
        self.ready_at = time.monotonic() + (1.0 if self.main else 0.3)
        start(self, kproblem, *args, **kwargs)

    def staged_first(self, timeout):
        if not self.staged:
            return first(self, timeout)
        wait = self.ready_at - time.monotonic()
        if wait > timeout:
            time.sleep(max(0.0, timeout))
            return None
        time.sleep(max(0.0, wait))
        return longer if self.main else first(self, 5.0)

    monkeypatch.setattr(kairos_engine.KairosSearch, "__init__", marked_start)
    monkeypatch.setattr(kairos_engine.KairosSearch, "first", staged_first)
    monkeypatch.setattr(
        kairos_engine.KairosSearch,
        "running",
        lambda s: (s.staged and time.monotonic() < s.ready_at) or running(s),
    )
    monkeypatch.setattr(
        kairos_engine.KairosSearch,
        "has_plan",
        lambda s: time.monotonic() >= s.ready_at if s.staged else has_plan(s),
    )
    # one poll of the main search spans the partner's plan and the main's
    monkeypatch.setattr(kairos_strategy, "PARTNER_POLL_S", 0.5)
    res = planner.solve(d, p, timeout=2.5)
    assert res.makespan == pytest.approx(20.0) and res.attempts[0].stats["partner"] == "lama"


def _staged_partner_race(planner, monkeypatch, main_share: float, partner_after: float = 0.6):
    """The knowledge base's charging case with its search handing over a longer plan (makespan
    30) at 0.7 s, after its LAMA partner joined (0.5 s), and the partner's own plan (makespan
    20) handed over 0.6 s after that, the partner having had 0.08 s of CPU for each second it
    ran (below the LAMA share of the 2.5 s limit until the end); ``main_share``: the search's
    CPU share when the partner joined; ``partner_after``: how long after the search's plan the
    partner's comes. The result and how long ``solve`` took."""
    import time

    from plansys.planner import kairos_engine

    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(ORDERED_SUB_GOALS, domain=d)
    canonical = kairos_engine.kairos_problem(d, p, None)
    holder = kairos_engine.KairosSearch(kairos_engine.kairos_problem(d, p, _sorted_texts(d, p)), 5.0)
    longer = holder.first(5.0)  # (its search is held while the plan is used)
    assert longer is not None and longer.makespan() == pytest.approx(30.0)
    start, first, running = (
        kairos_engine.KairosSearch.__init__,
        kairos_engine.KairosSearch.first,
        kairos_engine.KairosSearch.running,
    )

    handed: dict = {}  # when the search handed its plan over

    def marked_start(self, kproblem, *args, **kwargs):
        self.main = kwargs.get("search") is None
        self.staged = kproblem is canonical
        start(self, kproblem, *args, **kwargs)
        self.ready_at = time.monotonic() + 0.7

    def ready(self) -> float:
        return self.ready_at if self.main else handed.get("at", float("inf")) + partner_after

    def staged_first(self, timeout):
        if not self.staged:
            return first(self, timeout)
        wait = ready(self) - time.monotonic()
        if wait > timeout:
            time.sleep(max(0.0, timeout if self.main else min(timeout, 0.05)))
            return None
        time.sleep(max(0.0, wait))
        if self.main:
            handed.setdefault("at", time.monotonic())
            return longer
        return first(self, 5.0)

    monkeypatch.setattr(kairos_engine.KairosSearch, "__init__", marked_start)
    monkeypatch.setattr(kairos_engine.KairosSearch, "first", staged_first)
    monkeypatch.setattr(
        kairos_engine.KairosSearch,
        "running",
        # (the search runs until it has handed its plan over; its partner until its plan is due)
        lambda s: (
            (s.staged and ("at" not in handed if s.main else time.monotonic() < ready(s))) or running(s)
        ),
    )
    monkeypatch.setattr(kairos_engine.KairosSearch, "cpu_share", lambda s: main_share if s.main else 1.0)
    monkeypatch.setattr(kairos_engine.KairosSearch, "cpu_s", lambda s: 0.08 * (time.monotonic() - s.started))
    t = time.monotonic()
    res = planner.solve(d, p, timeout=2.5)
    took = time.monotonic() - t
    holder.release()
    return res, took


def _sorted_texts(d, p):
    """The charging problem with its facts sorted by name (Kairos's plan from it: makespan 30)."""
    from plansys.pddl.writer import write_domain, write_problem

    return write_domain(d), write_problem(p, d)


def test_a_slowed_search_waits_for_its_lama_partner_by_cpu_time(planner, monkeypatch):
    # the search ran on half a core when its partner joined (beside another search, or on a
    # loaded machine): its LAMA phase got less CPU than Kairos alone gives it, so the partner's
    # LAMA plan is waited for (until it has had the LAMA share of the limit in CPU seconds)
    res, took = _staged_partner_race(planner, monkeypatch, main_share=0.5)
    stats = res.attempts[0].stats
    assert res.makespan == pytest.approx(20.0, abs=0.01)
    assert stats["partner"] == "lama" and stats["cpu_share_at_partner"] == 0.5
    assert stats["partner_waited_s"] > 0.3 and took < 2.5


def test_a_search_on_a_core_of_its_own_does_not_wait_for_its_partner(planner, monkeypatch):
    # the same race with the search on a full core: its LAMA phase had its CPU, so its plan
    # (the longer one) is the answer as soon as it comes, as Kairos alone's
    res, took = _staged_partner_race(planner, monkeypatch, main_share=1.0)
    assert res.makespan == pytest.approx(30.0) and "partner_waited_s" not in res.attempts[0].stats
    assert took < 1.3


def test_the_canonical_texts_plan_reaches_on_plan_while_the_files_search_still_runs(planner, monkeypatch):
    # the charging case read from a sorted file (Kairos's plan from it: makespan 30) with the
    # files' search handing its plan over 0.4 s late: the canonical text's makespan-20 plan is
    # validated and handed to on_plan long before that; solve returns once both are known
    import time

    from plansys.planner import kairos_engine

    d = read_domain(corpus_file("plansys2_executor__test__pddl__domain_charging.pddl"))
    p = parse_problem(ORDERED_SUB_GOALS, domain=d)
    texts = _sorted_texts(d, p)
    files_kp = kairos_engine.kairos_problem(d, p, texts)
    first, has_plan, running, start = (
        kairos_engine.KairosSearch.first,
        kairos_engine.KairosSearch.has_plan,
        kairos_engine.KairosSearch.running,
        kairos_engine.KairosSearch.__init__,
    )

    def late_start(self, kproblem, *args, **kwargs):
        self.ready_at = time.monotonic() + (0.4 if kproblem is files_kp else 0.0)
        start(self, kproblem, *args, **kwargs)

    def late_first(self, timeout):
        wait = self.ready_at - time.monotonic()
        if wait > timeout:
            time.sleep(max(0.0, timeout))
            return None
        time.sleep(max(0.0, wait))
        return first(self, timeout - max(0.0, wait))

    monkeypatch.setattr(kairos_engine.KairosSearch, "__init__", late_start)
    monkeypatch.setattr(kairos_engine.KairosSearch, "first", late_first)
    monkeypatch.setattr(
        kairos_engine.KairosSearch, "has_plan", lambda s: time.monotonic() >= s.ready_at and has_plan(s)
    )
    monkeypatch.setattr(
        kairos_engine.KairosSearch, "running", lambda s: time.monotonic() < s.ready_at or running(s)
    )
    seen: list = []
    t = time.monotonic()
    res = planner.solve(
        d,
        p,
        pddl_texts=texts,
        timeout=10.0,
        on_plan=lambda r: seen.append((time.monotonic() - t, r.makespan)),
    )
    took = time.monotonic() - t
    assert (
        res.makespan == pytest.approx(20.0, abs=0.01)
        and res.attempts[0].stats["canonical_order"] == "compared"
    )
    assert seen[0][1] == pytest.approx(20.0, abs=0.01) and seen[0][0] < 0.3
    assert len(seen) == 1 and took >= 0.4


def test_waiting_for_the_lama_partner_never_loses_the_plan_in_hand(planner, monkeypatch):
    # the slowed search's partner never finds its plan: the wait ends once it has lasted as
    # long as the search took to its own plan (0.7 s), and that plan (validated before the
    # wait) is the answer
    res, took = _staged_partner_race(planner, monkeypatch, main_share=0.5, partner_after=60.0)
    assert res.solved and res.makespan == pytest.approx(30.0)
    assert 0.5 < res.attempts[0].stats["partner_waited_s"] < 1.0 and took < 2.0
