"""Proxemic zones: Kirby's asymmetric Gaussian as the study's social layer draws it."""

import math

import numpy as np
import pytest

from plansys.skills.navigation.proxemics import (
    ACTIVITIES,
    AMPLITUDE,
    PersonZone,
    draw_zone,
    gaussian,
    gaussian_cost,
    wedge_half_widths,
    zone_cost,
    zone_params,
)


def cost(zone, x, y):
    return int(zone_cost(zone, np.array([x]), np.array([y]))[0])


def at_angle(d, deg):
    a = math.radians(deg)
    return d * math.cos(a), d * math.sin(a)


@pytest.mark.parametrize("sigma, at_045, at_067", [(0.4, 135, 62), (0.5, 169, 104), (0.6, 192, 136)])
def test_gaussian_matches_the_reference_numbers(sigma, at_045, at_067):
    # the reference rounds 254 * g; its 104 is 103.497 rounded up, hence the 0.51 tolerance
    for d, expected in ((0.45, at_045), (0.67, at_067)):
        for theta in (0.0, 1.1, -2.5):  # along the heading, whatever the heading
            x, y = d * math.cos(theta), d * math.sin(theta)
            assert abs(AMPLITUDE * float(gaussian(x, y, theta, sigma, sigma, sigma)) - expected) < 0.51
    assert int(gaussian_cost(0.45, 0.0, 0.0, sigma, sigma, sigma)) == at_045


def test_front_uses_sigma_h_back_sigma_r_sides_sigma_s():
    g_front = float(gaussian(0.5, 0.0, 0.0, 0.4, 0.5, 0.6))
    g_back = float(gaussian(-0.5, 0.0, 0.0, 0.4, 0.5, 0.6))
    g_side = float(gaussian(0.0, 0.5, 0.0, 0.4, 0.5, 0.6))
    assert g_front == pytest.approx(math.exp(-0.25 / (2 * 0.16)))
    assert g_back == pytest.approx(math.exp(-0.25 / (2 * 0.36)))
    assert g_side == pytest.approx(math.exp(-0.25 / (2 * 0.25)))


def test_zone_boundary_lies_at_2_25_sigma():
    z = PersonZone(0.0, 0.0, 0.0, zone_params("default"), personal_radius=5.0)  # sigma_r = 0.6 behind
    assert cost(z, -(2.25 * 0.6 - 0.03), 0.0) > 20
    assert cost(z, -(2.25 * 0.6 + 0.03), 0.0) == 0


def test_sigmas_are_halved_var_values():
    assert zone_params("approaching").sigmas == (0.4, 0.5, 0.5)
    assert zone_params("default").sigmas == (0.45, 0.45, 0.6)
    assert zone_params("no such activity") == ACTIVITIES["default"]


def test_wedge_widths_follow_the_32_vertex_polygon():
    assert math.degrees(2 * wedge_half_widths(math.pi / 4)) == pytest.approx(56.25)
    assert math.degrees(2 * wedge_half_widths(math.pi / 2)) == pytest.approx(101.25)


def test_point_in_the_approaching_wedge_is_free_and_behind_is_not():
    z = PersonZone(1.0, 2.0, math.radians(30), zone_params("approaching"))
    x, y = at_angle(0.67, 30)
    assert cost(z, 1.0 + x, 2.0 + y) == 0
    x, y = at_angle(0.67, 30 + 25)  # still inside the 28.1 degree half-width
    assert cost(z, 1.0 + x, 2.0 + y) == 0
    x, y = at_angle(0.67, 30 + 32)  # just outside the wedge
    assert cost(z, 1.0 + x, 2.0 + y) > 20
    x, y = at_angle(0.67, 30 + 180)
    assert cost(z, 1.0 + x, 2.0 + y) == 104 - 1  # sigma_r 0.5 at 0.67 m (103.497)


def test_following_wedge_is_behind_and_escorting_wedges_beside():
    follow = PersonZone(0.0, 0.0, 0.0, zone_params("following"))
    assert cost(follow, -0.8, 0.0) == 0 and cost(follow, 0.8, 0.0) > 20
    escort = PersonZone(0.0, 0.0, 0.0, zone_params("escorting"))
    assert cost(escort, 0.0, 0.8) == 0 and cost(escort, 0.0, -0.8) == 0
    assert cost(escort, 0.8, 0.0) > 20 and cost(escort, -0.8, 0.0) > 20


def test_intimate_disc_is_252_and_overrides_the_wedge():
    z = PersonZone(0.0, 0.0, 0.0, zone_params("approaching"))
    assert cost(z, 0.3, 0.0) == 252  # in the wedge, inside the intimate radius
    assert cost(z, 0.0, 0.0) == 252
    assert cost(z, -0.44, 0.0) == 252
    bigger = PersonZone(0.0, 0.0, 0.0, zone_params("approaching"), intimate_radius=0.65)
    assert cost(bigger, 0.6, 0.0) == 252 and cost(z, 0.6, 0.0) == 0


def test_nothing_is_drawn_outside_the_personal_polygon():
    run = PersonZone(0.0, 0.0, 0.0, zone_params("running"))  # sigma_h 1.0: g > 20 far ahead
    assert int(gaussian_cost(1.3, 0.0, 0.0, *run.params.sigmas)) > 20
    assert cost(run, 1.3, 0.0) == 0
    assert cost(run, 1.1, 0.0) > 20


def test_moving_people_stretch_the_front_by_kirbys_rule():
    still = PersonZone(0.0, 0.0, 0.0, zone_params("default"))
    walking = PersonZone(0.0, 0.0, 0.0, zone_params("default"), speed=1.0, motion_yaw=0.0)
    slow = PersonZone(0.0, 0.0, 0.0, zone_params("default"), speed=0.1, motion_yaw=0.0)
    assert walking.effective()[1] == pytest.approx(2.0)
    assert slow.effective()[1] == pytest.approx(0.5)  # max(2v, 0.5)
    assert cost(walking, 1.0, 0.0) > cost(still, 1.0, 0.0)
    assert cost(walking, -0.8, 0.0) == cost(still, -0.8, 0.0)  # the rear is unchanged
    # the zone follows the direction of motion, not the (stale) body yaw
    sideways = PersonZone(0.0, 0.0, 0.0, zone_params("default"), speed=1.0, motion_yaw=math.pi / 2)
    assert cost(sideways, 0.0, 1.0) > cost(sideways, 1.0, 0.0)


def test_draw_zone_touches_only_the_window_and_merges_by_max():
    grid = np.zeros((200, 200), dtype=np.uint8)
    grid[0, 0] = 7
    z = PersonZone(5.0, 5.0, 0.0, zone_params("default"))
    window = draw_zone(grid, 0.05, 0.0, 0.0, z)
    rs, cs = window
    assert rs.stop - rs.start <= 2 * (1.2 / 0.05) + 4
    outside = grid.copy()
    outside[window] = 0
    assert outside.sum() == 7
    assert grid[100, 100] == 252  # centre cell
    before = grid.copy()
    draw_zone(grid, 0.05, 0.0, 0.0, z)  # idempotent under max-merge
    assert np.array_equal(before, grid)
