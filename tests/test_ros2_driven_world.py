"""The simulator's world under outside commands: limits, the command timeout, activity
requests and the keep-up counters (plain Python, no DDS)."""

from __future__ import annotations

import math

import pytest

from plansys.errors import ConfigError
from plansys.ros2.driven_world import DrivenWorld


def test_the_base_clamps_and_ramps_commands_to_the_study_limits():
    w = DrivenWorld(person_yaw=math.pi)
    w.command(5.0, 9.0)
    w.step()
    assert w.robot.v == pytest.approx(0.3)  # acc 3.0 m/s^2 * 0.1 s reaches the 0.3 m/s cap
    assert w.robot.w == pytest.approx(0.4)  # angular acc 4.0 * 0.1 s, on the way to 1.5
    for _ in range(5):
        w.command(5.0, 9.0)
        w.step()
    assert w.robot.w == pytest.approx(1.5)


def test_the_command_timeout_stops_the_base_and_is_counted():
    w = DrivenWorld(command_timeout=0.3)
    w.command(0.2, 0.0)
    for _ in range(6):
        w.step()
    assert w.robot.cmd_v == 0.0 and w.robot.v == 0.0
    assert w.keep_up.timeouts == 1
    assert w.keep_up.stale_steps == 3 and w.keep_up.driven_steps == 4


def test_non_finite_commands_are_refused():
    w = DrivenWorld()
    assert not w.command(math.nan, 0.0) and not w.command(0.1, math.inf)
    assert w.keep_up.rejected_commands == 2 and w.keep_up.commands == 0
    assert w.robot.cmd_v == 0.0


def test_activity_requests_are_checked_before_they_change_the_person():
    w = DrivenWorld()
    assert w.set_activity("person", "approaching", 0.7) is None
    p = w.people[0]
    assert (p.activity, p.intimate_radius) == ("approaching", 0.7)
    assert "no person 'ghost'" in w.set_activity("ghost", "default", None)
    assert "unknown activity" in w.set_activity("person", "dancing", None)
    assert "intimate radius" in w.set_activity("person", None, 99.0)
    assert "intimate radius" in w.set_activity("person", None, math.nan)
    assert (p.activity, p.intimate_radius) == ("approaching", 0.7)


def test_a_bad_timeout_is_a_config_error():
    with pytest.raises(ConfigError):
        DrivenWorld(command_timeout=0.0)


def test_the_base_reverses_up_to_its_own_limit_whichever_controller_drives_it():
    # TEB (the study's max_vel_x_backwards) and Nav2's BackUp reverse; in-process the base
    # takes it, so the ROS 2 base must too (it refused: BT + TEB then failed its return home)
    for controller in ("dwb", "teb"):
        w = DrivenWorld(controller)
        for _ in range(3):
            assert w.command(-0.15, 0.0)
            w.step()
        assert w.robot.v == pytest.approx(-0.15) and w.keep_up.clipped_commands == 0
    w = DrivenWorld("teb")
    w.command(-0.5, 2.0)  # beyond 0.2 m/s backwards and TEB's 1 rad/s: obeyed up to the limits
    for _ in range(5):
        w.step()
    assert w.robot.v == pytest.approx(-0.2) and w.robot.w == pytest.approx(1.0)
    assert w.keep_up.clipped_commands == 1


def test_a_forward_only_base_clips_reverse_commands_and_counts_them():
    w = DrivenWorld("teb", max_reverse=0.0)
    w.command(-0.1, 0.0)
    w.step()
    assert w.robot.v == 0.0 and w.keep_up.clipped_commands == 1
    with pytest.raises(ConfigError, match="reverse speed"):
        DrivenWorld(max_reverse=-0.1)
    with pytest.raises(ConfigError, match="reverse speed"):
        DrivenWorld(max_reverse=math.nan)


def test_a_bad_reverse_limit_on_the_command_line_exits_2_without_starting_ros():
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-m", "plansys.cli.main", "sim", "approach", "--ros2", "--max-reverse", "-0.1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and "--max-reverse must be a number >= 0 m/s, got -0.1" in r.stderr
    assert "Traceback" not in r.stderr
