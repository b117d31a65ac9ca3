"""Scenario 2: the person's requests reach the decision layer and change the robot's distance.

PDDL: a request becomes a KB fact and a goal, and the *planner* inserts move_away /
get_close (asserted in the execution log). BT: the dialog branch runs in parallel with the
approach. The robot that ignores requests intrudes more into the person's current zones.
"""

from __future__ import annotations

import math

import pytest

from plansys.apps.socialnav.scenarios import dialog_trial
from plansys.apps.socialnav.settings import StudySettings
from tests.blackboard import _clean_blackboard  # noqa: F401  (autouse: an empty blackboard per test)

SEED = 3
# the 0.1 m tolerance: with Nav2's 0.2 m a 0.1 m "get close" step is already "arrived" (see dialog_trial)
SETTINGS = StudySettings(goal_tolerance=0.1, deliberation="zero-cost")


_cache: dict = {}


def trial(mission: str, adaptive: bool) -> dict:
    """One trial per configuration, shared by the tests of this file (they only read it)."""
    key = (mission, adaptive)
    if key not in _cache:
        _cache[key] = dialog_trial(mission, adaptive, seed=SEED, settings=SETTINGS, details=True)
    return _cache[key]


def _distance_after(world, kind: str, n: int) -> float:
    a = [x for x in world.arrivals if x["kind"] == kind and x["status"] == "succeeded"][n - 1]
    return math.hypot(a["robot"][0] - a["person"][0], a["robot"][1] - a["person"][1])


def test_a_move_away_request_makes_the_planner_insert_move_away():
    row = trial("pddl", True)
    out, log = row["_out"], row["_out"]["log"]
    assert row["success"]
    # the first plan only approaches; move_away/get_close come from replanning on KB facts
    assert out["executed"][0] == "approach tiago home person1"
    assert len(log.ids("move_away tiago person1")) == 2
    assert len(log.ids("get_close tiago person1")) == 3
    assert log.before("approach", "move_away") and log.before("move_away", "get_close")
    assert out["bridge"].written[0] == ("move_away", "person1", "req1")


def test_move_away_grows_the_intimate_radius_and_the_robot_ends_farther():
    world = trial("pddl", True)["_world"]
    assert [round(d, 3) for _, _, d in world.radius_log] == [0.2, 0.2, -0.1, -0.1, -0.1]
    approach = _distance_after(world, "approach", 1)
    after_two = _distance_after(world, "move_away", 2)
    assert after_two > approach + 0.15
    assert after_two > 0.85  # outside the grown intimate radius (0.45 + 2 x 0.2)


def test_get_close_shrinks_the_radius_and_the_robot_ends_closer():
    row = trial("pddl", True)
    world = row["_world"]
    assert row["final_radius"] == pytest.approx(0.55)
    assert _distance_after(world, "get_close", 3) < _distance_after(world, "move_away", 2) - 0.1


@pytest.mark.parametrize("mission", ["pddl", "bt"])
def test_the_robot_that_ignores_requests_intrudes_more(mission):
    adaptive, ignoring = trial(mission, True), trial(mission, False)
    assert adaptive["requests"] == ignoring["requests"] == 5
    assert ignoring["final_radius"] == pytest.approx(0.45)  # its navigation never changed
    assert ignoring["psi_intimate"] > adaptive["psi_intimate"]
    after_two = {p["interaction"]: p for p in ignoring["per_interaction"]}["move_away 2"]
    assert after_two["psi_intimate"] > 50.0  # the person now wants 0.85 m; it stays at ~0.75 m


def test_bt_dialog_branch_answers_the_requests_in_order():
    row = trial("bt", True)
    world = row["_world"]
    assert row["success"]
    kinds = [a["kind"] for a in world.arrivals if a["status"] == "succeeded"]
    assert kinds == ["approach", "move_away", "move_away", "get_close", "get_close", "get_close"]
    assert _distance_after(world, "move_away", 2) > _distance_after(world, "approach", 1) + 0.15
