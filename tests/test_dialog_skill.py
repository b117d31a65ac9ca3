"""The dialog skill: a scripted person whose requests are events the mission layer subscribes to."""

import math

import pytest

from plansys.errors import ConfigError
from plansys.skills.dialog import REACHED, DialogSkill, ScriptEntry, study_script
from plansys.skills.navigation.simulation import Simulation, default_people
from tests.test_nav_trial import PurePursuit


class Clock:
    time = 0.0


def test_requests_fire_at_sim_times_and_after_previous_requests():
    world = Clock()
    dialog = DialogSkill(
        world,
        person_id="ann",
        script=[ScriptEntry("move_away", at=2.0), ScriptEntry("get_close", after="request", delay=1.5)],
    )
    got = []
    dialog.subscribe(got.append)
    for t in (1.0, 1.9):
        dialog.step(t)
    assert got == []
    dialog.step(2.05)
    assert [(r.kind, r.person_id, r.t, r.index) for r in got] == [("move_away", "ann", 2.0, 0)]
    assert got[0].radius_delta == 0.2
    dialog.step(3.4)
    assert len(got) == 1
    dialog.step(3.5)
    assert [(r.kind, r.t) for r in got] == [("move_away", 2.0), ("get_close", 3.5)]
    assert dialog.finished
    dialog.step(100.0)
    assert len(got) == 2


def test_requests_after_a_reported_event_and_unsubscribe():
    dialog = DialogSkill(Clock(), script=[ScriptEntry("get_close", after="greeted", delay=1.0)])
    got = []
    unsubscribe = dialog.subscribe(got.append)
    dialog.step(5.0)
    assert got == [] and dialog.next_due() is None
    dialog.notify("greeted", 5.0)
    assert dialog.next_due() == 6.0
    unsubscribe()
    dialog.step(6.0)
    assert got == [] and dialog.requests[0].t == 6.0


def test_bad_script_entries_are_user_errors():
    with pytest.raises(ConfigError):
        ScriptEntry("dance", at=1.0)
    with pytest.raises(ConfigError):
        ScriptEntry("move_away")
    with pytest.raises(ConfigError):
        ScriptEntry("move_away", at=1.0, after="request")


def test_study_scenario_with_an_adaptive_robot():
    sim = Simulation(PurePursuit(), people=default_people(math.pi))
    nav = sim.navigation
    dialog = DialogSkill(sim, person_id="person", script=study_script(first_delay=2.0, spacing=6.0))

    def adapt(request):
        nav.adjust_intimate_radius(request.person_id, request.radius_delta)
        nav.navigate_to_person(request.person_id, "approach")

    dialog.subscribe(adapt)
    nav.navigate_to_person("person", "approach")
    sim.run_until(lambda: dialog.finished, 200.0)
    kinds = [r.kind for r in dialog.requests]
    assert kinds == ["move_away"] * 2 + ["get_close"] * 3
    reached = next(t for name, t in dialog.events if name == REACHED)
    # the first request comes 2 s after the robot reached the interaction pose, then one every 6 s
    assert [r.t for r in dialog.requests] == pytest.approx([reached + 2.0 + 6.0 * i for i in range(5)])
    assert nav.intimate_radius("person") == pytest.approx(0.45 + 0.4 - 0.3)


def test_a_robot_that_ignores_requests_hears_them_at_the_same_times():
    sim = Simulation(PurePursuit(), people=default_people(math.pi))
    dialog = DialogSkill(sim, script=study_script(first_delay=2.0, spacing=6.0))
    sim.navigation.navigate_to_person("person", "approach")
    sim.run_until(lambda: dialog.finished, 200.0)
    reached = next(t for name, t in dialog.events if name == REACHED)
    assert [r.kind for r in dialog.requests] == ["move_away"] * 2 + ["get_close"] * 3
    assert [r.t for r in dialog.requests] == pytest.approx([reached + 2.0 + 6.0 * i for i in range(5)])
