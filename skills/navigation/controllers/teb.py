"""TEB: a timed elastic band (teb_local_planner's objectives), optimised by Levenberg–Marquardt.

The band is poses (x, y, θ) from the robot to a local target on the global plan
(``lookahead`` metres ahead, or the goal) with a time gap ΔT between consecutive poses,
optimised jointly as one least-squares problem with teb_local_planner's objectives and
default weights: time optimality (Σ ΔT²); velocity and acceleration limits as one-sided
penalties from ``penalty_epsilon`` inside them; non-holonomic kinematics (consecutive poses
on a common arc); obstacles (every free pose ``min_obstacle_dist`` + ``obstacle_margin`` from
the nearest lethal cell: like the original, non-lethal cost is invisible to TEB, which sees
people only through the global plan); via points every ``viapoint_separation`` along the
plan. Per cycle the band is warm-started, resized to keep ΔT near ``dt_ref``, improved by
``iterations`` LM steps (analytic Jacobian), and every ``explore_every`` cycles raced against
a band on the straight line to the target (a light homotopy exploration); the first
``feasibility_check_no_poses`` poses must be free (else brake, ``BLOCKED``). The command is
the first segment's (v, ω); inside the xy goal tolerance TEB turns in place to the goal yaw.
Why our own solver: the problem is small (about 70 unknowns) and solved every 0.1 s, where
scipy's general least squares costs far more per iteration (benchmarks/bench_controllers.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..grid import INSCRIBED, UNKNOWN
from .base import CommonConfig, ControllerStatus, Limits, LocalController, brake, rotate_in_place
from .checkers import angle_diff
from .local_path import as_path, local_path, path_heading
from .obstacle_field import ObstacleField


def _teb_limits() -> Limits:
    return Limits(max_vel_x=0.3, min_vel_x=0.0, max_vel_theta=1.0, acc_lim_x=2.0, acc_lim_theta=3.2)


@dataclass(slots=True)
class TEBConfig(CommonConfig):
    """TEB settings (names follow teb_local_planner where there is one)."""

    limits: Limits = field(default_factory=_teb_limits)
    lookahead: float = 1.5  # max_global_plan_lookahead_dist
    dt_ref: float = 0.3
    dt_hysteresis: float = 0.1
    min_samples: int = 3
    max_samples: int = 40
    iterations: int = 3  # LM iterations per control cycle (warm-started)
    init_iterations: int = 10  # LM iterations after (re-)initialising the band from the plan
    weight_optimaltime: float = 1.0
    weight_max_vel_x: float = 2.0
    weight_max_vel_theta: float = 1.0
    weight_acc_lim_x: float = 1.0
    weight_acc_lim_theta: float = 1.0
    weight_kinematics_nh: float = 1000.0
    weight_obstacle: float = 100.0
    weight_viapoint: float = 1.0
    viapoint_separation: float = 0.4
    min_obstacle_dist: float = 0.22
    obstacle_margin: float = 0.05
    penalty_epsilon: float = 0.1  # teb_local_planner default; offsets the soft bounds
    feasibility_check_no_poses: int = 4
    reinit_target_jump: float = 0.5
    # Alternative-homotopy lite: also try a band straight to the target when that line is
    # clear of lethal cells, and keep it if it is cheaper (TEB's parallel planning picks
    # the cheapest of several candidate bands the same way).
    explore_direct: bool = True
    explore_every: int = 5  # control cycles between two attempts
    explore_iterations: int = 6
    selection_hysteresis: float = 0.1  # a candidate must be this fraction cheaper
    path_spacing: float = 0.05
    # Warm start: re-time the first gap to the robot's new chord (see ``_warm_start``).
    # Measured on run_trial seeds 0-4: removes a 0.3/0.19/0.25 m/s speed sawtooth and
    # shortens tau by 11-14 %. On by default: the sawtooth was a bug, not a TEB trait.
    warm_start_retime: bool = True


class Band:
    """The elastic band: n + 1 poses (x, y, th arrays) and n time gaps (dt). Plain arrays."""

    __slots__ = ("x", "y", "th", "dt")

    def __init__(self, x: np.ndarray, y: np.ndarray, th: np.ndarray, dt: np.ndarray) -> None:
        self.x, self.y, self.th, self.dt = x, y, th, dt

    @property
    def segments(self) -> int:
        return len(self.dt)

    def poses(self) -> np.ndarray:
        return np.column_stack([self.x, self.y, self.th])


# OpenBLAS multi-threads a GEMM once m·n·k exceeds 4 · 65536; on a loaded 2-core machine
# that turned a 65 × 130 JᵀJ from 40 µs into 16 ms. Row chunks below the threshold keep
# every product single-threaded without touching process-wide BLAS settings.
_GEMM_SINGLE_THREAD = 4 * 65536


def _normal_equations(J: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """JᵀJ and Jᵀr, computed in single-threaded row chunks."""
    rows, cols = J.shape
    chunk = max(1, _GEMM_SINGLE_THREAD // max(1, cols * cols) - 1)
    A = J[:chunk].T @ J[:chunk]
    g = J[:chunk].T @ r[:chunk]
    for s in range(chunk, rows, chunk):
        Js = J[s : s + chunk]
        A += Js.T @ Js
        g += Js.T @ r[s : s + chunk]
    return A, g


def _unwrap_near(angle: float, ref: float) -> float:
    return ref + angle_diff(angle, ref)


class TEBController(LocalController):
    """Timed-elastic-band controller; see the module docstring."""

    name = "teb"
    config_class = TEBConfig

    def __init__(self, config: TEBConfig | None = None, **overrides) -> None:
        super().__init__(config, **overrides)
        self.field = ObstacleField()
        self.band: Band | None = None
        self._lambda = 1.0
        self._layouts: dict = {}
        self._cycle = 0
        self.last_trajectory: np.ndarray | None = None
        self.last_cost: float = float("nan")

    def _reset_state(self) -> None:
        self.band = None
        self._cycle = 0
        self._lambda = 1.0
        self.last_trajectory = None
        self.last_cost = float("nan")

    # -- band management --------------------------------------------------------------
    def _init_band(self, pose, plan: np.ndarray, target_yaw: float) -> Band:
        cfg: TEBConfig = self.config
        lim = cfg.limits
        ds = lim.max_vel_x * cfg.dt_ref
        seg = np.hypot(np.diff(plan[:, 0]), np.diff(plan[:, 1]))
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        length = float(cum[-1])
        n = int(min(max(cfg.min_samples, math.ceil(length / ds)), cfg.max_samples))
        s = np.linspace(0.0, length, n + 1)
        x = np.interp(s, cum, plan[:, 0])
        y = np.interp(s, cum, plan[:, 1])
        x[0], y[0] = pose[0], pose[1]
        heading = np.arctan2(np.diff(y), np.diff(x)) if length > 1e-9 else np.full(n, pose[2])
        # Interior headings: the mean of the adjacent segment directions, so every
        # segment starts close to the arc condition the kinematics term enforces.
        heading = np.unwrap(np.concatenate([[pose[2]], heading]))[1:]
        th = np.empty(n + 1)
        th[0] = pose[2]
        th[1:-1] = 0.5 * (heading[:-1] + heading[1:])
        th[-1] = target_yaw
        th = np.unwrap(th)
        step = np.hypot(np.diff(x), np.diff(y))
        dt = np.maximum(np.maximum(step / lim.max_vel_x, np.abs(np.diff(th)) / lim.max_vel_theta), 0.05)
        return Band(x, y, th, dt)

    def _warm_start(self, band: Band, pose, target, target_yaw: float) -> Band | None:
        """Move the previous band to the new robot pose and target, or None to re-init."""
        cfg: TEBConfig = self.config
        look = min(len(band.x) - 1, 6)
        d2 = (band.x[:look] - pose[0]) ** 2 + (band.y[:look] - pose[1]) ** 2
        k = int(np.argmin(d2)) if look > 0 else 0
        if math.sqrt(float(d2[k])) > 0.5 or len(band.x) - k < 2:
            return None
        x, y, th, dt = band.x[k:].copy(), band.y[k:].copy(), band.th[k:].copy(), band.dt[k:].copy()
        # The robot replaces pose k as the band's start: give the first gap the time its new
        # chord needs at the band's speed there. Left at pose k's full gap, the first
        # segment (whose v = chord / ΔT is the command) was slower the farther the robot
        # had got towards pose k+1, and the few warm-started LM steps did not undo it: a
        # 0.3 → 0.19 → 0.25 m/s sawtooth with the period of the band spacing.
        # (Before this fix the straight-line candidate of ``_try_direct`` won only on the
        # cost spikes the sawtooth caused, which made TEB look as if it cut corners.)
        if cfg.warm_start_retime and len(x) > 1:
            old = math.hypot(x[1] - x[0], y[1] - y[0])
            new = math.hypot(x[1] - pose[0], y[1] - pose[1])
            if old > 1e-6:
                dt[0] = max(dt[0] * new / old, 0.01)
        x[0], y[0] = pose[0], pose[1]
        th += 2.0 * math.pi * round((pose[2] - th[0]) / (2.0 * math.pi))
        th[0] = _unwrap_near(pose[2], th[1] if len(th) > 1 else th[0])
        jump = math.hypot(target[0] - x[-1], target[1] - y[-1])
        if jump > cfg.reinit_target_jump:
            return None
        ds = cfg.limits.max_vel_x * cfg.dt_ref
        if jump > ds and len(x) < cfg.max_samples:
            # The local target slid along the plan: extend the band towards it.
            extra = int(math.ceil(jump / ds))
            f = np.arange(1, extra + 1) / extra
            x = np.concatenate([x, x[-1] + f * (target[0] - x[-1])])
            y = np.concatenate([y, y[-1] + f * (target[1] - y[-1])])
            th = np.concatenate([th, np.full(extra, th[-1])])
            dt = np.concatenate([dt, np.full(extra, ds / cfg.limits.max_vel_x)])
        x[-1], y[-1] = target
        th[-1] = _unwrap_near(target_yaw, th[-2])
        return Band(x, y, th, dt)

    def _resize(self, band: Band) -> Band:
        """TEB's autoResize: split gaps above dt_ref + hysteresis, merge those below."""
        cfg: TEBConfig = self.config
        hi = cfg.dt_ref + cfg.dt_hysteresis
        lo = cfg.dt_ref - cfg.dt_hysteresis
        x, y, th, dt = list(band.x), list(band.y), list(band.th), list(band.dt)
        i = 0
        while i < len(dt):
            if dt[i] > hi and len(dt) < cfg.max_samples:
                half = 0.5 * dt[i]
                x.insert(i + 1, 0.5 * (x[i] + x[i + 1]))
                y.insert(i + 1, 0.5 * (y[i] + y[i + 1]))
                th.insert(i + 1, 0.5 * (th[i] + th[i + 1]))
                dt[i] = half
                dt.insert(i + 1, half)  # re-check the first half (a long gap may need more splits)
            elif dt[i] < lo and len(dt) > cfg.min_samples and i + 1 < len(dt):
                # remove pose i+1 (never the fixed end pose), merging its two gaps
                dt[i] += dt[i + 1]
                del x[i + 1], y[i + 1], th[i + 1], dt[i + 1]
                i += 1
            else:
                i += 1
        return Band(np.array(x), np.array(y), np.array(th), np.array(dt))

    # -- least squares ----------------------------------------------------------------
    def _layout(self, n: int, final: bool):
        """Index arrays and bound vectors for a band of ``n`` segments (cached: the
        structure changes only when the band is resized)."""
        key = (n, final)
        cached = self._layouts.get(key)
        if cached is not None:
            return cached
        cfg: TEBConfig = self.config
        lim = cfg.limits
        m = n - 1
        V = 3 * m + n
        idx = np.arange(n + 1)
        interior = (idx >= 1) & (idx <= n - 1)
        cx = np.where(interior, idx - 1, V)  # column V is a scratch column, dropped
        cy = np.where(interior, m + idx - 1, V)
        ct = np.where(interior, 2 * m + idx - 1, V)
        cT = 3 * m + np.arange(n)
        eps = cfg.penalty_epsilon
        amax, wamax, wmax = lim.acc_lim_x, lim.acc_lim_theta, lim.max_vel_theta
        ends = 2 if final else 1
        lo = np.concatenate(
            [
                np.full(n, lim.min_vel_x),
                np.full(n, -wmax),
                np.full(n - 1, -amax),
                np.full(n - 1, -wamax),
                np.tile([-amax, -wamax], ends),
            ]
        )
        hi = np.concatenate(
            [
                np.full(n, lim.max_vel_x),
                np.full(n, wmax),
                np.full(n - 1, amax),
                np.full(n - 1, wamax),
                np.tile([amax, wamax], ends),
            ]
        )
        sw = math.sqrt
        wb = np.concatenate(
            [
                np.full(n, sw(cfg.weight_max_vel_x)),
                np.full(n, sw(cfg.weight_max_vel_theta)),
                np.full(n - 1, sw(cfg.weight_acc_lim_x)),
                np.full(n - 1, sw(cfg.weight_acc_lim_theta)),
                np.tile([sw(cfg.weight_acc_lim_x), sw(cfg.weight_acc_lim_theta)], ends),
            ]
        )
        Jt = np.zeros((n, V + 1))
        Jt[np.arange(n), cT] = sw(cfg.weight_optimaltime)
        cached = (m, V, cx, cy, ct, cT, lo + eps, hi - eps, wb, Jt)
        self._layouts[key] = cached
        return cached

    def _residuals(self, band: Band, vel0, final: bool, vias: np.ndarray, want_jac: bool = True):
        """Residual vector and dense Jacobian over z = [x_1..x_{n-1}, y.., θ.., ΔT_0..ΔT_{n-1}]
        (None when not ``want_jac``).

        Rows: time, the bounded quantities (v, ω, a, α, start a/α, goal a/α) as one
        stack, kinematics, obstacles, via points.
        """
        r, jacobian = self._residuals_lazy(band, vel0, final, vias)
        return r, (jacobian() if want_jac else None)

    def _residuals_lazy(self, band: Band, vel0, final: bool, vias: np.ndarray):
        """The residual vector and a function computing the Jacobian from the same
        intermediate values (:meth:`_residuals`). Why: the LM loop needs a candidate's
        Jacobian only when it accepts the step."""
        cfg: TEBConfig = self.config
        X, Y, TH, T = band.x, band.y, band.th, band.dt
        n = len(T)
        m, V, cx, cy, ct, cT, lo, hi, wb, Jt = self._layout(n, final)
        sq = math.sqrt
        wk, wo, wvia = sq(cfg.weight_kinematics_nh), sq(cfg.weight_obstacle), sq(cfg.weight_viapoint)

        dx = X[1:] - X[:-1]
        dy = Y[1:] - Y[:-1]
        c = np.cos(TH)
        s = np.sin(TH)
        ci, si, c1, s1 = c[:-1], s[:-1], c[1:], s[1:]
        invT = 1.0 / T
        # TEB's velocity: chord length over ΔT, signed by the direction of travel
        # relative to the heading (the sign is treated as constant in the Jacobian).
        dist = np.sqrt(dx * dx + dy * dy + 1e-12)
        sign = np.where(dx * ci + dy * si < 0.0, -1.0, 1.0)
        v = sign * dist * invT
        w = (TH[1:] - TH[:-1]) * invT
        csum = ci + c1
        ssum = si + s1
        kin = csum * dy - ssum * dx
        tsum = T[:-1] + T[1:]
        g = 2.0 / tsum
        acc = g * (v[1:] - v[:-1])
        wacc = g * (w[1:] - w[:-1])
        ends = [(v[0] - vel0[0]) * invT[0], (w[0] - vel0[1]) * invT[0]]
        if final:
            ends += [-v[-1] * invT[-1], -w[-1] * invT[-1]]
        q = np.concatenate([v, w, acc, wacc, ends])
        rb = np.where(q > hi, q - hi, np.where(q < lo, q - lo, 0.0))

        px, py = X[1:-1], Y[1:-1]
        dmin = cfg.min_obstacle_dist + cfg.obstacle_margin
        d, ddx, ddy = self.field.distance(px, py)
        viol = d < dmin
        ro = np.where(viol, dmin - d, 0.0)
        parts_r = [Jt[0, cT[0]] * T, wb * rb, wk * kin, wo * ro]
        if len(vias) and m > 0:
            dd = (vias[:, 0][:, None] - px) ** 2 + (vias[:, 1][:, None] - py) ** 2
            near = np.argmin(dd, axis=1)
            parts_r += [wvia * (px[near] - vias[:, 0]), wvia * (py[near] - vias[:, 1])]
        else:
            near = None
        r = np.concatenate(parts_r)

        def jacobian() -> np.ndarray:
            k = 0 if near is None else len(near)
            rows, b0, b1, put_vw, put_acc, put_rest = self._scatter(n, final, len(ends), k)
            W = V + 1
            Jfull = np.zeros((rows, W))  # one block per row group, filled in place (see _scatter)
            flat = Jfull.reshape(-1)
            Jfull[:n] = Jt
            ux = sign * dx / dist * invT
            uy = sign * dy / dist * invT
            flat[put_vw] = np.concatenate([-ux, ux, -uy, uy, -v * invT, -invT, invT, -w * invT])
            Jv, Jw = Jfull[n : 2 * n], Jfull[2 * n : 3 * n]
            Jacc = Jfull[3 * n : 4 * n - 1]
            Jwacc = Jfull[4 * n - 1 : 5 * n - 2]
            np.subtract(Jv[1:], Jv[:-1], out=Jacc)
            np.multiply(g[:, None], Jacc, out=Jacc)
            np.subtract(Jw[1:], Jw[:-1], out=Jwacc)
            np.multiply(g[:, None], Jwacc, out=Jwacc)
            a_t, w_t = acc / tsum, wacc / tsum
            flat[put_acc] -= np.concatenate([a_t, a_t, w_t, w_t])
            Jend = Jfull[5 * n - 2 : b1]
            Jend[0] = Jv[0] * invT[0]
            Jend[0, cT[0]] -= ends[0] * invT[0]
            Jend[1] = Jw[0] * invT[0]
            Jend[1, cT[0]] -= ends[1] * invT[0]
            if final:
                Jend[2] = -Jv[-1] * invT[-1]
                Jend[2, cT[-1]] -= ends[2] * invT[-1]
                Jend[3] = -Jw[-1] * invT[-1]
                Jend[3, cT[-1]] -= ends[3] * invT[-1]
            Jfull[b0:b1] *= (wb * (rb != 0.0))[:, None]
            rest = [
                wk * ssum,
                -wk * ssum,
                -wk * csum,
                wk * csum,
                -wk * (si * dy + ci * dx),
                -wk * (s1 * dy + c1 * dx),
                np.where(viol, -wo * ddx, 0.0),
                np.where(viol, -wo * ddy, 0.0),
            ]
            flat[put_rest] = np.concatenate(rest)
            if k:
                via0 = (rows - 2 * k) * W
                rk = np.arange(k) * W
                flat[via0 + rk + cx[1:-1][near]] = wvia
                flat[via0 + k * W + rk + cy[1:-1][near]] = wvia
            return Jfull[:, :V]

        return r, jacobian

    def _scatter(self, n: int, final: bool, n_ends: int, k: int):
        """Row count, the bounded rows' span and the flat positions of the Jacobian's
        sparse entries for a band of ``n`` segments with ``k`` via points (cached).

        Row groups, in order: time (n), v (n), ω (n), a (n − 1), α (n − 1), start/goal
        a/α (``n_ends``), kinematics (n), obstacles (n − 1), via points (2k); one scratch
        column (``V``) takes the entries of the fixed end poses and is dropped. Why flat
        positions: one scatter per group instead of one per entry kind (same values, same
        places, same layout as assembling the blocks one by one).
        """
        key = ("scatter", n, final, n_ends, k)
        cached = self._layouts.get(key)
        if cached is not None:
            return cached
        m, V, cx, cy, ct, cT, *_ = self._layout(n, final)
        W = V + 1
        seg = np.arange(n)
        ra = np.arange(n - 1)
        rv, rw = (n + seg) * W, (2 * n + seg) * W
        put_vw = np.concatenate(
            [
                rv + cx[:-1],
                rv + cx[1:],
                rv + cy[:-1],
                rv + cy[1:],
                rv + cT,
                rw + ct[:-1],
                rw + ct[1:],
                rw + cT,
            ]
        )
        racc, rwacc = (3 * n + ra) * W, (4 * n - 1 + ra) * W
        put_acc = np.concatenate([racc + cT[:-1], racc + cT[1:], rwacc + cT[:-1], rwacc + cT[1:]])
        b0, b1 = n, 5 * n - 2 + n_ends
        rk = (b1 + seg) * W
        ro = (b1 + n + np.arange(m)) * W
        put_rest = np.concatenate(
            [
                rk + cx[:-1],
                rk + cx[1:],
                rk + cy[:-1],
                rk + cy[1:],
                rk + ct[:-1],
                rk + ct[1:],
                ro + cx[1:-1],
                ro + cy[1:-1],
            ]
        )
        cached = (b1 + n + m + 2 * k, b0, b1, put_vw, put_acc, put_rest)
        self._layouts[key] = cached
        return cached

    @staticmethod
    def _apply(band: Band, z: np.ndarray) -> Band:
        n = len(band.dt)
        m = n - 1
        x = band.x.copy()
        y = band.y.copy()
        th = band.th.copy()
        x[1:-1] = z[:m]
        y[1:-1] = z[m : 2 * m]
        th[1:-1] = z[2 * m : 3 * m]
        dt = np.maximum(z[3 * m :], 0.01)
        return Band(x, y, th, dt)

    @staticmethod
    def _vector(band: Band) -> np.ndarray:
        return np.concatenate([band.x[1:-1], band.y[1:-1], band.th[1:-1], band.dt])

    @staticmethod
    def _step(band: Band, step: np.ndarray) -> Band:
        """``_apply(band, _vector(band) + step)`` without building the vector: the same
        element-wise sums (so the same band), two fewer copies per LM iteration."""
        m = len(band.dt) - 1
        x = band.x.copy()
        y = band.y.copy()
        th = band.th.copy()
        x[1:-1] += step[:m]
        y[1:-1] += step[m : 2 * m]
        th[1:-1] += step[2 * m : 3 * m]
        dt = np.maximum(band.dt + step[3 * m :], 0.01)
        return Band(x, y, th, dt)

    def optimise(self, band: Band, vel0, final: bool, vias: np.ndarray, iterations: int) -> Band:
        """``iterations`` Levenberg–Marquardt steps (Marquardt scaling, adaptive λ)."""
        r, J = self._residuals(band, vel0, final, vias)
        cost = float(r @ r)
        lam = self._lambda
        A = None  # JᵀJ of the current band (kept while steps are rejected: J and r stay)
        for it in range(iterations):
            if A is None:
                A, g = _normal_equations(J, r)
                diag = A.diagonal().copy()
            else:
                A.flat[:: len(A) + 1] = diag  # JᵀJ again: undo the last damping exactly
            A.flat[:: len(A) + 1] += lam * (diag + 1e-6)  # the diagonal (A is C-contiguous)
            try:
                step = np.linalg.solve(A, -g)
            except np.linalg.LinAlgError:
                lam *= 10.0
                continue
            cand = self._step(band, step)
            r2, jacobian = self._residuals_lazy(cand, vel0, final, vias)
            cost2 = float(r2 @ r2)
            if cost2 < cost:
                # no Jacobian needed after the last step
                band, r, cost = cand, r2, cost2
                J = jacobian() if it + 1 < iterations else None
                A = None
                lam = max(lam * 0.3, 1e-7)
            else:
                lam = min(lam * 10.0, 1e7)
        self._lambda = min(max(lam, 1e-5), 1e2)
        self.last_cost = cost
        return band

    def _try_direct(self, band: Band, pose, target, target_yaw, vel0, final, vias) -> Band:
        """Replace ``band`` by a band optimised from the straight line to the target when
        that line keeps ``min_obstacle_dist`` from lethal cells and the result is cheaper.

        Why: a warm-started band keeps the shape of the plan it was built from (a local
        minimum: bending it straight needs large coordinated moves of all poses), while
        the original planner, through its homotopy-class exploration, ends up on the
        cheapest, typically straightest, collision-free band. This is what makes TEB cut
        across regions that only carry non-lethal (e.g. social) cost.
        """
        cfg: TEBConfig = self.config
        length = math.hypot(target[0] - pose[0], target[1] - pose[1])
        if length < 1e-6:
            return band
        ux, uy = (target[0] - pose[0]) / length, (target[1] - pose[1]) / length
        offset = np.abs((band.x - pose[0]) * uy - (band.y - pose[1]) * ux)
        if float(offset.max()) < 0.05:
            return band  # already (nearly) straight
        count = max(2, int(length / self.field.resolution) + 1)
        t = np.linspace(0.0, length, count)
        d, _, _ = self.field.distance(pose[0] + t * ux, pose[1] + t * uy)
        if float(d.min()) < cfg.min_obstacle_dist + cfg.obstacle_margin:
            return band
        line = np.array([[pose[0], pose[1]], [target[0], target[1]]])
        cand = self._resize(self._init_band(pose, line, target_yaw))
        keep_lambda = self._lambda
        self._lambda = 1.0
        cand = self.optimise(cand, vel0, final, vias, cfg.explore_iterations)
        self._lambda = keep_lambda
        r_band, _ = self._residuals(band, vel0, final, vias, want_jac=False)
        r_cand, _ = self._residuals(cand, vel0, final, vias, want_jac=False)
        if float(r_cand @ r_cand) < (1.0 - cfg.selection_hysteresis) * float(r_band @ r_band):
            return cand
        return band

    # -- the cycle --------------------------------------------------------------------
    def _command(self, pose, velocity, path, goal, costmap, dt, at_goal):
        cfg: TEBConfig = self.config
        lim = cfg.limits
        if at_goal:
            self.band = None
            v, w = rotate_in_place(angle_diff(goal[2], pose[2]), velocity, lim, dt)
            return v, w, ControllerStatus.ROTATING_TO_GOAL
        full = as_path(path, goal)
        plan = local_path(full, pose[0], pose[1], cfg.lookahead, cfg.path_spacing)
        target = (float(plan[-1, 0]), float(plan[-1, 1]))
        final = math.hypot(target[0] - goal[0], target[1] - goal[1]) < 1e-6
        target_yaw = goal[2] if final else path_heading(plan, len(plan) - 1)

        band = None
        iterations = cfg.iterations
        if self.band is not None:
            band = self._warm_start(self.band, pose, target, target_yaw)
        if band is None:
            band = self._init_band(pose, plan, target_yaw)
            iterations = max(iterations, cfg.init_iterations)
            self._lambda = 1.0
        band = self._resize(band)

        # via points along the local plan (not the start, not the target)
        step = max(1, int(round(cfg.viapoint_separation / cfg.path_spacing)))
        vias = plan[step:-1:step] if cfg.weight_viapoint > 0 else plan[:0]

        margin = cfg.min_obstacle_dist + cfg.obstacle_margin + 0.5
        self.field.update(
            costmap,
            min(band.x.min(), pose[0]) - margin,
            min(band.y.min(), pose[1]) - margin,
            max(band.x.max(), pose[0]) + margin,
            max(band.y.max(), pose[1]) + margin,
        )
        band = self.optimise(band, velocity, final, vias, iterations)
        self._cycle += 1
        if cfg.explore_direct and self._cycle % max(1, cfg.explore_every) == 0:
            band = self._try_direct(band, pose, target, target_yaw, velocity, final, vias)
        self.band = band
        self.last_trajectory = band.poses()

        k = min(cfg.feasibility_check_no_poses, len(band.x) - 1)
        cells = costmap.cost_at(band.x[1 : k + 1], band.y[1 : k + 1], outside=UNKNOWN)
        if np.any(cells >= INSCRIBED):
            self.band = None  # re-initialise from the plan next cycle
            v, w = brake(velocity, lim, dt)
            return v, w, ControllerStatus.BLOCKED
        t0 = float(band.dt[0])
        ddx, ddy = band.x[1] - band.x[0], band.y[1] - band.y[0]
        v = math.copysign(math.hypot(ddx, ddy), ddx * math.cos(band.th[0]) + ddy * math.sin(band.th[0])) / t0
        w = (band.th[1] - band.th[0]) / t0
        return float(v), float(w), ControllerStatus.FOLLOWING
