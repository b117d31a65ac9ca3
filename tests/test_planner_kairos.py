"""The kairos engine: plansys's model to Kairos and back, statuses mapped, limits enforced."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from plansys.pddl import parse_domain, parse_problem
from plansys.planner import Planner

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from factory_problems import factory  # noqa: E402


@pytest.fixture(scope="module")
def planner():
    with Planner(planner="kairos", timeout=10.0) as p:
        yield p


def test_user_spelling_is_mapped_back_to_plansys_names(planner):
    d = parse_domain(
        "(define (domain Lights) (:requirements :strips :typing) (:types Room)"
        " (:predicates (Lit ?r - Room)) (:action Switch :parameters (?r - Room) :precondition ()"
        " :effect (Lit ?r)))"
    )
    p = parse_problem(
        "(define (problem P) (:domain Lights) (:objects Kitchen - Room) (:init) (:goal (Lit Kitchen)))",
        domain=d,
    )
    res = planner.solve(d, p)
    assert res.status == "solved" and res.planner == "kairos" and res.engine == "kairos"
    assert [i.signature() for i in res.plan.items] == ["(switch kitchen)"]


def test_a_timeout_in_grounding_returns_within_half_a_second_of_the_limit(planner):
    d, p = factory(cars=40, robots=3)  # millions of ground assemble actions
    t0 = time.monotonic()
    res = planner.solve(d, p, timeout=1.0)
    elapsed = time.monotonic() - t0
    assert res.status in ("timeout", "memout"), res
    assert elapsed <= 1.5


def test_the_memory_limit_is_kairos_own_and_reported():
    d, p = factory(cars=25, robots=3)
    with Planner(planner="kairos", memory_limit_mb=200) as small:
        res = small.solve(d, p, timeout=20.0)
    assert res.status == "memout", res
    assert "memory limit of 200 MB" in res.message
    assert res.peak_memory_mb is not None and res.peak_memory_mb > 100


def test_no_plan_found_is_not_called_a_proof():
    from plansys.planner.kairos_engine import _outcome

    class Result:  # what Kairos returns when no engine that applies could prove anything
        import kairos

        status = kairos.Status.NO_PLAN_FOUND
        diagnostics: list = []

        class stats:
            peak_memory_bytes = ground_ms = search_ms = total_ms = expanded = actions = 0

    out = _outcome(Result())
    assert out.status == "unsolvable" and out.proved is False and "not a proof" in out.message


def test_parsed_problems_are_cached_by_their_text():
    from plansys.planner.kairos_engine import kairos_problem

    d, p = factory(cars=1, robots=1)
    assert kairos_problem(d, p) is kairos_problem(d, p)
    d2, p2 = factory(cars=2, robots=1)
    assert kairos_problem(d2, p2) is not kairos_problem(d, p)


def test_models_read_from_unchanged_files_hand_kairos_the_files_themselves(tmp_path):
    import dataclasses

    from plansys.pddl import read_domain, read_problem
    from plansys.planner.kairos_engine import source_texts

    data = Path(__file__).parent / "data" / "planner"
    dom, prob = tmp_path / "d.pddl", tmp_path / "p.pddl"
    dom.write_text((data / "simple_domain.pddl").read_text())
    prob.write_text((data / "simple_problem.pddl").read_text())
    d = read_domain(dom)
    p = read_problem(prob, d)
    as_read = (dom.read_text(), prob.read_text())
    assert source_texts(d, p) == as_read
    changed = dataclasses.replace(p, init_facts=frozenset(list(p.init_facts)[1:]))
    assert source_texts(d, changed) is None  # the KB moved on: plansys writes the PDDL itself
    p.init_facts = changed.init_facts
    assert source_texts(d, p) is None  # changed in place: the same
    p = read_problem(prob, d)
    prob.write_text(prob.read_text().replace("kitchen)", "living)"))
    assert source_texts(d, p) == as_read  # the file moved on, the model did not: the text it was read from
    p_parsed = parse_problem(as_read[1], file=str(prob), domain=d)  # not read by the reader's file call
    assert source_texts(d, p_parsed) is None  # and its file no longer says what it says


def test_kairos_steps_become_lower_case_plan_items_in_start_order():
    from types import SimpleNamespace as Step

    from plansys.planner.kairos_engine import plan_from_kairos

    steps = [
        Step(time=5.0, name="Move", args=["R1", "wp2", "WP3"], duration=2.5),
        Step(time=0.0, name="patrol", args=["r1", "wp1"], duration=5.0),
        Step(time=5.0, name="patrol", args=["r2", "9"], duration=1.0),
    ]
    temporal = plan_from_kairos(Step(steps=steps), temporal=True)
    assert [(i.start, i.signature(), i.duration) for i in temporal.items] == [
        (0.0, "(patrol r1 wp1)", 5.0),
        (5.0, "(move r1 wp2 wp3)", 2.5),
        (5.0, "(patrol r2 9)", 1.0),
    ]
    classical = plan_from_kairos(Step(steps=steps), temporal=False)
    assert [(i.start, i.signature(), i.duration) for i in classical.items] == [
        (0.0, "(move r1 wp2 wp3)", 0.0),
        (1.0, "(patrol r1 wp1)", 0.0),
        (2.0, "(patrol r2 9)", 0.0),
    ]


def test_a_kairos_search_knows_the_cpu_time_its_thread_had():
    # the per-thread CPU clock of a one-thread search: positive, never more than the wall time
    # since it started; a search of more threads starts helpers later and is not measured
    from plansys.pddl import read_domain, read_problem
    from plansys.planner import kairos_engine

    ipc = Path(__file__).resolve().parent.parent / "benchmarks" / "problems" / "ipc" / "tms"
    d = read_domain(ipc / "domain.pddl")
    p = read_problem(ipc / "p03.pddl", domain=d)  # (Kairos searches it for seconds)
    kp = kairos_engine.kairos_problem(d, p, None)
    one = kairos_engine.KairosSearch(kp, timeout=2.0)
    try:
        time.sleep(0.3)
        cpu, share, wall = one.cpu_s(), one.cpu_share(), time.monotonic() - one.started
        assert one.running() and cpu is not None and 0.0 < cpu <= wall + 0.01
        assert share is not None and 0.0 < share <= 1.05
    finally:
        one.release()
    two = kairos_engine.KairosSearch(kp, timeout=2.0, threads=2)
    try:
        assert two.cpu_s() is None and two.cpu_share() is None
    finally:
        two.release()
        # (both searches end, their groundings freed, before the next test measures the heap)
        assert kairos_engine.wait_abandoned(time.monotonic() + 10.0)
