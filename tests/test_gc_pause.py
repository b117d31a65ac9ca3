"""Pausing the cyclic garbage collector (plansys.semantics.gc_pause) around allocation-heavy work
such as validating a long plan: off inside, back as it was after, whatever happens."""

from __future__ import annotations

import gc
import threading

import pytest

from plansys.semantics.gc_pause import paused_gc


@pytest.fixture(autouse=True)
def _collector_on_again():
    yield
    gc.enable()


def test_the_collector_is_off_inside_and_on_again_after():
    gc.enable()
    with paused_gc():
        assert not gc.isenabled()
    assert gc.isenabled()


def test_a_caller_who_turned_the_collector_off_keeps_it_off():
    gc.disable()
    with paused_gc():
        assert not gc.isenabled()
    assert not gc.isenabled()


def test_an_exception_inside_still_turns_it_back_on():
    gc.enable()
    with pytest.raises(ValueError), paused_gc():
        raise ValueError("boom")
    assert gc.isenabled()


def test_overlapping_pauses_of_two_threads_resume_it_only_when_the_last_ends():
    gc.enable()
    inside, release = threading.Event(), threading.Event()

    def other() -> None:
        with paused_gc():
            inside.set()
            release.wait(5)

    th = threading.Thread(target=other)
    th.start()
    assert inside.wait(5)
    with paused_gc():
        pass
    assert not gc.isenabled()  # the other thread's pause is still going on
    release.set()
    th.join(5)
    assert gc.isenabled()


def test_validating_a_plan_leaves_the_collector_as_it_found_it():
    from plansys.pddl import parse_domain, parse_problem
    from plansys.planner.plan import Plan, PlanItem
    from plansys.semantics.validate import validate_plan

    d = parse_domain(
        "(define (domain lamp) (:predicates (on)) (:action switch :parameters () :precondition (and) :effect (on)))"
    )
    p = parse_problem("(define (problem p) (:domain lamp) (:init) (:goal (on)))", domain=d)
    plan = Plan(items=[PlanItem(start=0.0, name="switch", args=[])])
    for on in (True, False):
        (gc.enable if on else gc.disable)()
        assert validate_plan(d, p, plan).ok
        assert gc.isenabled() is on
