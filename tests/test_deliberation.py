"""Deliberation costs time: the decision layer's work advances the world (modelled or measured)."""

from __future__ import annotations

import time

import pytest

from plansys.apps.socialnav.deliberation import CostModel, DeliberationClock, kind_of
from plansys.apps.socialnav.report import SlowPlanner
from plansys.apps.socialnav.scenarios import approach_trial
from plansys.apps.socialnav.settings import StudySettings
from plansys.errors import ConfigError


def test_a_charge_steps_the_world_and_delays_everything_else():
    clock = DeliberationClock("measured")
    steps, events = [], []
    world = clock.call_every(0.1, lambda: clock.world_step(lambda: steps.append(round(clock.now(), 6))))
    clock.set_world_timer(world)
    clock.call_at(0.2, lambda: events.append(("decision", clock.now())))
    clock.call_at(0.25, lambda: events.append(("late", round(clock.now(), 6))))
    clock.run_until(lambda: False, timeout=0.15)  # world step at 0.1
    clock.charge(0.3)  # the decision layer thought for 0.3 s: the world runs to 0.45
    assert steps == [0.1, 0.2, 0.3, 0.4] and events == [] and clock.now() == pytest.approx(0.45)
    clock.run_until(lambda: len(events) == 2, timeout=1.0)
    assert [e[0] for e in events] == ["decision", "late"]
    # both ran late by the charge, the second also by the first one's own wall time, charged
    # too: microseconds, or milliseconds when a loaded machine preempts it (not another 0.3 s)
    assert events[0][1] == pytest.approx(0.45, abs=1e-3) and events[1][1] == pytest.approx(0.45, abs=0.05)


def test_measured_callbacks_are_charged_their_own_wall_time_but_not_the_worlds():
    clock = DeliberationClock("measured")
    world = clock.call_every(0.1, lambda: clock.world_step(lambda: time.sleep(0.02)))
    clock.set_world_timer(world)
    clock.call_at(0.05, lambda: time.sleep(0.02))  # 20 ms of "thinking"
    clock.run_until(lambda: False, timeout=1.0)
    # the decision's 20 ms (plus scheduling noise on a loaded machine), not the world's 10 x 20 ms
    assert 0.02 <= clock.charged_s < 0.1


def test_zero_cost_mode_charges_nothing():
    clock = DeliberationClock("zero-cost")
    clock.call_at(0.05, lambda: time.sleep(0.01))
    clock.run_until(lambda: False, timeout=1.0)
    clock.charge(5.0)
    assert clock.charged_s == 0.0 and clock.now() == pytest.approx(0.05)  # nothing moved time on
    with pytest.raises(ConfigError, match="deliberation mode"):
        DeliberationClock("free")


def _bt_tick():  # a callback the clock files as a behaviour-tree tick
    time.sleep(0.02)


_bt_tick.__module__ = "plansys.bt.runner"


def test_modelled_callbacks_are_charged_the_cost_model_whatever_their_wall_time():
    costs = CostModel(bt_tick_ms=30.0, dispatch_ms=5.0, other_callback_ms=0.0)
    clock = DeliberationClock("modelled", costs=costs)
    world = clock.call_every(0.1, lambda: clock.world_step(lambda: time.sleep(0.01)))
    clock.set_world_timer(world)
    assert kind_of(_bt_tick) == "bt_tick"
    clock.call_at(0.05, _bt_tick)  # sleeps 20 ms, charged 30 ms
    clock.call_at(0.06, lambda: (clock.note("dispatch"), clock.note("dispatch")))  # 2 x 5 ms
    clock.run_until(lambda: False, timeout=1.0)
    assert clock.charged_s == pytest.approx(0.030 + 0.010, abs=1e-12)
    assert clock.counts["bt_tick"] == 1 and clock.counts["dispatch"] == 2


def test_the_cost_model_reads_settings_text_and_refuses_unknown_names():
    c = CostModel.from_value("plan_call_ms=2.5, bt_tick_ms=0.2")
    assert (c.plan_call_ms, c.bt_tick_ms, c.dispatch_ms) == (2.5, 0.2, CostModel().dispatch_ms)
    assert c.plan_s(4) == pytest.approx((2.5 + 4 * c.plan_action_ms) / 1000)
    assert CostModel.from_value(c.to_dict()) == c
    with pytest.raises(ConfigError, match="unknown deliberation cost tick_ms"):
        CostModel.from_value("tick_ms=1")
    with pytest.raises(ConfigError, match=">= 0"):
        CostModel(plan_call_ms=-1.0)


def test_a_modelled_trial_does_not_depend_on_how_long_the_planner_really_takes():
    fast = StudySettings(dwb_grid="12x24", pddl_rate="event")
    quick = approach_trial("pddl", "teb", seed=3, settings=fast, series=False)
    slow = approach_trial("pddl", "teb", seed=3, settings=fast, series=False, planner=SlowPlanner(0.3))
    same = lambda r: {k: v for k, v in r.items() if not k.startswith("reaction_")}  # noqa: E731
    assert quick["success"] and same(quick) == same(slow)
    assert quick["charged_s"] > 0  # the model did charge the planning call, ticks and dispatches


def test_a_planner_that_thinks_1_5_s_raises_tau_by_1_5_s_when_measured_not_when_free():
    # event-driven performers: a 1 Hz poll would round the delay to whole seconds
    fast = StudySettings(dwb_grid="12x24", pddl_rate="event")
    charged, zero = fast.with_(deliberation="measured"), fast.with_(deliberation="zero-cost")
    slow_charged = approach_trial(
        "pddl", "teb", seed=3, settings=charged, series=False, planner=SlowPlanner(1.5)
    )
    slow_zero = approach_trial("pddl", "teb", seed=3, settings=zero, series=False, planner=SlowPlanner(1.5))
    quick_zero = approach_trial("pddl", "teb", seed=3, settings=zero, series=False)
    assert slow_charged["success"] and slow_zero["success"] and quick_zero["success"]
    assert slow_zero["tau"] == quick_zero["tau"]  # free deliberation: the sleep changes nothing
    # measured: the 1.5 s sleep is charged whole, plus the real planning call's and the
    # callbacks' wall time (0.02-0.15 s on a quiet machine, more on a loaded one: at most 1 s)
    assert 1.5 <= slow_charged["charged_s"] < 2.5
    # the dispatch lands on the next 0.1 s control step, and the skill's 2 Hz planner / 5 Hz goal
    # updater then run at another phase of the motion: ±0.5 s around the charged 1.5 s (and
    # never more than all that was charged)
    delay = slow_charged["tau"] - slow_zero["tau"]
    assert 1.0 <= delay <= slow_charged["charged_s"] + 0.5
