"""Nav2's recovery behaviours (``NavigationSkill(recoveries=True)``): retry, spin, wait, back up."""

from __future__ import annotations

import math

from plansys.skills.navigation.controllers import make_controller
from plansys.skills.navigation.people import Person
from plansys.skills.navigation.simulation import Simulation
from plansys.skills.navigation.skill import BACKUP_DISTANCE, RECOVERY_RETRIES, SPIN_ANGLE, NavigationSkill


def _stuck_scene(recoveries: bool) -> Simulation:
    """A forward-only TEB 0.23 m in front of its goal, facing away: its band converges to a
    reverse it may not drive, and it stands still (the BT dialog failure of issue 12)."""
    person = Person("person", 2.5, -3.0, 3.6764)
    person.intimate_radius = 0.85
    sim = Simulation(make_controller("teb"), people=[person], robot_pose=(1.7414, -3.3860, 0.3671), seed=1)
    NavigationSkill(sim, recoveries=recoveries)
    return sim


def test_a_stuck_navigation_fails_without_recoveries_and_succeeds_after_nav2s_retry():
    for recoveries, status in ((False, "failed"), (True, "succeeded")):
        sim = _stuck_scene(recoveries)
        h = sim.navigation.navigate_to_person("person")
        sim.run_until(lambda: h.done, 60.0)  # noqa: B023 (called at once)
        assert h.status == status, h.message
    assert sim.navigation.recovery_log[0][1] == "retry"  # the restarted controller found a way


class Frozen:
    """A controller that never moves the robot."""

    name = "frozen"

    def compute_velocity(self, **_kw):
        return 0.0, 0.0


def test_recovery_rounds_spin_wait_and_back_up_then_the_navigation_fails():
    sim = Simulation(Frozen(), people=[], robot_pose=(-1.0, -3.0, 0.0), seed=0)
    NavigationSkill(sim, recoveries=True)
    poses = []
    sim.add_step_hook(lambda t: poses.append(sim.world.robot.pose))
    h = sim.navigation.navigate_to_pose(1.0, -3.0, 0.0)
    sim.run_until(lambda: h.done, 400.0)
    assert h.status == "failed" and f"(after {RECOVERY_RETRIES} recoveries)" in h.message
    kinds = [k for _t, k in sim.navigation.recovery_log]
    assert kinds == ["retry", "recovery"] * RECOVERY_RETRIES
    turned = sum(abs(math.remainder(b[2] - a[2], 2 * math.pi)) for a, b in zip(poses, poses[1:]))
    assert turned >= RECOVERY_RETRIES * SPIN_ANGLE - 1e-6
    driven = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(poses, poses[1:]))
    assert driven >= RECOVERY_RETRIES * BACKUP_DISTANCE - 1e-6  # backed up each round (only that)
    assert driven < RECOVERY_RETRIES * BACKUP_DISTANCE + 0.05
    assert sim.world.robot.limits.min_vel_x == 0.0  # the base's forward-only limit is back
