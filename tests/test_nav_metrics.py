"""Trial metrics on hand-made trajectories with known answers."""

import math

import pytest

from plansys.skills.navigation.metrics import (
    Sample,
    accumulated_cost_series,
    compute_metrics,
    distance_at,
    distance_travelled,
    min_distance,
    navigation_time,
    path_irregularity,
    psi_costmap,
    psi_costmap_sampled,
    psi_euclidean,
    samples_at_rate,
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
    s = [
        Sample(0.0, 0, 0, 0, social_cost=100),
        Sample(0.5, 0, 0, 0, social_cost=50),
        Sample(1.5, 0, 0, 0, social_cost=0),
    ]
    assert accumulated_cost_series(s) == [(0.0, 0.0), (0.5, pytest.approx(50.0)), (1.5, pytest.approx(100.0))]


def test_time_not_moving_and_path_irregularity():
    s = line(n=11) + [Sample(1.0 + 0.1 * i, 1.0, 0.0, 0.0) for i in range(1, 11)]
    assert time_not_moving(s) == pytest.approx(1.0)
    assert path_irregularity(line()) == 0.0
    # a square of side 1 with three 90-degree corners: 3 * pi/2 over 3 m (final leg excluded)
    sq = [
        Sample(0, 0, 0, 0),
        Sample(1, 1, 0, math.pi / 2),
        Sample(2, 1, 1, math.pi),
        Sample(3, 0, 1, -math.pi / 2),
    ]
    assert path_irregularity(sq) == pytest.approx((3 * math.pi / 2) / 3.0)


def test_compute_metrics_bundles_everything():
    m = compute_metrics(line(person=(0.5, 1.0)), collisions=2, success=False)
    assert (m.success, m.collisions) == (False, 2)
    assert m.tau == pytest.approx(1.0) and m.d_min == pytest.approx(1.0)
    assert m.psi_personal == pytest.approx(100.0) and m.psi_intimate == 0.0
    assert "cost_series" not in m.to_dict()


def test_closest_approach_is_not_interpolated_between_different_people():
    # the nearest person switches from "a" (far) to "b" (far): no phantom close pass in between
    s = [
        Sample(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, person_id="a"),
        Sample(0.1, 0.0, 0.0, 0.0, 0.0, -1.0, person_id="b"),
    ]
    assert min_distance(s) == pytest.approx(1.0)


def _profile():
    """Hand-made trial at 10 Hz: 1 s stopped, a 1 rad turn in place at 1 rad/s, 1 s speeding
    up 0 -> 0.3 m/s, 2 s cruising at 0.3, 1 s slowing to 0, 0.5 s stopped, then 1 s at a
    steady 0.1 m/s (a slow arc)."""
    dt = 0.1
    out = [Sample(0.0, 0.0, 0.0, 0.0)]
    x, yaw, t = 0.0, 0.0, 0.0

    def go(steps, v_of, w=0.0):
        nonlocal x, yaw, t
        for k in range(steps):
            v = v_of(k)
            x += v * dt
            yaw += w * dt
            t += dt
            out.append(Sample(round(t, 10), x, 0.0, yaw))

    go(10, lambda k: 0.0)  # stopped
    go(10, lambda k: 0.0, w=1.0)  # rotating in place
    go(10, lambda k: 0.03 * (k + 0.5))  # accelerating (mean speed of each interval)
    go(20, lambda k: 0.3)  # cruising
    go(10, lambda k: 0.3 - 0.03 * (k + 0.5))  # decelerating
    go(5, lambda k: 0.0)  # stopped
    go(10, lambda k: 0.1, w=0.2)  # slow arc
    return out


def test_tau_breakdown_on_a_hand_made_trajectory():
    from plansys.skills.navigation.metrics import tau_breakdown

    s = _profile()
    b = tau_breakdown(s, v_max=0.3)
    t = b["time"]
    assert b["tau"] == pytest.approx(7.5)
    assert sum(t.values()) == pytest.approx(7.5)
    # 1.5 s standing, plus the first and last ramp intervals (0.015 m/s < 0.02)
    assert t["stopped"] == pytest.approx(1.7)
    assert t["rotating"] == pytest.approx(1.0)
    # the ramps: 2 s minus those two and minus the two intervals at 0.285 m/s (>= 0.9
    # v_max, cruising), plus the slow arc's first interval (it jumps from rest to 0.1)
    assert t["accelerating"] == pytest.approx(1.6 + 0.1)
    assert t["cruising"] == pytest.approx(2.0 + 0.2)
    assert t["slow"] == pytest.approx(0.9)
    d_t = distance_travelled(s)
    assert d_t == pytest.approx(0.15 + 0.6 + 0.15 + 0.1)
    assert b["floor"] == pytest.approx(d_t / 0.3)
    assert sum(b["lost"].values()) == pytest.approx(7.5 - d_t / 0.3)
    assert b["lost"]["rotating"] == pytest.approx(1.0) and b["lost"]["cruising"] == pytest.approx(
        0.0, abs=0.02
    )
    assert b["lost"]["slow"] == pytest.approx(0.9 - 0.09 / 0.3)
    assert b["rotations"] == 1 and b["stops"] == 1  # the initial wait is not a stop
    assert compute_metrics(s).tau_breakdown == b


def test_tau_breakdown_of_an_empty_or_single_sample_trial():
    from plansys.skills.navigation.metrics import PHASES, tau_breakdown

    for s in ([], [Sample(0.0, 0.0, 0.0, 0.0)]):
        b = tau_breakdown(s)
        assert b["tau"] == 0.0 and set(b["time"]) == set(PHASES) and sum(b["time"].values()) == 0.0


def test_psi_costmap_at_the_studys_1_hz_reads_every_tenth_sample():
    # 10 s at 10 Hz; the cost under the robot is 100 only during [0.5, 1.5) s
    s = [Sample(i * 0.1, 0.0, 0.0, 0.0, social_cost=100 if 5 <= i < 15 else 0) for i in range(101)]
    assert [round(x.t, 6) for x in samples_at_rate(s, 1.0)] == [float(k) for k in range(11)]
    assert psi_costmap_sampled(s, 1.0) == pytest.approx((100.0 / 11, 0.0))  # only t = 1 s is personal
    assert psi_costmap(s)[0] == pytest.approx(100.0 * 1.0 / 10.1)  # time-weighted over all samples
    m = compute_metrics(s, psi_costmap_rate=1.0)
    assert m.psi_personal_costmap_study == pytest.approx(100.0 / 11) and m.psi_costmap_rate == 1.0
    assert m.psi_personal_costmap == pytest.approx(100.0 / 10.1)


def test_distance_at_the_interaction_is_interpolated_and_beside_the_true_minimum():
    s = line(person=(0.5, 0.3))  # closest (0.3 m) at t = 0.5 s
    assert distance_at(s, 0.25) == pytest.approx(math.hypot(0.25, 0.3))
    m = compute_metrics(s, interaction_times=[0.9, 0.25])
    assert m.d_min == pytest.approx(0.3)
    assert m.d_min_interaction == pytest.approx(math.hypot(0.25, 0.3)) and m.interaction_times == [0.9, 0.25]
    assert math.isnan(compute_metrics(s).d_min_interaction)
