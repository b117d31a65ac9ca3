"""The navigation skill end to end: NavHandle API, rates, checkers, full trials, determinism."""

import math

import numpy as np
import pytest

from plansys.skills.navigation.robot import Limits
from plansys.skills.navigation.simulation import Simulation, default_people
from plansys.skills.navigation.trial import draw_person_yaw, run_trial
from plansys.skills.navigation.world import HOME_POSE


class PurePursuit:
    """Test-only controller: chase a point 0.4 m ahead on the path, then turn to the goal yaw."""

    name = "pure_pursuit"
    limits = Limits(max_vel_x=0.3, max_vel_theta=1.5, acc_lim_x=3.0, acc_lim_theta=4.0)

    def __init__(self):
        self.calls = 0

    def reset(self):
        pass

    def compute_velocity(self, pose, velocity, path, goal, costmap, dt):
        self.calls += 1
        x, y, yaw = pose
        if math.hypot(goal[0] - x, goal[1] - y) < 0.15:
            err = math.atan2(math.sin(goal[2] - yaw), math.cos(goal[2] - yaw))
            return 0.0, max(-1.0, min(1.0, 2.0 * err))
        d = np.hypot(path[:, 0] - x, path[:, 1] - y)
        i = int(np.argmin(d))
        ahead = np.nonzero(d[i:] > 0.4)[0]
        tx, ty = path[i + ahead[0]] if len(ahead) else path[-1]
        err = math.atan2(ty - y, tx - x) - yaw
        err = math.atan2(math.sin(err), math.cos(err))
        if abs(err) > 0.6:
            return 0.0, math.copysign(1.0, err)
        return 0.3, 2.0 * err


class Frozen(PurePursuit):
    """Never moves: the progress checker must give up."""

    def compute_velocity(self, *args, **kwargs):
        return 0.0, 0.0


def sim_with(controller=None, yaw=math.pi, **kw):
    return Simulation(controller or PurePursuit(), people=default_people(yaw), **kw)


def test_navigate_to_pose_succeeds_with_progress_and_callback():
    sim = sim_with()
    seen = []
    h = sim.navigation.navigate_to_pose(0.5, -4.0, -math.pi / 2)
    h.on_done(seen.append)
    progress = []
    sim.run_until(lambda: progress.append(h.progress) or h.done, 60.0)
    assert h.status == "succeeded" and seen == [h] and h.progress == 1.0
    assert max(progress[:-1]) > 0.5 and progress == sorted(progress)
    r = sim.robot
    assert math.hypot(r.x - 0.5, r.y + 4.0) <= 0.2 and abs(r.yaw + math.pi / 2) <= 0.3
    late = []
    h.on_done(late.append)  # registering after the end calls back at once
    assert late == [h]


def test_step_runs_each_part_at_its_own_rate():
    sim = sim_with(dt=0.05)
    calls = {"plan": 0, "goal": 0}
    plan, goal = sim.navigation._plan, sim.navigation._update_goal
    sim.navigation._plan = lambda *a: (calls.__setitem__("plan", calls["plan"] + 1), plan(*a))
    sim.navigation._update_goal = lambda *a: (calls.__setitem__("goal", calls["goal"] + 1), goal(*a))
    sim.start_recording()
    sim.navigation.navigate_to_person("person")
    for _ in range(40):  # 2 s
        sim.step()
    assert sim.time == pytest.approx(2.0)
    assert calls == {"plan": 4, "goal": 10}  # 2 Hz and 5 Hz
    assert sim.controller.calls == 40  # every control period
    assert len(sim.samples) == 21  # 10 Hz, both ends included
    assert sim.world._people_time == pytest.approx(2.0)  # 25 Hz sub-steps


def test_a_new_goal_preempts_and_cancel_stops():
    sim = sim_with()
    first = sim.navigation.navigate_to_pose(0.5, -4.0, 0.0)
    for _ in range(10):
        sim.step()
    second = sim.navigation.navigate_to_pose(-2.0, -2.0, 0.0)
    assert first.status == "cancelled" and "preempted" in first.message
    for _ in range(10):
        sim.step()
    second.cancel()
    assert second.status == "cancelled" and sim.navigation.handle is None
    for _ in range(5):
        sim.step()
    assert sim.robot.v == 0.0 and sim.robot.w == 0.0


def test_unreachable_goal_fails_cleanly():
    sim = sim_with()
    h = sim.navigation.navigate_to_pose(-4.9, -4.8, 0.0)  # inside the sofa
    sim.run_until(lambda: h.done, 5.0)
    assert h.status == "failed" and "global planner" in h.message
    assert sim.time <= 1.2  # gives up after the planning patience (1 s)


def test_no_progress_fails_after_ten_seconds():
    sim = sim_with(Frozen())
    h = sim.navigation.navigate_to_pose(0.5, -4.0, 0.0)
    sim.run_until(lambda: h.done, 30.0)
    assert h.status == "failed" and "no progress" in h.message
    assert 10.0 < h.end_time <= 10.3


def test_radius_changes_reach_the_costmap_at_once():
    sim = sim_with()
    nav = sim.navigation
    px, py = 2.5, -3.0
    assert sim.layers.social_cost_at(px - 0.55, py) < 252
    assert nav.adjust_intimate_radius("person", 0.2) == pytest.approx(0.65)
    assert sim.layers.social_cost_at(px - 0.55, py) == 252  # before any step
    assert nav.adjust_intimate_radius("person", -0.1) == pytest.approx(0.55)
    assert nav.intimate_radius("person") == pytest.approx(0.55)


def test_approach_goal_follows_a_turning_person_and_the_base_records_the_first_command():
    sim = sim_with(yaw=math.pi)
    h = sim.navigation.navigate_to_person("person", "approach")
    assert sim.world.person("person").activity == "approaching"
    sim.step()
    assert h.goal[0] == pytest.approx(2.5 - 0.67) and sim.robot.first_cmd_sim == 0.0
    sim.world.person("person").yaw = math.pi / 2
    for _ in range(3):  # the goal updater runs at 5 Hz
        sim.step()
    assert h.goal[1] == pytest.approx(-3.0 + 0.67) and h.goal[2] == pytest.approx(-math.pi / 2)


def test_follow_tracks_until_cancelled():
    sim = sim_with(yaw=math.pi)  # person faces the robot; behind = east
    h = sim.navigation.navigate_to_person("person", "follow")
    sim.run_until(lambda: h.at_goal, 120.0)
    assert h.status == "active" and h.at_goal
    for _ in range(150):  # 15 s holding position is not "no progress"
        sim.step()
    assert h.status == "active"
    h.cancel()
    assert h.status == "cancelled"


def test_pure_pursuit_trial_has_sane_metrics():
    sim = sim_with(yaw=math.pi)
    sim.start_recording()
    a = sim.navigation.navigate_to_person("person")
    sim.run_until(lambda: a.done, 120.0)
    b = sim.navigation.navigate_to_pose(*HOME_POSE)
    sim.run_until(lambda: b.done, 120.0)
    sim.stop_recording()
    m = sim.metrics(a.status == b.status == "succeeded")
    assert m.success and m.collisions == 0
    assert m.d_t > 2 * (3.5 - 0.67) - 3 * 0.2  # there and back, within the xy tolerances
    assert m.tau >= m.d_t / 0.3  # no faster than the speed limit
    assert 0.45 < m.d_min < 1.0 and m.psi_intimate == 0.0 and m.psi_personal > 0.0


def test_person_yaw_is_drawn_from_the_seed():
    assert draw_person_yaw(3) == draw_person_yaw(3) != draw_person_yaw(4)
    assert 0.0 <= draw_person_yaw(5) < 2 * math.pi


def test_dwb_trial_succeeds_and_is_deterministic():
    a = run_trial("dwb", seed=1)
    b = run_trial("dwb", seed=1)
    assert a.success, [h.message for h in a.legs]
    assert a.metrics.collisions == 0 and a.metrics.d_min > 0.45
    sa, sb = a.summary(), b.summary()
    sa.pop("wall_time_s"), sb.pop("wall_time_s")
    assert sa == sb
    assert [(s.x, s.y) for s in a.simulation.samples] == [(s.x, s.y) for s in b.simulation.samples]


def test_teb_trial_succeeds():
    r = run_trial("teb", seed=1)
    assert r.success, [h.message for h in r.legs]
    assert r.metrics.collisions == 0 and r.metrics.d_min > 0.45


def test_unknown_person_or_mode_is_a_user_error():
    from plansys.errors import ConfigError

    sim = sim_with()
    with pytest.raises(ConfigError, match="no person"):
        sim.navigation.navigate_to_person("bob")
    with pytest.raises(ConfigError, match="mode"):
        sim.navigation.navigate_to_person("person", "hug")


class Ram(PurePursuit):
    """Drives straight ahead at full speed whatever the plan says."""

    def compute_velocity(self, pose, velocity, path, goal, costmap, dt):
        return 0.3, 0.0


def test_a_collision_ends_the_navigation_as_a_failure_and_the_robot_stays_outside():
    sim = sim_with(Ram(), robot_pose=(1.0, -3.0, 0.0))  # the person stands 1.5 m ahead
    h = sim.navigation.navigate_to_pose(4.0, -3.0, 0.0)
    sim.run_until(lambda: h.done, 30.0)
    assert h.status == "failed" and "collision with person 'person'" in h.message
    person = sim.world.person("person")
    gap = math.hypot(sim.robot.x - person.x, sim.robot.y - person.y)
    assert gap >= sim.robot.radius + person.body_radius and sim.robot.v == 0.0
    assert len(sim.world.collisions) == 1


def test_a_wall_collision_fails_too_and_the_old_behaviour_is_an_option():
    sim = sim_with(Ram(), robot_pose=(-1.0, -3.0, math.pi / 2))  # facing the wall 2.6 m north of home
    h = sim.navigation.navigate_to_pose(0.5, -4.0, 0.0)  # reachable; Ram ignores the plan
    sim.run_until(lambda: h.done, 30.0)
    assert h.status == "failed" and "collision with the wall" in h.message
    assert sim.world.clearance(sim.robot.x, sim.robot.y) >= sim.robot.radius
    through = sim_with(Ram(), robot_pose=(1.0, -3.0, 0.0), stop_on_collision=False)
    h2 = through.navigation.navigate_to_pose(4.0, -3.0, 0.0)
    through.run_until(lambda: h2.done, 8.0)
    assert not h2.done and through.robot.x > 2.5 and len(through.world.collisions) == 1  # drove through


def test_the_person_radius_is_pedsims_and_a_named_parameter():
    from plansys.skills.navigation.people import PEDSIM_AGENT_RADIUS

    assert PEDSIM_AGENT_RADIUS == 0.2 and sim_with().world.person("person").body_radius == 0.2
    big = sim_with(Ram(), robot_pose=(1.0, -3.0, 0.0), person_radius=0.4)
    assert big.bodies()[0].radius == 0.4
    h = big.navigation.navigate_to_pose(4.0, -3.0, 0.0)
    big.run_until(lambda: h.done, 30.0)
    assert big.robot.x <= 2.5 - 0.4 - big.robot.radius + 1e-9  # stopped at the larger body


def test_the_simulation_reports_d_at_the_marked_interaction_and_the_1_hz_costmap_psi():
    from plansys.skills.navigation.metrics import samples_at_rate

    sim = sim_with(psi_costmap_rate=1.0)
    sim.start_recording()
    h = sim.navigation.navigate_to_person("person")
    sim.run_until(lambda: h.done, 60.0)
    assert h.status == "succeeded"
    t_mark = sim.time
    sim.mark_interaction()  # what the mission layer does when the approach goal is reached
    person = sim.world.person("person")
    at_pose = math.hypot(sim.robot.x - person.x, sim.robot.y - person.y)
    for _ in range(20):
        sim.step()
    m = sim.metrics(True)
    assert m.interaction_times == [t_mark]
    assert m.d_min_interaction == pytest.approx(at_pose) and m.d_min <= m.d_min_interaction
    ticks = samples_at_rate(sim.samples, 1.0)
    assert [round(s.t - ticks[0].t, 6) for s in ticks] == [float(k) for k in range(len(ticks))]
    personal = sum(1 for s in ticks if 0 < s.social_cost < 250)
    assert m.psi_costmap_rate == 1.0 and m.psi_personal_costmap_study == pytest.approx(
        100.0 * personal / len(ticks)
    )
