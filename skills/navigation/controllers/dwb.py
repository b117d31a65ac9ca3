"""DWB: the dynamic-window local planner, with the ideas of Nav2's dwb_core + dwb_critics.

Each cycle: sample (v, w) on a grid over the velocity window reachable within one control
period (plus v = 0 and w = 0 whenever reachable), roll every sample out for ``sim_time``
seconds at constant velocity (closed-form unicycle arcs, all samples at once in numpy),
score each rollout with Σ scale·critic, drop the illegal ones and command the cheapest.
Critics, with the study's scales:

* BaseObstacle (1.0): costmap cost under the rollout's poses (the footprint centre
  cells). Any pose on an inscribed (253), lethal (254) or unknown (255) cell, or off the
  map, makes the rollout illegal. The score is the last pose's cost (Nav2's default
  ``sum_scores: false``, and the study's description); ``obstacle_sum_scores=True`` sums
  over the poses instead. Summing is not the default because the summed inflation cost
  of a doorway (≈ 100 per pose, 15 poses) outweighs the progress critics at the study's
  scales, and DWB would stop in front of every door.
* PathDist (260) and GoalDist (20): distance, in cells, of the rollout's last pose to the
  local plan and to the local goal (the plan's last point within ``local_path_length`` of
  the robot). Nav2 reads both from a grid BFS (Manhattan steps) seeded with the plan /
  local-goal cells; here they are the Euclidean distance to the plan polyline (resampled
  every ``path_spacing``) and the straight-line distance to the local goal. They agree in
  open space; next to obstacles between the rollout end and the plan the BFS value is
  larger (and diagonal offsets count √2 less here than Manhattan steps do).
* PathAlign (260): PathDist of a point ``path_align_forward_point`` (0.1 m, the study's
  ``PathAlign.forward_point_distance``; Nav2's default is 0.325 m) ahead of the last pose,
  scaled like Nav2 by resolution/2, and switched off within that distance of the goal. GoalAlign (20): GoalDist of a point
  ``goal_align_forward_point`` (0.1 m, the study's value) ahead of the last pose, towards
  the local goal pushed forward along the robot→goal bearing, as Nav2 does.
* RotateToGoal (32, slowing factor 5): inside the xy goal tolerance (latched), while the
  robot is faster than ``trans_stopped_velocity`` rollouts must be slower than now and
  score slowing_factor·v² + yaw error; once slow, any translation is illegal and the score
  is the yaw error of the last pose. ``goal_critics`` says what the other critics do in
  this phase. ``"nav2"`` keeps every critic in the sum, as Nav2's DWB does (its
  RotateToGoalCritic only adds its own score and makes translations illegal; PathAlign
  zeroes its scale only within ``path_align_forward_point`` of the goal; GoalAlign,
  PathDist and GoalDist never do), so while the robot turns in place GoalAlign (and
  PathAlign beyond 0.1 m) pull its nose towards the goal bearing. At the study's scales
  that pull, 20 per cell on a point 0.1 m ahead (up to ≈ 40 per radian), outweighs
  RotateToGoal's 32 per radian of yaw error, and a robot whose goal yaw differs from the
  bearing by much comes to rest short of the yaw tolerance: 0 of 10 PDDL+DWB approach
  trials succeeded; with Nav2's recovery behaviours too (the skill's ``recoveries``) 2 of 5
  (τ 112 and 165 s, the others hit the 300 s limit); with Nav2's integer Manhattan cell
  distances instead of ours, 5 of 6 navigations to a person still stalled. ``"rotate-only"`` (default, a named
  deviation from Nav2) switches the path and goal critics off in this phase, so only the
  yaw error (and BaseObstacle) chooses the turn.
* Oscillation, two behaviours (``oscillation=``):

  - ``"nav2"`` (default), Nav2's OscillationCritic: after each command the x trend
    records v and, when |v| <= ``x_only_threshold``, the theta trend records w; a sign
    flip makes the previous sign illegal (for theta at any v) until the robot is
    ``oscillation_reset_dist`` from, or ``oscillation_reset_angle`` (raw yaw difference)
    away from, the pose of the flip; the reset forgets the signs too. Every critic,
    Oscillation and RotateToGoal's latches, is reset on each new global plan (Nav2's
    ``setPlan``): here, whenever ``compute_velocity`` gets a path object other than the
    previous call's (the skill replans at 2 Hz). With no legal rollout the critic is
    debriefed with a zero command, as Nav2 does.
  - ``"fixed"`` (ours, the behaviour before Nav2's became the default): the signs are
    kept when a flag clears and plans do not reset it; the theta flag only forbids
    in-place turns (|v| < ``x_only_threshold``); entering the in-place rotation of
    RotateToGoal clears the flags, and a flag that leaves the robot at rest short of the
    goal yaw with nothing better than (0, 0) is released (a stop from rest cannot
    oscillate). Without these two rules a turn direction forbidden while creeping up to
    the goal could forbid the only useful turn of a robot that never moves again.

  Measured (``benchmarks/bench_nav.py --oscillation 20``, 40 x 80): identical tau and
  success on the approach trials and on scenario 2's re-positioning; Nav2's per-plan
  reset clears the flags the fixes were written for before they can hold the robot.

Scoring (``scoring=``): ``"vectorised"`` (default) keeps the rollouts factored (pose =
p0 + v · f(w, t), see :class:`_Fan`), pre-checks each (w, t) pose segment against
inscribed cells with a summed-area table and looks up only the segments that touch one,
bounds the best total by the exact totals of the 32 samples cheapest in their obstacle and
goal critics alone (path critics are never negative), bounds the rest through their nearest
plan vertex (one float32 matrix product), and computes exact polyline distances only for
samples whose lower-bound total can still beat the best upper bound (about 1-2 % of them). ``"reference"`` is the straightforward computation
(every pose looked up, every distance exact); tests check that both choose the same
command on recorded closed-loop runs.

Differences from Nav2 worth knowing: rollouts hold the sampled velocity from t = 0 (Nav2
ramps to it within the first step; a few centimetres), and are discretised by time
(``time_granularity``), not by distance. With no admissible rollout the controller brakes
and reports ``BLOCKED`` (Nav2 throws NoLegalTrajectories).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..grid import INSCRIBED, UNKNOWN
from .base import CommonConfig, ControllerStatus, Limits, LocalController, brake
from .checkers import angle_diff
from .local_path import as_path, distance_near_vertex, distance_to_polyline, local_path, nearest_vertex

_TWO_PI = 2.0 * math.pi
OSCILLATION_MODES = ("nav2", "fixed")
GOAL_CRITICS = ("nav2", "rotate-only")
SCORING_MODES = ("vectorised", "reference")
STUDY_GRID = {"vx_samples": 40, "vtheta_samples": 80}  # the study's DWB velocity samples
FAST_GRID = {"vx_samples": 12, "vtheta_samples": 24}  # the default, ~3x cheaper per cycle
_CANDIDATES = 32  # samples whose exact totals bound the best one (pruning 1)
_BOUND_SLACK = 2e-3  # m: covers the float32 error of the nearest-vertex distances (~1e-6 m²)


def _dwb_limits() -> Limits:
    return Limits(max_vel_x=0.3, min_vel_x=0.0, max_vel_theta=1.5, acc_lim_x=3.0, acc_lim_theta=4.0)


@dataclass(slots=True)
class DWBConfig(CommonConfig):
    """DWB settings. Sample counts: the study used 40 × 80 with sim_time 2.9 s
    (:data:`STUDY_GRID`; 40 × 81 = 3240 rollouts of 15 poses, about 0.5 ms per cycle with
    the vectorised scoring on this machine); the default here is the faster 12 × 24
    (:data:`FAST_GRID`, 300 rollouts, about 0.3 ms). ``oscillation`` and ``scoring``: see
    the module docstring."""

    limits: Limits = field(default_factory=_dwb_limits)
    vx_samples: int = 12
    vtheta_samples: int = 24
    sim_time: float = 2.9
    time_granularity: float = 0.2
    local_path_length: float = 1.5
    path_spacing: float = 0.05
    path_align_forward_point: float = 0.1
    goal_align_forward_point: float = 0.1
    base_obstacle_scale: float = 1.0
    obstacle_sum_scores: bool = False
    path_dist_scale: float = 260.0
    path_align_scale: float = 260.0
    goal_dist_scale: float = 20.0
    goal_align_scale: float = 20.0
    rotate_to_goal_scale: float = 32.0
    slowing_factor: float = 5.0
    oscillation_reset_dist: float = 0.05
    oscillation_reset_angle: float = 0.2
    x_only_threshold: float = 0.05
    trans_stopped_velocity: float = 0.25
    oscillation: str = "nav2"
    scoring: str = "vectorised"
    goal_critics: str = "rotate-only"  # or "nav2" (Nav2's sum): see the module docstring


def _window_samples(v0: float, lo: float, hi: float, acc: float, dt: float, count: int) -> np.ndarray:
    """``count`` evenly spaced values over [v0 - acc·dt, v0 + acc·dt] ∩ [lo, hi], plus 0
    when zero is reachable (so stopping and turning in place are always candidates)."""
    a = max(lo, v0 - acc * dt)
    b = min(hi, v0 + acc * dt)
    if b < a:  # current velocity outside the limits: the window collapses onto the limit
        a = b = min(max(v0, lo), hi)
    vals = np.linspace(a, b, max(1, int(count))) if b > a else np.array([a])
    if a <= 0.0 <= b and not np.any(vals == 0.0):
        vals = np.sort(np.append(vals, 0.0))
    return vals


class _Oscillation:
    """Our Oscillation critic (``oscillation="fixed"``): signs of the previous commands.

    Differs from Nav2's (:class:`_Nav2Oscillation`) in three ways: a cleared flag keeps
    the command history (Nav2 forgets the signs too), the turn-direction flag only
    forbids samples that turn in place (|v| < ``x_only_threshold``; Nav2 forbids the
    turn direction at any speed), and the controller clears it on entering the in-place
    rotation and releases it at rest (see :class:`DWBController`).
    """

    __slots__ = ("last_x", "last_w", "forbid_x", "forbid_w", "anchor")

    def __init__(self) -> None:
        self.last_x = 0.0
        self.last_w = 0.0
        self.forbid_x = 0.0
        self.forbid_w = 0.0
        self.anchor: tuple[float, float, float] | None = None

    @property
    def flagged(self) -> bool:
        return bool(self.forbid_x or self.forbid_w)

    def reset_flags(self) -> None:
        """Lift both restrictions (the command history is kept)."""
        self.forbid_x = self.forbid_w = 0.0
        self.anchor = None

    reset = reset_flags

    def illegal(self, v: np.ndarray, w: np.ndarray, x_only: float) -> np.ndarray:
        bad = np.zeros(v.shape, dtype=bool)
        if self.forbid_x:
            bad |= np.sign(v) == self.forbid_x
        if self.forbid_w:
            bad |= (np.abs(v) < x_only) & (np.sign(w) == self.forbid_w)
        return bad

    def update(self, pose, v: float, w: float, cfg: DWBConfig) -> None:
        if self.anchor is not None and (
            math.hypot(pose[0] - self.anchor[0], pose[1] - self.anchor[1]) > cfg.oscillation_reset_dist
            or abs(angle_diff(pose[2], self.anchor[2])) > cfg.oscillation_reset_angle
        ):
            self.forbid_x = self.forbid_w = 0.0
            self.anchor = None
        sx = math.copysign(1.0, v) if abs(v) > 1e-9 else 0.0
        sw = math.copysign(1.0, w) if abs(w) > 1e-9 else 0.0
        if sx and self.last_x and sx != self.last_x:
            self.forbid_x, self.anchor = self.last_x, pose
        if abs(v) < cfg.x_only_threshold and sw and self.last_w and sw != self.last_w:
            self.forbid_w, self.anchor = self.last_w, pose
        if sx:
            self.last_x = sx
        if sw and abs(v) < cfg.x_only_threshold:
            self.last_w = sw


class _Trend:
    """One axis of Nav2's OscillationCritic::CommandTrend: the last sign and two flags."""

    __slots__ = ("sign", "positive_only", "negative_only")

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.sign = 0
        self.positive_only = False
        self.negative_only = False

    def update(self, velocity: float) -> bool:
        """Record a command; True when it flipped the sign (a flag was set)."""
        flag = False
        if velocity < 0.0:
            if self.sign > 0:
                self.negative_only = flag = True
            self.sign = -1
        elif velocity > 0.0:
            if self.sign < 0:
                self.positive_only = flag = True
            self.sign = 1
        return flag

    @property
    def flipped(self) -> bool:
        return self.positive_only or self.negative_only

    def illegal(self, velocity: np.ndarray) -> np.ndarray | None:
        if self.positive_only and self.negative_only:
            return velocity != 0.0
        if self.positive_only:
            return velocity < 0.0
        if self.negative_only:
            return velocity > 0.0
        return None


class _Nav2Oscillation:
    """Nav2's OscillationCritic (dwb_critics/oscillation.cpp), ``oscillation="nav2"``.

    After each command (``debrief``): the x trend always records v, the theta trend
    records w only when |v| <= ``x_only_threshold``; a sign flip sets a flag (the old
    sign becomes illegal) and anchors the pose. Once the robot is more than
    ``oscillation_reset_dist`` from the anchor or its yaw differs by more than
    ``oscillation_reset_angle`` (Nav2 compares the raw yaw values, unwrapped), both
    trends are reset, signs included. A flagged theta sign is illegal at any v. The DWB
    controller also resets the critic on every new global plan (Nav2's ``setPlan``).
    """

    __slots__ = ("x", "w", "anchor")

    def __init__(self) -> None:
        self.x = _Trend()
        self.w = _Trend()
        self.anchor: tuple[float, float, float] | None = None

    @property
    def flagged(self) -> bool:
        return self.x.flipped or self.w.flipped

    def reset(self) -> None:
        self.x.reset()
        self.w.reset()

    def illegal(self, v: np.ndarray, w: np.ndarray, x_only: float) -> np.ndarray:
        bad = np.zeros(v.shape, dtype=bool)
        for trend, vel in ((self.x, v), (self.w, w)):
            mask = trend.illegal(vel)
            if mask is not None:
                bad |= mask
        return bad

    def update(self, pose, v: float, w: float, cfg: DWBConfig) -> None:
        flag = self.x.update(v)
        if abs(v) <= cfg.x_only_threshold:
            flag |= self.w.update(w)
        if flag:
            self.anchor = pose
        if self.flagged and self.anchor is not None:
            dx, dy = pose[0] - self.anchor[0], pose[1] - self.anchor[1]
            if (
                dx * dx + dy * dy > cfg.oscillation_reset_dist**2
                or abs(pose[2] - self.anchor[2]) > cfg.oscillation_reset_angle
            ):
                self.reset()


class _Fan:
    """The rollouts of one cycle, kept factored: pose (i, j, k) = p0 + v_i · (A, B)[j, k].

    For a constant (v, w) arc the heading th = th0 + w t depends on w only and the
    position offset is v times a function of (w, t), so the (W, K) arrays A, B and th
    (one sin/cos per angular sample and time) describe all V × W × K poses. Obstacle
    checks exploit it: the poses of one (w, t) lie on a segment as v varies, whose cell
    bounding box is tested against inscribed cells with a summed-area table; only
    segments that touch one are looked up pose by pose.
    """

    __slots__ = ("x0", "y0", "vs", "ws", "th", "a", "b")

    def __init__(self, pose, vs: np.ndarray, ws: np.ndarray, t: np.ndarray) -> None:
        x0, y0, th0 = pose
        w_safe = np.where(np.abs(ws) < 1e-6, 1e-6, ws)
        th = th0 + w_safe[:, None] * t[None, :]
        inv_w = (1.0 / w_safe)[:, None]
        self.a = (np.sin(th) - math.sin(th0)) * inv_w
        self.b = (math.cos(th0) - np.cos(th)) * inv_w
        self.x0, self.y0, self.vs, self.ws, self.th = x0, y0, vs, ws, th

    def trajectory(self, index: int) -> np.ndarray:
        i, j = divmod(index, len(self.ws))
        v = self.vs[i]
        return np.column_stack([self.x0 + v * self.a[j], self.y0 + v * self.b[j], self.th[j]])

    def obstacles(self, costmap) -> tuple[np.ndarray, np.ndarray]:
        """(illegal, last-pose cost) per sample, flat in (v, w) order; off-map = unknown."""
        vs = self.vs
        data = costmap.data
        rows, cols = data.shape
        inv = 1.0 / costmap.resolution
        ox, oy = costmap.origin_x, costmap.origin_y
        va, vb = vs[0], vs[-1]
        xa, xb = self.x0 + va * self.a, self.x0 + vb * self.a
        ya, yb = self.y0 + va * self.b, self.y0 + vb * self.b
        c_lo = np.floor((np.minimum(xa, xb) - ox) * inv).astype(np.intp)
        c_hi = np.floor((np.maximum(xa, xb) - ox) * inv).astype(np.intp)
        r_lo = np.floor((np.minimum(ya, yb) - oy) * inv).astype(np.intp)
        r_hi = np.floor((np.maximum(ya, yb) - oy) * inv).astype(np.intp)
        unclean = (c_lo < 0) | (r_lo < 0) | (c_hi >= cols) | (r_hi >= rows)
        c0, c1 = max(int(c_lo.min()), 0), min(int(c_hi.max()), cols - 1)
        r0, r1 = max(int(r_lo.min()), 0), min(int(r_hi.max()), rows - 1)
        if c0 <= c1 and r0 <= r1:
            mask = data[r0 : r1 + 1, c0 : c1 + 1] >= INSCRIBED
            if mask.any():
                h, w = mask.shape
                sat = np.zeros((h + 1, w + 1), dtype=np.int32)
                np.cumsum(np.cumsum(mask, axis=0, dtype=np.int32), axis=1, out=sat[1:, 1:])
                rl = np.minimum(np.maximum(r_lo - r0, 0), h - 1)
                rh = np.minimum(np.maximum(r_hi - r0, 0), h - 1) + 1
                cl = np.minimum(np.maximum(c_lo - c0, 0), w - 1)
                ch = np.minimum(np.maximum(c_hi - c0, 0), w - 1) + 1
                unclean |= (sat[rh, ch] - sat[rl, ch] - sat[rh, cl] + sat[rl, cl]) > 0
        n_v, n_w = len(vs), len(self.ws)
        illegal = np.zeros((n_v, n_w), dtype=bool)
        jj, kk = np.nonzero(unclean)
        if len(jj):
            cost = self._lookup(data, ox, oy, inv, vs[:, None] * self.a[jj, kk], vs[:, None] * self.b[jj, kk])
            bad = cost >= INSCRIBED
            starts = np.flatnonzero(np.concatenate(([True], jj[1:] != jj[:-1])))
            illegal[:, jj[starts]] = np.logical_or.reduceat(bad, starts, axis=1)
        last = self._lookup(data, ox, oy, inv, vs[:, None] * self.a[:, -1], vs[:, None] * self.b[:, -1])
        return illegal.ravel(), last.ravel().astype(np.float64)

    def _lookup(self, data, ox, oy, inv, dx, dy) -> np.ndarray:
        rows, cols = data.shape
        col = np.floor((self.x0 + dx - ox) * inv).astype(np.intp)
        row = np.floor((self.y0 + dy - oy) * inv).astype(np.intp)
        inside = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
        cost = data[np.minimum(np.maximum(row, 0), rows - 1), np.minimum(np.maximum(col, 0), cols - 1)]
        if not inside.all():
            cost = np.where(inside, cost, UNKNOWN)
        return cost

    def last_poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        vs = self.vs[:, None]
        lx = (self.x0 + vs * self.a[:, -1]).ravel()
        ly = (self.y0 + vs * self.b[:, -1]).ravel()
        return lx, ly, np.tile(self.th[:, -1], len(self.vs))


class _Full:
    """The straightforward rollouts (``scoring="reference"``): every pose materialised."""

    __slots__ = ("xs", "ys", "ths")

    def __init__(self, xs, ys, ths) -> None:
        self.xs, self.ys, self.ths = xs, ys, ths

    def trajectory(self, index: int) -> np.ndarray:
        return np.column_stack([self.xs[index], self.ys[index], self.ths[index]])

    def obstacles(self, costmap, sum_scores: bool) -> tuple[np.ndarray, np.ndarray]:
        res = costmap.resolution
        inv = 1.0 / res
        col = np.floor((self.xs - costmap.origin_x) * inv).astype(np.intp)
        row = np.floor((self.ys - costmap.origin_y) * inv).astype(np.intp)
        rows, cols = costmap.data.shape
        inside = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
        cost = costmap.data[
            np.minimum(np.maximum(row, 0), rows - 1), np.minimum(np.maximum(col, 0), cols - 1)
        ]
        cost = np.where(inside, cost, UNKNOWN)
        illegal = (cost >= INSCRIBED).any(axis=1)
        if sum_scores:
            return illegal, cost.sum(axis=1, dtype=np.float64)
        return illegal, cost[:, -1].astype(np.float64)

    def last_poses(self):
        return self.xs[:, -1], self.ys[:, -1], self.ths[:, -1]


class DWBController(LocalController):
    """Dynamic-window controller; see the module docstring for the critics."""

    name = "dwb"

    def __init__(self, config: DWBConfig | None = None) -> None:
        super().__init__(config or DWBConfig())
        cfg = self.config
        from plansys.errors import check_choice

        check_choice("DWB oscillation behaviour", cfg.oscillation, OSCILLATION_MODES)
        check_choice("DWB goal-phase critics", cfg.goal_critics, GOAL_CRITICS)
        check_choice("DWB scoring", cfg.scoring, SCORING_MODES)
        steps = max(1, int(math.ceil(cfg.sim_time / cfg.time_granularity - 1e-9)))
        self._t = np.linspace(cfg.sim_time / steps, cfg.sim_time, steps)
        # how often each oscillation rule acted since construction (the benchmark reports it):
        # plan_reset: a new plan cleared a set flag (nav2); rotation_reset / release: our fixes
        self.oscillation_events = {"plan_reset": 0, "rotation_reset": 0, "release": 0}
        self._reset_state()

    def _new_oscillation(self):
        return _Nav2Oscillation() if self.config.oscillation == "nav2" else _Oscillation()

    def _reset_state(self) -> None:
        self._osc = self._new_oscillation()
        self._rotating = False
        self._plan = None
        self.last_trajectory: np.ndarray | None = None  # (K, 3) rollout of the chosen sample
        self.last_scores: dict[str, float] = {}

    # -- rollouts ---------------------------------------------------------------------
    def rollout(self, pose, v: np.ndarray, w: np.ndarray):
        """Poses of constant-(v, w) arcs at the sample times: three (S, K) arrays.

        Closed form x = x0 + v/w·(sin(θ0 + wt) − sin θ0), with |w| floored at 1e-6 so
        straight lines need no branch (errors below a micrometre and 3e-6 rad).
        """
        x0, y0, th0 = pose
        w_safe = np.where(np.abs(w) < 1e-6, 1e-6, w)
        th = th0 + w_safe[:, None] * self._t[None, :]
        k = (v / w_safe)[:, None]
        return (x0 + k * (np.sin(th) - math.sin(th0)), y0 - k * (np.cos(th) - math.cos(th0)), th)

    def _goal_critics(self, pose, plan, lx, ly, c, s, inv):
        """GoalDist and GoalAlign (cells) of the last poses."""
        cfg: DWBConfig = self.config
        fg = cfg.goal_align_forward_point
        gx, gy = plan[-1, 0], plan[-1, 1]
        gdist = np.hypot(lx - gx, ly - gy) * inv
        # GoalAlign's target: the local goal pushed forward along the robot->goal line.
        bearing = math.atan2(gy - pose[1], gx - pose[0])
        tx, ty = gx + fg * math.cos(bearing), gy + fg * math.sin(bearing)
        galign = np.hypot(lx + fg * c - tx, ly + fg * s - ty) * inv
        return gdist, galign

    def _total(self, obst, pdist, palign, gdist, galign):
        cfg: DWBConfig = self.config
        return cfg.base_obstacle_scale * obst + (
            cfg.path_dist_scale * pdist
            + cfg.path_align_scale * palign
            + cfg.goal_dist_scale * gdist
            + cfg.goal_align_scale * galign
        )

    def _path_scores(self, pose, goal, plan, lx, ly, lth, obstacle, res):
        """The straightforward critics: every sample's polyline distances, directly."""
        cfg: DWBConfig = self.config
        inv = 1.0 / res
        c, s = np.cos(lth), np.sin(lth)
        fp = cfg.path_align_forward_point
        n = len(lx)
        if math.hypot(pose[0] - goal[0], pose[1] - goal[1]) > fp:  # PathAlign on
            qx, qy = np.concatenate([lx, lx + fp * c]), np.concatenate([ly, ly + fp * s])
            both = distance_to_polyline(plan, qx, qy) * inv
            pdist, palign = both[:n], both[n:] * (res * 0.5)
        else:
            pdist = distance_to_polyline(plan, lx, ly) * inv
            palign = np.zeros_like(pdist)
        gdist, galign = self._goal_critics(pose, plan, lx, ly, c, s, inv)
        scores = {"BaseObstacle": obstacle, "PathDist": pdist, "PathAlign": palign}
        scores.update(GoalDist=gdist, GoalAlign=galign)
        return self._total(obstacle, pdist, palign, gdist, galign), scores

    def _path_scores_bounded(self, pose, goal, plan, lx, ly, lth, obstacle, idx, res):
        """The same critics, with the polyline distances only where they can matter.

        Two exact prunings, both keeping every sample that could be the cheapest:

        1. The path critics are never negative, so obstacle + GoalDist + GoalAlign is a
           lower bound of a sample's total. The exact totals of the few samples with the
           smallest such bound give an upper bound of the best total; samples whose lower
           bound exceeds it are dropped (typically ~95 %).
        2. For the rest, the nearest plan vertex (one matrix product) bounds each polyline
           distance: d_vertex - h/2 <= distance <= d_vertex, h the longest plan segment
           (any point of a segment is within h/2 of one of its ends); samples whose
           lower-bound total exceeds the smallest upper-bound total are dropped.

        The survivors get the exact distances, so the chosen sample is the one the full
        computation would choose. Returns (sample indices kept, their totals, their scores).
        """
        cfg: DWBConfig = self.config
        inv = 1.0 / res
        c, s = np.cos(lth), np.sin(lth)
        fp = cfg.path_align_forward_point
        align = math.hypot(pose[0] - goal[0], pose[1] - goal[1]) > fp
        gdist, galign = self._goal_critics(pose, plan, lx, ly, c, s, inv)
        half = 0.5 * float(np.hypot(*np.diff(plan, axis=0).T).max()) if len(plan) > 1 else 0.0

        def queries(sel):
            if align:
                return (
                    np.concatenate([lx[sel], lx[sel] + fp * c[sel]]),
                    np.concatenate([ly[sel], ly[sel] + fp * s[sel]]),
                )
            return lx[sel], ly[sel]

        def exact(sel, vertex, qx, qy):
            m = len(sel)
            d = distance_near_vertex(plan, vertex, qx, qy, pose[0], pose[1]) * inv
            if align:
                return d[:m], d[m:] * (res * 0.5)
            return d, np.zeros_like(d)

        n = len(lx)
        sub = np.arange(n)
        if n > 4 * _CANDIDATES:  # pruning 1
            floor = self._total(obstacle, 0.0, 0.0, gdist, galign)
            cand = np.argpartition(floor, _CANDIDATES)[:_CANDIDATES]
            qx, qy = queries(cand)
            vertex, _ = nearest_vertex(plan, qx, qy, pose[0], pose[1])
            pd, pa = exact(cand, vertex, qx, qy)
            bound = float(self._total(obstacle[cand], pd, pa, gdist[cand], galign[cand]).min())
            sub = np.flatnonzero(floor <= bound + 1e-9 * max(1.0, abs(bound)))
        qx, qy = queries(sub)  # pruning 2
        vertex, d2 = nearest_vertex(plan, qx, qy, pose[0], pose[1])
        dv = np.sqrt(np.maximum(d2, 0.0))
        upper = (dv + _BOUND_SLACK) * inv
        lower = np.maximum(dv - (half + _BOUND_SLACK), 0.0) * inv
        m = len(sub)
        o, g, a = obstacle[sub], gdist[sub], galign[sub]
        if align:
            scale = res * 0.5
            ub = self._total(o, upper[:m], upper[m:] * scale, g, a)
            lb = self._total(o, lower[:m], lower[m:] * scale, g, a)
        else:
            ub = self._total(o, upper, 0.0, g, a)
            lb = self._total(o, lower, 0.0, g, a)
        if m:
            best_ub = float(ub.min())
            keep = np.flatnonzero(lb <= best_ub + 1e-9 * max(1.0, abs(best_ub)))
        else:
            keep = np.zeros(0, dtype=np.intp)
        which = np.concatenate([keep, keep + m]) if align else keep
        pdist, palign = exact(keep, vertex[which], qx[which], qy[which])
        chosen = sub[keep]
        obst, gdist, galign = obstacle[chosen], gdist[chosen], galign[chosen]
        scores = {"BaseObstacle": obst, "PathDist": pdist, "PathAlign": palign}
        scores.update(GoalDist=gdist, GoalAlign=galign)
        return idx[chosen], self._total(obst, pdist, palign, gdist, galign), scores

    def _goal_phase(self, pose, goal, plan, last, obstacle, rot, illegal, res):
        """Totals inside the goal tolerance: (totals with inf where illegal, scores, idx).

        ``goal_critics="nav2"``: every critic stays in the sum, as in Nav2's DWB (computed
        for the legal rollouts only, with the straightforward scorer: in-place turns leave
        ~80); ``"rotate-only"``: BaseObstacle and RotateToGoal alone (our earlier rule).
        """
        cfg: DWBConfig = self.config
        if cfg.goal_critics != "nav2":
            total = cfg.base_obstacle_scale * obstacle + cfg.rotate_to_goal_scale * rot
            return np.where(illegal, np.inf, total), {"BaseObstacle": obstacle, "RotateToGoal": rot}, None
        idx = np.flatnonzero(~illegal)
        masked = np.full(len(illegal), np.inf)
        if not len(idx):
            return masked, {}, idx
        lx, ly, lth = (a[idx] for a in last)
        part, scores = self._path_scores(pose, goal, plan, lx, ly, lth, obstacle[idx], res)
        masked[idx] = part + cfg.rotate_to_goal_scale * rot[idx]
        scores["RotateToGoal"] = rot[idx]
        return masked, scores, idx

    def _command(self, pose, velocity, path, goal, costmap, dt, at_goal):
        cfg: DWBConfig = self.config
        lim = cfg.limits
        v0, w0 = velocity
        nav2 = cfg.oscillation == "nav2"
        if path is not self._plan:  # a new global plan (Nav2: setPlan resets every critic)
            self._plan = path
            if nav2:
                self.oscillation_events["plan_reset"] += self._osc.flagged
                self._osc.reset()
                self._rotating = False
        vs = _window_samples(v0, lim.min_vel_x, lim.max_vel_x, lim.acc_lim_x, dt, cfg.vx_samples)
        ws = _window_samples(
            w0, -lim.max_vel_theta, lim.max_vel_theta, lim.acc_lim_theta, dt, cfg.vtheta_samples
        )
        n_w = len(ws)
        v = np.repeat(vs, n_w)
        w = np.tile(ws, len(vs))
        vectorised = cfg.scoring == "vectorised" and not cfg.obstacle_sum_scores
        if vectorised:
            rollouts = _Fan(pose, vs, ws, self._t)
            base_illegal, obstacle = rollouts.obstacles(costmap)
        else:
            rollouts = _Full(*self.rollout(pose, v, w))
            base_illegal, obstacle = rollouts.obstacles(costmap, cfg.obstacle_sum_scores)
        lx, ly, lth = rollouts.last_poses()
        illegal = base_illegal | self._osc.illegal(v, w, cfg.x_only_threshold)
        res = costmap.resolution

        idx = None  # the samples the critic arrays describe (None: all of them)
        plan = local_path(as_path(path, goal), pose[0], pose[1], cfg.local_path_length, cfg.path_spacing)
        if at_goal:
            if not self._rotating and abs(v0) <= cfg.trans_stopped_velocity:
                self._rotating = True
                if not nav2:
                    # Our fix: a new manoeuvre forgets the turn direction the Oscillation
                    # critic forbade while creeping up to the goal. Kept, it could forbid
                    # the only useful turn, and a robot standing still never meets the
                    # flag's reset distance or angle.
                    self.oscillation_events["rotation_reset"] += self._osc.flagged
                    self._osc.reset_flags()
                    illegal = base_illegal.copy()
            yaw_err = np.abs((lth - goal[2] + math.pi) % _TWO_PI - math.pi)
            if self._rotating:
                illegal |= np.abs(v) > 1e-9
                rot = yaw_err
            else:
                illegal |= (v * v >= v0 * v0) & (v > 0.0)
                rot = cfg.slowing_factor * v * v + yaw_err
            masked, scores, idx = self._goal_phase(
                pose, goal, plan, (lx, ly, lth), obstacle, rot, illegal, res
            )
        else:
            self._rotating = False
            if vectorised:
                idx = np.flatnonzero(~illegal)
                idx, part, scores = self._path_scores_bounded(
                    pose, goal, plan, lx[idx], ly[idx], lth[idx], obstacle[idx], idx, res
                )
            else:
                part, scores = self._path_scores(pose, goal, plan, lx, ly, lth, obstacle, res)
            if idx is None:
                masked = np.where(illegal, np.inf, part)
            else:
                masked = np.full(len(v), np.inf)
                masked[idx] = part

        best = int(np.argmin(masked))
        if (
            not nav2
            and self._rotating
            and at_goal
            and v[best] == 0.0
            and w[best] == 0.0
            and abs(v0) < 1e-6
            and abs(w0) < 1e-6
            and abs(angle_diff(pose[2], goal[2])) > cfg.yaw_goal_tolerance
            and self._osc.flagged
        ):
            # Our fix: standing still short of the goal yaw only because the Oscillation
            # critic forbids the useful turn; a stop from rest cannot oscillate, release.
            self.oscillation_events["release"] += 1
            self._osc.reset_flags()
            illegal = base_illegal | (np.abs(v) > 1e-9)
            masked, scores, idx = self._goal_phase(
                pose, goal, plan, (lx, ly, lth), obstacle, rot, illegal, res
            )
            best = int(np.argmin(masked))
        if not math.isfinite(float(masked[best])):
            self.last_trajectory = None
            self.last_scores = {}
            vb, wb = brake(velocity, lim, dt)
            # Nav2 debriefs the critics with an empty (zero) command when nothing is legal
            self._osc.update(pose, *((0.0, 0.0) if nav2 else (vb, wb)), cfg)
            return vb, wb, ControllerStatus.BLOCKED
        vb, wb = float(v[best]), float(w[best])
        self.last_trajectory = rollouts.trajectory(best)
        pos = best if idx is None else int(np.searchsorted(idx, best))
        self.last_scores = {k: float(arr[pos]) for k, arr in scores.items()}
        self._osc.update(pose, vb, wb, cfg)
        status = ControllerStatus.ROTATING_TO_GOAL if at_goal else ControllerStatus.FOLLOWING
        return vb, wb, status
