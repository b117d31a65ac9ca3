"""The py_trees front-end: the study's trees, tick rates, and the printed tree."""

from __future__ import annotations

import math

import pytest

py_trees = pytest.importorskip("py_trees")

from plansys.apps.socialnav import bt_missions as missions  # noqa: E402
from plansys.apps.socialnav.world_setup import build_world  # noqa: E402
from plansys.bt import runner  # noqa: E402
from tests.blackboard import _clean_blackboard  # noqa: E402,F401  (autouse: an empty blackboard per test)


def _run(rate):
    world = build_world("dwb", seed=1, person_yaw=math.pi)
    root = missions.approach_and_return(world)
    world.start()
    run = missions.run_in_world(root, world, rate=rate, timeout_s=200)
    return world, root, run


def test_the_approach_tree_is_a_sequence_of_approach_then_return():
    world = build_world("dwb", seed=1, person_yaw=math.pi)
    text = runner.render(missions.approach_and_return(world))
    lines = [line.strip() for line in text.strip().splitlines()]
    assert lines[0].endswith("Approach and return")
    assert lines[1].endswith("Approach person1") and lines[2].endswith("Return home")


def test_the_dialog_tree_listens_in_parallel_with_the_approach():
    world = build_world("dwb", seed=1, person_yaw=math.pi)
    root = missions.dialog(world, "person1", adaptive=True)
    interact = root.children[0]
    assert isinstance(interact, py_trees.composites.Parallel)
    assert [c.name for c in interact.children] == ["Approach person1", "Serve requests of person1"]


def test_one_hertz_ticking_succeeds_and_ticks_once_per_second():
    world, root, run = _run(1.0)
    assert run.status == "success" and root.status == py_trees.common.Status.SUCCESS
    gaps = {round(b - a, 6) for a, b in zip(run.tick_log, run.tick_log[1:])}
    assert gaps == {1.0}
    assert run.ticks == pytest.approx(run.sim_time_s + 1, abs=1.5)


def test_event_driven_ticking_starts_the_next_action_at_once():
    world, _root, run = _run("event")
    assert run.status == "success"
    approach_end = next(a["t"] for a in world.arrivals if a["kind"] == "approach")
    return_start = next(h.start_time for h in world.navigation.history if h.kind == "pose")
    assert return_start - approach_end <= world.sim.dt + 1e-9
    # at 1 Hz the same switch waits for the next tick
    world1, _r, _run1 = _run(1.0)
    ae1 = next(a["t"] for a in world1.arrivals if a["kind"] == "approach")
    rs1 = next(h.start_time for h in world1.navigation.history if h.kind == "pose")
    assert rs1 - ae1 > return_start - approach_end


def test_a_failing_leaf_fails_the_tree_and_the_printed_tree_shows_it():
    world = build_world("dwb", seed=1, person_yaw=math.pi)
    world.waypoints["home"] = (50.0, 50.0, 0.0)  # off the map: no path
    root = missions.approach_and_return(world)
    world.start()
    run = missions.run_in_world(root, world, rate=10.0, timeout_s=200)
    assert run.status == "failure"
    shown = runner.render(root, show_status=True)
    assert "Return home" in shown and "✕" in shown


def test_rate_option_parsing():
    assert runner.parse_rate("1hz") == 1.0
    assert runner.parse_rate("20") == 20.0
    assert runner.parse_rate("event") == runner.EVENT


def test_a_request_heard_during_the_approach_is_served_by_the_parallel_branch():
    script = [{"kind": "move_away", "at": 3.0}]  # while the robot is still driving to the person
    world = build_world("dwb", seed=1, person_yaw=math.pi, dialog_script=script)
    root = missions.dialog(world, "person1", adaptive=True)
    world.start()
    run = missions.run_in_world(root, world, rate=1.0, timeout_s=200)
    assert run.status == "success"
    assert world.requests[0][0] == pytest.approx(3.0, abs=0.11)
    assert world.navigation.intimate_radius("person") == pytest.approx(0.65)
    approach = [a for a in world.arrivals if a["kind"] == "approach"]
    assert len(approach) == 1 and approach[0]["status"] == "succeeded"  # not pre-empted
    rx, ry, _ = approach[0]["robot"]
    assert math.hypot(2.5 - rx, -3.0 - ry) > 0.65  # stopped outside the grown intimate zone
