"""Behaviour both local controllers (DWB and TEB) must show, closed loop.

The scenarios drive a controller with an exact unicycle integrator at 10 Hz on small
costmaps built here (0.05 m cells, Nav2 cost conventions, an inflation gradient like the
study's: 254 on the obstacle, 253 within the 0.22 m inscribed radius, then
252·exp(−3·(d − 0.22)) up to 0.55 m). The helpers are imported by test_nav_dwb.py and
test_nav_teb.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from plansys.errors import ConfigError
from plansys.skills.navigation.controllers import ControllerStatus, make_controller
from plansys.skills.navigation.controllers.base import brake, clip_command
from plansys.skills.navigation.controllers.checkers import GoalChecker, ProgressChecker
from plansys.skills.navigation.grid import INSCRIBED, LETHAL, Costmap2D

RES = 0.05
KINDS = ("dwb", "teb")


# -- scenario helpers -------------------------------------------------------------------
def inflated(lethal: np.ndarray, inscribed: float = 0.22, radius: float = 0.55, k: float = 3.0) -> np.ndarray:
    d = distance_transform_edt(~lethal) * RES
    cost = np.zeros(lethal.shape, np.uint8)
    near = d <= radius
    cost[near] = np.clip(np.floor(252 * np.exp(-k * (d[near] - inscribed))), 0, 252).astype(np.uint8)
    cost[d <= inscribed] = INSCRIBED
    cost[lethal] = LETHAL
    return cost


def free_map() -> Costmap2D:
    """8 × 6 m of free space, x in [-1, 7], y in [-3, 3]."""
    return Costmap2D(np.zeros((120, 160), np.uint8), RES, -1.0, -3.0)


def wall_map(gap: float = 1.0) -> Costmap2D:
    """The free map with a 0.1 m wall at x = 2.5 and a ``gap`` wide opening centred on y = 0."""
    lethal = np.zeros((120, 160), bool)
    col = int(round((2.5 + 1.0) / RES))
    lethal[:, col : col + 2] = True
    if gap > 0:
        lethal[int(round((3.0 - gap / 2) / RES)) : int(round((3.0 + gap / 2) / RES)), col : col + 2] = False
    return Costmap2D(inflated(lethal), RES, -1.0, -3.0)


def blob_map(cost: int = 200, radius: float = 0.45, centre=(2.0, 0.0)) -> Costmap2D:
    """Free space with a disc of non-lethal ``cost`` (a person's social zone, say)."""
    cm = free_map()
    x, y = cm.map_to_world(*np.indices(cm.data.shape))
    cm.data[np.hypot(x - centre[0], y - centre[1]) <= radius] = cost
    return cm


def polyline(points, step: float = 0.05) -> np.ndarray:
    out = []
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(math.ceil(math.dist(a, b) / step)))
        out += [(a[0] + (b[0] - a[0]) * i / n, a[1] + (b[1] - a[1]) * i / n) for i in range(n)]
    out.append(points[-1])
    return np.array(out, dtype=float)


@dataclass
class Trial:
    poses: list = field(default_factory=list)  # (x, y, yaw) before each command, plus the final pose
    commands: list = field(default_factory=list)  # (v, w)
    statuses: list = field(default_factory=list)
    velocities: list = field(default_factory=list)  # (v, w) the controller was told

    @property
    def final(self):
        return self.poses[-1]

    @property
    def status(self):
        return self.statuses[-1]

    def max_cost(self, costmap: Costmap2D, substeps: int = 10) -> int:
        """Highest cost under the robot centre, including points between control cycles."""
        pts = []
        for (x, y, th), (v, w) in zip(self.poses[:-1], self.commands):
            for k in range(substeps + 1):
                pts.append(arc(x, y, th, v, w, 0.1 * k / substeps)[:2])
        pts = np.array(pts)
        return int(costmap.cost_at(pts[:, 0], pts[:, 1]).max())


def arc(x, y, th, v, w, t):
    a = w * t
    r = v * t * np.sinc(a / (2 * math.pi))
    return x + r * math.cos(th + a / 2), y + r * math.sin(th + a / 2), th + a


def simulate(ctrl, start, goal, path, costmap, dt: float = 0.1, t_max: float = 60.0) -> Trial:
    """Closed loop: the commanded velocity is applied exactly for one period."""
    x, y, th = start
    v = w = 0.0
    trial = Trial()
    ctrl.reset()
    for _ in range(int(round(t_max / dt))):
        trial.poses.append((x, y, th))
        trial.velocities.append((v, w))
        v, w = ctrl.compute_velocity((x, y, th), (v, w), path, goal, costmap, dt)
        trial.commands.append((v, w))
        trial.statuses.append(ctrl.last_status)
        if ctrl.last_status in (ControllerStatus.SUCCEEDED, ControllerStatus.STUCK):
            break
        x, y, th = arc(x, y, th, v, w, dt)
        th = math.atan2(math.sin(th), math.cos(th))
    trial.poses.append((x, y, th))
    return trial


def assert_within_limits(trial: Trial, limits, dt: float = 0.1) -> None:
    tol = 1e-9
    for (v0, w0), (v, w) in zip(trial.velocities, trial.commands):
        assert limits.min_vel_x - tol <= v <= limits.max_vel_x + tol
        assert abs(w) <= limits.max_vel_theta + tol
        assert abs(v - v0) <= limits.acc_lim_x * dt + 1e-9
        assert abs(w - w0) <= limits.acc_lim_theta * dt + 1e-9


def assert_at_goal(trial: Trial, goal) -> None:
    x, y, th = trial.final
    assert trial.status is ControllerStatus.SUCCEEDED
    assert math.hypot(x - goal[0], y - goal[1]) <= 0.2
    assert abs(math.remainder(th - goal[2], 2 * math.pi)) <= 0.3


WALL_GOAL = (5.0, 1.5, 0.0)
WALL_PATH = polyline([(0.0, -2.0), (1.8, 0.0), (3.2, 0.0), (5.0, 1.5)])


# -- construction -----------------------------------------------------------------------
def test_unknown_controller_or_setting_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown local controller"):
        make_controller("mppi")
    with pytest.raises(ConfigError, match="vx_sampels"):
        make_controller("dwb", vx_sampels=20)
    with pytest.raises(ConfigError, match="inconsistent"):
        make_controller("teb", max_vel_x=-1.0)


def test_limits_are_the_studys_and_overridable():
    dwb, teb = make_controller("dwb"), make_controller("teb")
    assert (
        dwb.limits.max_vel_x,
        dwb.limits.max_vel_theta,
        dwb.limits.acc_lim_x,
        dwb.limits.acc_lim_theta,
    ) == (0.3, 1.5, 3.0, 4.0)
    assert (
        teb.limits.max_vel_x,
        teb.limits.max_vel_theta,
        teb.limits.acc_lim_x,
        teb.limits.acc_lim_theta,
    ) == (0.3, 1.0, 2.0, 3.2)
    assert dwb.limits.min_vel_x == teb.limits.min_vel_x == 0.0
    assert make_controller("DWB", max_vel_x=0.25).limits.max_vel_x == 0.25
    assert make_controller("dwb").limits.max_vel_x == 0.3  # overrides do not leak between controllers


# -- helpers: goal and progress checking, clipping ----------------------------------------
def test_goal_checker_latches_xy_then_needs_yaw():
    gc = GoalChecker(0.2, 0.3)
    goal = (1.0, 0.0, 0.0)
    assert not gc.reached((0.5, 0.0, 0.0), goal)
    assert not gc.reached((0.85, 0.0, 1.0), goal)  # inside xy, yaw 1 rad off
    assert gc.xy_reached
    assert gc.reached((0.78, 0.0, 0.2), goal)  # drifted to 0.22 m while turning: still latched
    gc.reset()
    assert not gc.reached((0.78, 0.0, 0.2), goal)


def test_progress_checker_fires_only_without_movement():
    pc = ProgressChecker(required_movement_radius=0.5, movement_time_allowance=10.0)
    assert not any(pc.update(0.1 * k, 0.0, 0.5) for k in range(60))  # moving 0.2 m/s
    pc.reset()
    fired = [pc.update(0.0, 0.01 * (k % 2), 0.5) for k in range(25)]  # jittering in place
    assert not any(fired[:20]) and fired[-1]


def test_clip_command_enforces_velocity_and_acceleration_limits():
    lim = make_controller("teb").limits
    rng = np.random.default_rng(1)
    for _ in range(500):
        v0, w0 = rng.uniform(-0.1, 0.4), rng.uniform(-1.5, 1.5)
        v, w = clip_command(rng.uniform(-2, 2), rng.uniform(-5, 5), (v0, w0), lim, 0.1)
        assert lim.min_vel_x <= v <= lim.max_vel_x and abs(w) <= lim.max_vel_theta
        if lim.min_vel_x <= v0 <= lim.max_vel_x:
            assert abs(v - v0) <= lim.acc_lim_x * 0.1 + 1e-12
        if abs(w0) <= lim.max_vel_theta:
            assert abs(w - w0) <= lim.acc_lim_theta * 0.1 + 1e-12
    assert brake((0.3, 1.0), lim, 0.1) == pytest.approx((0.1, 0.68))


# -- closed loop --------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
def test_reaches_a_goal_in_free_space_within_tolerance_and_limits(kind):
    ctrl = make_controller(kind)
    goal = (4.0, 1.0, math.pi / 2)
    trial = simulate(ctrl, (-0.5, -2.0, 0.0), goal, polyline([(-0.5, -2.0), goal[:2]]), free_map())
    assert_at_goal(trial, goal)
    assert_within_limits(trial, ctrl.limits)
    assert len(trial.commands) * 0.1 < 40.0  # 5.2 m at 0.3 m/s is 17 s, plus the final turn


@pytest.mark.parametrize("kind", KINDS)
def test_goes_through_a_gap_in_a_wall_without_touching_it(kind):
    cm = wall_map(gap=1.0)
    ctrl = make_controller(kind)
    trial = simulate(ctrl, (0.0, -2.0, 0.0), WALL_GOAL, WALL_PATH, cm, t_max=80.0)
    assert_at_goal(trial, WALL_GOAL)
    assert_within_limits(trial, ctrl.limits)
    assert trial.max_cost(cm) < LETHAL
    if kind == "dwb":  # DWB also rejects every trajectory through inscribed cells
        assert trial.max_cost(cm) < INSCRIBED


@pytest.mark.parametrize("kind", KINDS)
def test_turns_in_place_to_the_goal_yaw(kind):
    ctrl = make_controller(kind)
    goal = (1.0, 0.0, 2.5)
    trial = simulate(ctrl, (0.95, 0.02, -0.4), goal, polyline([(0.95, 0.02), goal[:2]]), free_map(), t_max=30)
    assert_at_goal(trial, goal)
    assert_within_limits(trial, ctrl.limits)
    xs = np.array([p[:2] for p in trial.poses])
    assert np.abs(xs - xs[0]).max() < 0.02  # turned on the spot
    assert all(s in (ControllerStatus.ROTATING_TO_GOAL, ControllerStatus.SUCCEEDED) for s in trial.statuses)


@pytest.mark.parametrize("kind", KINDS)
def test_unreachable_goal_ends_stuck_without_touching_the_wall(kind):
    cm = wall_map(gap=0.0)
    goal = (4.0, 0.0, 0.0)
    ctrl = make_controller(kind)
    trial = simulate(ctrl, (0.0, 0.0, 0.0), goal, polyline([(0.0, 0.0), goal[:2]]), cm, t_max=60.0)
    assert trial.status is ControllerStatus.STUCK
    assert trial.max_cost(cm) < LETHAL
    assert trial.final[0] < 2.5 - 0.22 + RES  # stopped in front of the wall
    # Stuck is final until reset(): the controller keeps braking.
    assert ctrl.compute_velocity(
        trial.final, (0.0, 0.0), polyline([trial.final[:2], goal[:2]]), goal, cm, 0.1
    ) == (0.0, 0.0)
    assert ctrl.last_status is ControllerStatus.STUCK
    ctrl.reset()
    assert ctrl.last_status is ControllerStatus.IDLE


@pytest.mark.parametrize("kind", KINDS)
def test_is_deterministic(kind):
    cm = wall_map(gap=1.0)
    runs = [
        simulate(make_controller(kind), (0.0, -2.0, 0.0), WALL_GOAL, WALL_PATH, cm, t_max=8.0)
        for _ in range(2)
    ]
    assert runs[0].commands == runs[1].commands
    # reset() really forgets the previous goal: the same controller object replays it too
    ctrl = make_controller(kind)
    simulate(ctrl, (0.0, -2.0, 0.0), WALL_GOAL, WALL_PATH, cm, t_max=3.0)
    assert simulate(ctrl, (0.0, -2.0, 0.0), WALL_GOAL, WALL_PATH, cm, t_max=8.0).commands == runs[0].commands


def test_dwb_pays_non_lethal_cost_and_teb_does_not_see_it():
    """The mechanism the study discusses, stated as what each controller *sees*: the global
    plan goes straight through a non-lethal high-cost region (a social zone). DWB pays the
    cost directly (BaseObstacle), so the blob changes what it does; TEB only treats lethal
    cells as obstacles, so its commands are exactly those it gives in free space."""
    cm = blob_map(cost=200, radius=0.45, centre=(2.0, 0.0))
    goal = (4.0, 0.0, 0.0)
    path = polyline([(0.0, 0.0), goal[:2]])
    dwb_blob = simulate(make_controller("dwb"), (0.0, 0.0, 0.0), goal, path, cm)
    dwb_free = simulate(make_controller("dwb"), (0.0, 0.0, 0.0), goal, path, free_map())
    teb_blob = simulate(make_controller("teb"), (0.0, 0.0, 0.0), goal, path, cm)
    teb_free = simulate(make_controller("teb"), (0.0, 0.0, 0.0), goal, path, free_map())
    for trial in (dwb_blob, dwb_free, teb_blob, teb_free):
        assert_at_goal(trial, goal)
    assert teb_blob.commands == teb_free.commands
    assert teb_blob.max_cost(cm) == 200  # it drives straight through the zone
    assert dwb_blob.commands != dwb_free.commands


def test_both_follow_a_plan_that_goes_around_a_costly_blob():
    """With the plan around the zone (as the global planner, which pays 0.8 x cost, makes
    it), both controllers stay on it well enough to keep out of the zone's core."""
    cm = blob_map(cost=200, radius=0.45, centre=(2.0, 0.0))
    goal = (4.0, 0.0, 0.0)
    path = polyline([(0.0, 0.0), (1.3, 0.0), (1.6, 0.7), (2.4, 0.7), (2.7, 0.0), goal[:2]])
    for kind in KINDS:
        trial = simulate(make_controller(kind), (0.0, 0.0, 0.0), goal, path, cm)
        assert_at_goal(trial, goal)
        assert trial.max_cost(cm) < 200, kind


@pytest.mark.parametrize("kind", KINDS)
def test_works_at_20_hz_and_without_a_plan(kind):
    """20 Hz is the top of the study's control range; an empty plan means "go straight to
    the goal" (the goal is then the whole local plan)."""
    ctrl = make_controller(kind)
    goal = (1.0, 0.5, 0.0)
    trial = simulate(ctrl, (0.0, 0.0, 0.0), goal, np.zeros((0, 2)), free_map(), dt=0.05, t_max=30)
    assert_at_goal(trial, goal)
    assert_within_limits(trial, ctrl.limits, dt=0.05)
