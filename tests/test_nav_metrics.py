"""Trial metrics on hand-made trajectories with known answers."""
import math

import pytest

from plansys.skills.navigation.metrics import (
    Sample,
    accumulated_cost_series,
    compute_metrics,
    distance_travelled,
    min_distance,
    navigation_time,
    path_irregularity,
    psi_costmap,
    psi_euclidean,
    time_not_moving,
)


def line(n=11, dt=0.1, speed=1.0, person=(0.5, 0.3), yaw=0.0, **kw):
    """Robot along the x axis at ``speed``; a person standing at ``person``."""
    return [Sample(i * dt, i * dt * speed, 0.0, yaw, person[0], person[1], **kw) for i in range(n)]


def test_time_and_distance():
    s = line()
    assert navigation_time(s) == pytest.approx(1.0)
    assert distance_travelled(s) == pytest.approx(1.0)
    zigzag = [Sample(0, 0, 0, 0), Sample(1, 3, 4, 0), Sample(2, 3, 0, 0)]
    assert distance_travelled(zigzag) == pytest.approx(9.0)


def test_min_distance_is_the_true_closest_approach_between_samples():
    # samples at x = 0 and x = 1 only; the person at (0.5, 0.3) is passed in between
    s = [Sample(0.0, 0.0, 0.0, 0.0, 0.5, 0.3), Sample(1.0, 1.0, 0.0, 0.0, 0.5, 0.3)]
    assert min_distance(s) == pytest.approx(0.3)
    # a walking person: both move, closest approach when they meet at t = 0.5
    s = [Sample(0.0, 0.0, 0.0, 0.0, 2.0, 0.1), Sample(1.0, 1.0, 0.0, 0.0, 0.0, 0.1)]
    assert min_distance(s) == pytest.approx(0.1)


def test_psi_by_distance_uses_the_current_intimate_radius():
    # robot at distances 2.0, 1.0, 0.5, 0.3 from the person for equal times
    s = [Sample(float(i), 0.0, 0.0, 0.0, d, 0.0) for i, d in enumerate((2.0, 1.0, 0.5, 0.3))]
    assert psi_euclidean(s) == (pytest.approx(50.0), pytest.approx(25.0))
    grown = [Sample(x.t, x.x, x.y, x.yaw, x.person_x, x.person_y, intimate_radius=0.65) for x in s]
    assert psi_euclidean(grown) == (pytest.approx(25.0), pytest.approx(50.0))


def test_psi_costmap_variant_uses_the_authors_thresholds():
    s = [Sample(float(i), 0, 0, 0, social_cost=c) for i, c in enumerate((0, 10, 249, 250, 252))]
    assert psi_costmap(s) == (pytest.approx(40.0), pytest.approx(40.0))


def test_accumulated_cost_is_a_time_series():
    s = [Sample(0.0, 0, 0, 0, social_cost=100), Sample(0.5, 0, 0, 0, social_cost=50), Sample(1.5, 0, 0, 0, social_cost=0)]
    assert accumulated_cost_series(s) == [(0.0, 0.0), (0.5, pytest.approx(50.0)), (1.5, pytest.approx(100.0))]


def test_time_not_moving_and_path_irregularity():
    s = line(n=11) + [Sample(1.0 + 0.1 * i, 1.0, 0.0, 0.0) for i in range(1, 11)]
    assert time_not_moving(s) == pytest.approx(1.0)
    assert path_irregularity(line()) == 0.0
    # a square of side 1 with three 90-degree corners: 3 * pi/2 over 3 m (final leg excluded)
    sq = [Sample(0, 0, 0, 0), Sample(1, 1, 0, math.pi / 2), Sample(2, 1, 1, math.pi), Sample(3, 0, 1, -math.pi / 2)]
    assert path_irregularity(sq) == pytest.approx((3 * math.pi / 2) / 3.0)


def test_compute_metrics_bundles_everything():
    m = compute_metrics(line(person=(0.5, 1.0)), collisions=2, success=False)
    assert (m.success, m.collisions) == (False, 2)
    assert m.tau == pytest.approx(1.0) and m.d_min == pytest.approx(1.0)
    assert m.psi_personal == pytest.approx(100.0) and m.psi_intimate == 0.0
    assert "cost_series" not in m.to_dict()


def test_closest_approach_is_not_interpolated_between_different_people():
    # the nearest person switches from "a" (far) to "b" (far): no phantom close pass in between
    s = [Sample(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, person_id="a"), Sample(0.1, 0.0, 0.0, 0.0, 0.0, -1.0, person_id="b")]
    assert min_distance(s) == pytest.approx(1.0)
