"""TEB: the band, its least-squares problem, the lethal-only obstacle field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plansys.skills.navigation.controllers import ControllerStatus, make_controller
from plansys.skills.navigation.controllers.local_path import local_path
from plansys.skills.navigation.controllers.obstacle_field import ObstacleField
from plansys.skills.navigation.controllers.teb import Band
from plansys.skills.navigation.grid import LETHAL, Costmap2D
from tests.test_nav_controllers_common import free_map, polyline, wall_map


def _random_band(n=8, seed=0):
    rng = np.random.default_rng(seed)
    x = np.linspace(1.9, 2.8, n + 1) + rng.normal(0, 0.02, n + 1)
    return Band(x, rng.normal(0, 0.3, n + 1), rng.normal(0, 0.5, n + 1), rng.uniform(0.1, 0.4, n))


@pytest.mark.parametrize("final", [False, True])
def test_analytic_jacobian_matches_finite_differences(final):
    ctrl = make_controller("teb")
    ctrl.field.update(wall_map(gap=1.0), -10, -10, 10, 10)  # poses near the wall: obstacle rows active
    band = _random_band()
    vias = np.array([[2.2, 0.1], [2.5, -0.05]])
    r, J = ctrl._residuals(band, (0.2, 0.1), final, vias)
    z = ctrl._vector(band)
    numeric = np.zeros_like(J)
    for k in range(len(z)):
        hi, lo = z.copy(), z.copy()
        hi[k] += 1e-6
        lo[k] -= 1e-6
        r_hi = ctrl._residuals(ctrl._apply(band, hi), (0.2, 0.1), final, vias, want_jac=False)[0]
        r_lo = ctrl._residuals(ctrl._apply(band, lo), (0.2, 0.1), final, vias, want_jac=False)[0]
        numeric[:, k] = (r_hi - r_lo) / 2e-6
    assert np.abs(r[len(band.dt) * 5 :]).max() > 0  # kinematics/obstacle rows are not trivially zero
    assert J == pytest.approx(numeric, abs=1e-5)


def test_band_starts_at_the_robot_ends_at_the_target_and_keeps_dt_near_reference():
    ctrl = make_controller("teb")
    cfg = ctrl.config
    plan = local_path(polyline([(0.0, 0.0), (3.0, 0.0), (3.0, 2.0)]), 0.0, 0.0, cfg.lookahead, 0.05)
    band = ctrl._resize(ctrl._init_band((0.0, 0.0, 0.3), plan, math.pi / 2))
    assert (band.x[0], band.y[0], band.th[0]) == (0.0, 0.0, 0.3)
    assert (band.x[-1], band.y[-1]) == pytest.approx(tuple(plan[-1]))
    assert band.dt.max() <= cfg.dt_ref + cfg.dt_hysteresis
    # stretched gaps get split, short ones merged
    stretched = Band(np.linspace(0, 1, 4), np.zeros(4), np.zeros(4), np.array([0.9, 0.3, 0.05]))
    resized = ctrl._resize(stretched)
    assert resized.dt.sum() == pytest.approx(1.25)
    assert resized.dt.max() <= cfg.dt_ref + cfg.dt_hysteresis and resized.segments >= cfg.min_samples


def test_optimised_band_respects_the_kinematics_and_roughly_the_limits():
    ctrl = make_controller("teb", iterations=3)
    goal = (3.0, 1.0, 0.0)
    path = polyline([(0.0, 0.0), (1.5, 0.0), goal[:2]])
    x, y, th, v, w = 0.0, 0.0, 0.0, 0.0, 0.0
    for _ in range(5):
        v, w = ctrl.compute_velocity((x, y, th), (v, w), path, goal, free_map(), 0.1)
        x, y, th = x + v * 0.1 * math.cos(th), y + v * 0.1 * math.sin(th), th + w * 0.1
    band = ctrl.band
    dx, dy = np.diff(band.x), np.diff(band.y)
    kin = (np.cos(band.th[:-1]) + np.cos(band.th[1:])) * dy - (
        np.sin(band.th[:-1]) + np.sin(band.th[1:])
    ) * dx
    assert np.abs(kin[:4]).max() < 1e-3  # the segments the robot executes next: on arcs
    assert np.abs(kin).max() < 0.05  # the far end is still converging (warm start continues)
    # Bounds are soft penalties (as in teb_local_planner): the far end of the band may
    # overshoot while it converges, the segments about to be executed barely do, and the
    # command itself is clipped to the limits anyway.
    speed = np.hypot(dx, dy) / band.dt
    turn = np.abs(np.diff(band.th) / band.dt)
    assert speed[:3].max() <= 1.1 * ctrl.limits.max_vel_x and speed.max() < 1.4 * ctrl.limits.max_vel_x
    assert turn[:3].max() <= 1.1 * ctrl.limits.max_vel_theta and turn.max() < 1.4 * ctrl.limits.max_vel_theta
    assert ctrl.last_status is ControllerStatus.FOLLOWING


def test_band_keeps_its_clearance_from_lethal_cells():
    cm = wall_map(gap=1.0)  # gap edges at y = ±0.5, wall x in [2.5, 2.6]
    ctrl = make_controller("teb")
    pose = (1.5, 0.3, 0.0)
    path = polyline([(1.5, 0.3), (2.5, 0.3), (3.5, 0.3)])  # a plan that grazes the gap's edge
    goal = (3.5, 0.3, 0.0)
    ctrl.compute_velocity(pose, (0.0, 0.0), path, goal, cm, 0.1)
    band = ctrl.band
    d, _, _ = ctrl.field.distance(band.x[1:-1], band.y[1:-1])
    assert d.min() > ctrl.config.min_obstacle_dist
    in_gap = np.abs(band.x - 2.55) < 0.2
    assert in_gap.any() and band.y[in_gap].min() < 0.29  # pushed off the plan, towards the middle


def test_teb_does_not_see_non_lethal_cost():
    goal = (3.0, 0.0, 0.0)
    path = polyline([(0.0, 0.0), goal[:2]])
    costly = free_map()
    costly.data[:, 30:90] = 252  # a wide band of maximal non-lethal cost across the path
    runs = []
    for cm in (free_map(), costly):
        ctrl = make_controller("teb")
        x, y, th, v, w = 0.0, 0.0, 0.0, 0.0, 0.0
        commands = []
        for _ in range(30):
            v, w = ctrl.compute_velocity((x, y, th), (v, w), path, goal, cm, 0.1)
            commands.append((v, w))
            x, y, th = x + v * 0.1 * math.cos(th), y + v * 0.1 * math.sin(th), th + w * 0.1
        runs.append(commands)
    assert runs[0] == runs[1]


def test_obstacle_field_distance_gradient_and_cache():
    cm = Costmap2D(np.zeros((40, 40), np.uint8), 0.05, 0.0, 0.0)
    cm.data[20, 20] = LETHAL  # centre (1.025, 1.025)
    f = ObstacleField()
    f.update(cm, 0, 0, 2, 2)
    d, gx, gy = f.distance(np.array([1.525, 1.025, 1.4]), np.array([1.025, 1.525, 1.3]))
    assert d[:2] == pytest.approx([0.5, 0.5])
    assert d[2] == pytest.approx(math.hypot(0.375, 0.275), abs=0.025)
    # the gradient points away from the obstacle (one-sided differences at cell centres)
    assert (gx[0], gy[0]) == pytest.approx((1.0, 0.0), abs=0.06)
    assert (gx[1], gy[1]) == pytest.approx((0.0, 1.0), abs=0.06)
    f.update(cm, 0, 0, 2, 2)
    assert f.recomputations == 1  # cached for the same array
    cm.data[30, 30] = LETHAL  # the layers edit the array in place
    f.update(cm, 1.0, 1.0, 1.8, 1.8)
    assert f.recomputations == 2
    assert f.distance(np.array([1.525]), np.array([1.525]))[0][0] == pytest.approx(0.0)
    f.update(Costmap2D(cm.data.copy(), 0.05, 0.0, 0.0), 0, 0, 2, 2)  # a new costmap object
    assert f.recomputations == 3


def test_warm_start_drops_passed_poses_and_follows_the_robot():
    ctrl = make_controller("teb")
    goal = (4.0, 0.0, 0.0)
    path = polyline([(0.0, 0.0), goal[:2]])
    ctrl.compute_velocity((0.0, 0.0, 0.0), (0.0, 0.0), path, goal, free_map(), 0.1)
    before = ctrl.band
    pose = (float(before.x[2]), float(before.y[2]), float(before.th[2]))
    ctrl.compute_velocity(pose, (0.3, 0.0), path, goal, free_map(), 0.1)
    after = ctrl.band
    assert (after.x[0], after.y[0]) == pose[:2]
    assert after.x[1] > pose[0]  # nothing behind the robot any more
    assert after.x[-1] == pytest.approx(pose[0] + ctrl.config.lookahead, abs=0.05)


def test_blocked_when_the_first_band_poses_are_not_admissible():
    """TEB's obstacle term only knows lethal cells; the feasibility check of the first
    poses against the costmap (inscribed/lethal/unknown) is what stops it."""
    cm = Costmap2D(np.full((60, 60), 253, np.uint8), 0.05, -1.5, -1.5)
    cm.data[30, 30] = 0  # the robot's own cell
    ctrl = make_controller("teb")
    goal = (1.0, 0.0, 0.0)
    v, w = ctrl.compute_velocity(
        (0.025, 0.025, 0.0), (0.2, 0.5), polyline([(0.025, 0.025), goal[:2]]), goal, cm, 0.1
    )
    assert ctrl.last_status is ControllerStatus.BLOCKED
    assert (v, w) == pytest.approx((0.0, 0.18))  # braking at the acceleration limits
    assert ctrl.band is None  # re-initialised from the plan next cycle


def test_direct_candidate_replaces_a_detour_only_when_the_line_is_clear():
    ctrl = make_controller("teb", weight_viapoint=1.0)
    detour = polyline([(0.0, 0.0), (0.4, 0.0), (0.7, 0.7), (1.0, 0.0), (1.4, 0.0)])
    plan = local_path(detour, 0.0, 0.0, 2.5, 0.05)
    pose, target = (0.0, 0.0, 0.0), (1.4, 0.0)
    for cm, expect_straight in ((free_map(), True), (wall_map(gap=0.0), False)):
        ctrl.field.update(cm, -1, -3, 7, 3)
        if not expect_straight:  # shift so the wall (x = 2.5) lies between robot and target
            pose, target = (1.8, 0.0, 0.0), (3.2, 0.0)
            plan = plan + np.array([1.8, 0.0])
        band = ctrl.optimise(ctrl._resize(ctrl._init_band(pose, plan, 0.0)), (0.0, 0.0), False, plan[:0], 5)
        chosen = ctrl._try_direct(band, pose, target, 0.0, (0.0, 0.0), False, plan[:0])
        assert bool(np.abs(chosen.y).max() < 0.1) == expect_straight
