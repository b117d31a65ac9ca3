"""Reaction time: mission start -> first non-zero command at the base, with its breakdown."""

from __future__ import annotations

import json

import pytest

from plansys.apps.socialnav import reaction
from plansys.cli.main import main
from tests.blackboard import _clean_blackboard  # noqa: F401  (autouse: an empty blackboard per test)


@pytest.mark.parametrize("mission", ["pddl", "bt"])
def test_warm_samples_add_up_to_the_reaction_time(mission):
    samples = reaction.measure_warm(mission, repeats=5, warmup=1)
    assert len(samples) == 5
    for s in samples:
        parts = s["breakdown"]
        assert all(v >= 0 for v in parts.values())
        assert sum(parts.values()) == pytest.approx(s["first_command_s"], rel=1e-6, abs=1e-9)
        assert 0 < s["goal_active_s"] <= s["first_command_s"] < 1.0
    if mission == "pddl":
        assert all(s["breakdown"]["planning"] > 0 and s["breakdown"]["graph"] > 0 for s in samples)
    else:
        assert all(s["breakdown"]["planning"] == 0 and s["breakdown"]["graph"] == 0 for s in samples)


def test_every_repetition_starts_from_home_and_moves_the_robot():
    r = reaction.BtReaction()
    for _ in range(3):
        r.once()
        robot = r.world.sim.robot
        assert robot.first_cmd_wall is not None
        assert abs(robot.x - (-1.0)) < 0.05 and abs(robot.y - (-3.0)) < 0.05  # reset, then one control period


def test_bench_reaction_json_lists_each_mission_and_definition(capsys):
    assert main(["bench", "reaction", "--mission", "both", "--repeats", "3", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["mission"], r["definition"]) for r in rows] == [
        ("pddl", "first_command"),
        ("pddl", "goal_active"),
        ("bt", "first_command"),
        ("bt", "goal_active"),
    ]
    for r in rows:
        assert {"mission", "definition", "n", "median_s", "p95_s", "breakdown"} <= set(r)
        assert r["n"] == 3 and 0 < r["median_s"] <= r["p95_s"]
    assert set(rows[0]["breakdown"]) == {"planning", "graph", "dispatch", "skill_start", "first_command"}


def test_cold_measurement_runs_in_a_fresh_process():
    samples = reaction.measure_cold("bt", repeats=1)
    (s,) = samples
    assert s["setup_s"] > 0 and s["process_to_first_command_s"] > s["first_command_s"] > 0
    rows = reaction.summarize_samples("bt", samples, "cold")
    assert rows[0]["mode"] == "cold" and rows[0]["process_to_first_command_median_s"] > 0
