"""DWB's fast paths compute the same numbers, bit for bit, as the straightforward code.

Why bit for bit: the study's results are reproduced byte-identically from a seed, so a speed-up
of the DWB cycle may skip or reorder work but never change one floating-point operation of a
number that reaches a choice. Each reference below is the plain computation (numpy's
linspace, every pose materialised, every cell looked up, the plan distance without shortcuts);
the states are random.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from plansys.skills.navigation.controllers import make_controller
from plansys.skills.navigation.controllers.dwb import STUDY_GRID, _linspace, _window_samples
from plansys.skills.navigation.controllers.dwb_scoring import choose
from plansys.skills.navigation.controllers.local_path import PlanDistance, local_path
from plansys.skills.navigation.controllers.rollouts import FanRollouts, Rollouts
from plansys.skills.navigation.grid import INSCRIBED, LETHAL, Costmap2D
from tests.dwb_cycle import cycle

TIMES = np.linspace(2.9 / 15, 2.9, 15)  # DWB's pose times at the defaults


def _reference_window(v0, lo, hi, acc, dt, count):
    a, b = max(lo, v0 - acc * dt), min(hi, v0 + acc * dt)
    if b < a:
        a = b = min(max(v0, lo), hi)
    vals = np.linspace(a, b, count) if b > a else np.array([a])
    if a <= 0.0 <= b and not (vals == 0.0).any():
        vals = np.sort(np.append(vals, 0.0))
    return vals


def _reference_offsets(pose, ws, t):
    """A and B of every (w, t), computed in one go (the fan's lazy parts must equal these)."""
    x0, y0, th0 = pose
    w_safe = np.where(np.abs(ws) < 1e-6, 1e-6, ws)
    th = th0 + w_safe[:, None] * t[None, :]
    inv_w = (1.0 / w_safe)[:, None]
    return (np.sin(th) - math.sin(th0)) * inv_w, (math.cos(th0) - np.cos(th)) * inv_w, th


def _random_state(rng):
    pose = (rng.uniform(-4, 4), rng.uniform(-3, 3), rng.uniform(-7, 7))
    v0, w0 = rng.uniform(0.0, 0.3), rng.uniform(-1.5, 1.5)
    vs = _window_samples(v0, 0.0, 0.3, 3.0, 0.1, int(rng.integers(1, 41)))
    ws = _window_samples(w0, -1.5, 1.5, 4.0, rng.choice([0.05, 0.1, 0.5]), int(rng.integers(1, 81)))
    return pose, vs, ws


def _blob_map(rng, cells=0):
    data = np.zeros((120, 160), dtype=np.uint8)  # 8 × 6 m at 5 cm, origin (-4, -3)
    data[:, :] = rng.integers(0, 200, size=data.shape, dtype=np.uint8)
    for _ in range(cells):
        r, c = int(rng.integers(0, 120)), int(rng.integers(0, 160))
        data[max(r - 2, 0) : r + 3, max(c - 2, 0) : c + 3] = rng.choice([INSCRIBED, LETHAL, 255])
    return Costmap2D(data, 0.05, -4.0, -3.0)


def test_linspace_and_the_velocity_windows_are_numpys_numbers():
    rng = np.random.default_rng(0)
    for _ in range(3000):
        a = rng.uniform(-2, 2)
        b = a + rng.choice([rng.uniform(1e-12, 1e-6), rng.uniform(0.001, 3.0)])
        n = int(rng.integers(1, 90))
        assert np.array_equal(_linspace(a, b, n), np.linspace(a, b, n))
        args = (rng.uniform(-2, 2), -1.5, 1.5, rng.uniform(0.5, 5.0), rng.uniform(0.01, 0.5), n)
        assert np.array_equal(_window_samples(*args), _reference_window(*args))


def test_the_fans_lazy_offsets_final_poses_headings_and_trajectories_are_the_eager_ones():
    rng = np.random.default_rng(1)
    for _ in range(300):
        pose, vs, ws = _random_state(rng)
        a, b, th = _reference_offsets(pose, ws, TIMES)
        fan = FanRollouts(pose, vs, ws, TIMES)
        x = (pose[0] + vs[:, None, None] * a[None]).reshape(-1, len(TIMES))
        y = (pose[1] + vs[:, None, None] * b[None]).reshape(-1, len(TIMES))
        yaw = np.tile(th, (len(vs), 1))
        assert np.array_equal(fan.last, np.stack([x[:, -1], y[:, -1], yaw[:, -1]], axis=1))
        c, s = np.cos(yaw[:, -1]), np.sin(yaw[:, -1])
        assert np.array_equal(np.stack(fan.heading()), np.stack([c, s]))
        d = rng.uniform(0.05, 0.4)
        sub = fan.take(np.sort(rng.choice(len(fan), size=min(len(fan), 7), replace=False)))
        for part in (sub, fan):  # the subset first: it must not depend on the full set's cache
            ax, ay = part.ahead(d)
            assert np.array_equal(ax, x[part.index, -1] + d * c[part.index])
            assert np.array_equal(ay, y[part.index, -1] + d * s[part.index])
        i = int(rng.integers(len(fan)))
        assert np.array_equal(fan.trajectory(i), np.column_stack([x[i], y[i], yaw[i]]))  # one row
        assert fan._ab is None  # nothing above needed every (w, t)
        assert fan.command(i) == tuple(float(u) for u in fan.commands[i])
        assert np.array_equal(fan.a, a) and np.array_equal(fan.b, b)
        assert np.array_equal(fan.trajectory(i), np.column_stack([x[i], y[i], yaw[i]]))  # from ab


def test_the_reach_box_holds_every_pose():
    rng = np.random.default_rng(2)
    boxed = 0
    for _ in range(400):
        pose, vs, ws = _random_state(rng)
        fan = FanRollouts(pose, vs, ws, TIMES)
        box = fan.reach_box(margin=0.0)
        if box is None:
            continue
        boxed += 1
        poses = fan.poses
        assert poses[..., 0].min() >= box[0] - 1e-9 and poses[..., 0].max() <= box[2] + 1e-9
        assert poses[..., 1].min() >= box[1] - 1e-9 and poses[..., 1].max() <= box[3] + 1e-9
    assert boxed > 300
    assert FanRollouts((0.0, 0.0, 0.0), np.array([-0.1, 0.2]), np.array([0.0]), TIMES).reach_box() is None


@pytest.mark.parametrize("blobs", [0, 3, 40])
def test_the_obstacle_check_is_the_pose_by_pose_lookup(blobs):
    """Every pose looked up (the base class) against the reach box / segment boxes, near
    inscribed, lethal and unknown cells and across the map's edges."""
    rng = np.random.default_rng(3 + blobs)
    paths = {"box": 0, "segments": 0}
    for _ in range(150):
        cm = _blob_map(rng, blobs)
        pose, vs, ws = _random_state(rng)
        fan = FanRollouts(pose, vs, ws, TIMES)
        plain = FanRollouts(pose, vs, ws, TIMES)
        illegal, last = fan.inscribed_and_last_cost(cm)
        want_illegal, want_last = Rollouts.inscribed_and_last_cost(plain, cm)
        assert np.array_equal(illegal, want_illegal)
        assert np.array_equal(last, want_last)
        paths["box" if fan._ab is None else "segments"] += 1
    assert paths["box"] > 0 and paths["segments"] > 0


def _reference_local_path(path, x, y, lookahead, spacing):
    d2 = (path[:, 0] - x) ** 2 + (path[:, 1] - y) ** 2
    pts = path[int(np.argmin(d2)) :]
    if len(pts) == 1:
        return pts.copy()
    seg = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    end_s = min(lookahead, float(cum[-1]))
    s = np.linspace(0.0, end_s, max(2, int(math.ceil(end_s / spacing)) + 1))
    return np.column_stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])])


def _reference_nearest(pts, cx, cy, qx, qy):
    n = len(pts)
    px, py = pts[:, 0] - cx, pts[:, 1] - cy
    g = np.empty((n, 4), dtype=np.float32)
    g[:, 0], g[:, 1], g[:, 2], g[:, 3] = -2.0 * px, -2.0 * py, px * px + py * py + 1e-3, 1.0
    ux, uy = qx - cx, qy - cy
    q = np.empty((4, len(qx)), dtype=np.float32)
    q[0], q[1], q[2], q[3] = ux, uy, 1.0, ux * ux + uy * uy
    low = (1 << max(1, (n - 1).bit_length())) - 1
    keys = (g @ q).view(np.int32)
    keys = (keys & ~low) | np.arange(n, dtype=np.int32)[:, None]
    best = keys.min(axis=0)
    return best & low, (best & ~low).view(np.float32).astype(np.float64) - 1e-3


def test_the_local_plan_and_its_nearest_vertices_are_the_plain_computations():
    rng = np.random.default_rng(4)
    for _ in range(300):
        k = int(rng.integers(1, 60))
        path = np.cumsum(rng.uniform(-0.06, 0.08, size=(k, 2)), axis=0) + rng.uniform(-3, 3, 2)
        x, y = path[int(rng.integers(k))] + rng.uniform(-0.3, 0.3, 2)
        plan = local_path(path, x, y, 1.5, 0.05)
        assert np.array_equal(plan, _reference_local_path(path, x, y, 1.5, 0.05))
        if len(plan) < 2:
            continue
        dist = PlanDistance(plan, x, y)
        m = int(rng.integers(2, 400))
        qx, qy = x + rng.uniform(-1, 1, m), y + rng.uniform(-1, 1, m)
        vertex, d2 = dist.nearest(qx, qy)
        want_vertex, want_d2 = _reference_nearest(plan, x, y, qx, qy)
        assert np.array_equal(vertex, want_vertex) and np.array_equal(d2, want_d2)


def test_pruned_scoring_chooses_what_scoring_every_rollout_chooses():
    """The study's grid and critics on random states: the pruned choice (vertices reused from
    the bounds) is the full computation's, and so are its scores."""
    rng = np.random.default_rng(5)
    ctrl = make_controller("dwb", **STUDY_GRID)
    for _ in range(60):
        pose, _, _ = _random_state(rng)
        vs = _window_samples(rng.uniform(0, 0.3), 0.0, 0.3, 3.0, 0.1, 40)
        ws = _window_samples(rng.uniform(-1.5, 1.5), -1.5, 1.5, 4.0, 0.1, 80)
        goal = (pose[0] + rng.uniform(-2, 2), pose[1] + rng.uniform(-2, 2), 0.0)
        path = np.linspace(pose[:2], goal[:2], 40) + rng.normal(0, 0.02, (40, 2))
        plan = local_path(path, pose[0], pose[1], 1.5, 0.05)
        cyc = cycle(pose=pose, velocity=(0.2, 0.0), goal=goal, plan=plan, costmap=_blob_map(rng, 2))
        picks = []
        for prune in (True, False):
            ctrl.reset()
            critics = [c for c in ctrl.critics if c.prepare(cyc) is not False]
            picks.append(choose(critics, FanRollouts(pose, vs, ws, TIMES), prune))
        (best, scores), (want, want_scores) = picks
        assert best == want
        if best is not None:
            assert scores == pytest.approx(want_scores, rel=1e-12, abs=1e-12)
