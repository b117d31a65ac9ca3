"""The study's settings are the defaults of the reproduction, and every one is named in the output."""

from __future__ import annotations

import argparse

import pytest

from plansys.apps.socialnav import settings as st
from plansys.errors import ConfigError


def test_defaults_are_the_studys():
    s = st.StudySettings()
    assert (s.dwb_grid, s.goal_tolerance, s.bt_rate, s.pddl_rate) == ("40x80", 0.2, 1.0, 1.0)
    assert (s.deliberation, s.interaction_end, s.dwb_oscillation, s.stop_on_collision) == (
        "charged",
        "neutral",
        "nav2",
        True,
    )
    assert s.controller_params("dwb") == {
        "xy_goal_tolerance": 0.2,
        "vx_samples": 40,
        "vtheta_samples": 80,
        "oscillation": "nav2",
    }
    assert s.controller_params("teb") == {"xy_goal_tolerance": 0.2}


def test_every_setting_is_named_in_the_description():
    text = st.describe(st.StudySettings(dwb_grid="12x24", pddl_rate="event", stop_on_collision=False))
    for part in (
        "DWB 12x24 samples (fast grid, not the study's)",
        "oscillation nav2 (Nav2's)",
        "goal tolerance 0.2 m",
        "BT ticked at 1 Hz",
        "PDDL performers at event-driven",
        "deliberation charged",
        "after the interaction: neutral",
        "0.2 m (PedSim's agentRadius)",
        "collision counted, trial goes on",
    ):
        assert part in text, part


def test_cli_options_build_the_settings():
    p = argparse.ArgumentParser()
    st.add_arguments(p)
    args = p.parse_args(["--pddl-rate", "10", "--collisions", "count", "--goal-tolerance", "0.1"])
    s = st.from_args(args)
    assert s.pddl_rate == 10.0 and s.stop_on_collision is False and s.goal_tolerance == 0.1
    assert st.from_args(p.parse_args([])) == st.StudySettings()


@pytest.mark.parametrize(
    "bad",
    [
        {"dwb_grid": "8x8"},
        {"goal_tolerance": 0.0},
        {"deliberation": "free"},
        {"interaction_end": "forever"},
        {"person_radius": -1.0},
        {"dwb_oscillation": "ros1"},
    ],
)
def test_bad_settings_are_user_errors(bad):
    with pytest.raises(ConfigError):
        st.StudySettings(**bad)
