"""Local controllers: cost of one control cycle and of a whole simulated trial.

Scenario: a synthetic house-sized costmap (400 × 300 cells of 0.05 m = 20 × 15 m: outer
walls, two interior walls with 0.9 m doors, inflation as in the study, one person's
social zone). The robot drives from a room through two doors to a goal 13 m away, closed
loop at 10 Hz with an exact unicycle integrator; only ``compute_velocity`` is timed.

Printed: the load average, per-cycle median / mean / p95 (wall clock and process CPU
time; the machine is shared, CPU time is the steadier figure), the trial's real-time
factor for the controller alone, DWB with the study's 40 × 80 grid in its vectorised
scoring (after) beside the straightforward scoring (``scoring="reference"``, before) and
the default 12 × 24 grid, the number of cycles where the two scorings chose different
commands (lock-step on the same inputs), and TEB's hand-written Levenberg–Marquardt beside
``scipy.optimize.least_squares`` on the same band problem.
Run: ``python benchmarks/bench_controllers.py [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from scipy.ndimage import distance_transform_edt

from plansys.skills.navigation.controllers import ControllerStatus, make_controller
from plansys.skills.navigation.grid import INSCRIBED, LETHAL, Costmap2D

RES = 0.05
DT = 0.1


def house() -> Costmap2D:
    rows, cols = 300, 400
    lethal = np.zeros((rows, cols), bool)
    lethal[:2, :] = lethal[-2:, :] = lethal[:, :2] = lethal[:, -2:] = True
    lethal[:, 130:132] = True  # wall at x = 6.5 m, door y in [7.0, 7.9]
    lethal[140:158, 130:132] = False
    lethal[:, 270:272] = True  # wall at x = 13.5 m, door y in [3.0, 3.9]
    lethal[60:78, 270:272] = False
    lethal[200:204, 20:110] = True  # furniture
    d = distance_transform_edt(~lethal) * RES
    cost = np.zeros((rows, cols), np.uint8)
    near = d <= 0.55
    cost[near] = np.clip(np.floor(252 * np.exp(-3.0 * (d[near] - 0.22))), 0, 252).astype(np.uint8)
    cost[d <= 0.22] = INSCRIBED
    cost[lethal] = LETHAL
    # a person at (10, 9): social zone, max-merged
    y, x = (np.indices((rows, cols)) + 0.5) * RES
    g = np.floor(254 * np.exp(-((x - 10.0) ** 2 + (y - 9.0) ** 2) / (2 * 0.45**2)))
    social = np.where(g > 20, np.minimum(g, 252), 0).astype(np.uint8)
    np.maximum(cost, social, out=cost, where=cost < INSCRIBED)
    return Costmap2D(cost, RES, 0.0, 0.0)


def polyline(points, step=0.05):
    out = []
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(math.ceil(math.dist(a, b) / step)))
        out += [(a[0] + (b[0] - a[0]) * i / n, a[1] + (b[1] - a[1]) * i / n) for i in range(n)]
    out.append(points[-1])
    return np.array(out)


START = (2.0, 3.0, 0.0)
GOAL = (16.5, 5.0, 0.0)
PATH = polyline([(2.0, 3.0), (5.8, 7.45), (7.2, 7.45), (12.8, 3.45), (14.2, 3.45), (16.5, 5.0)])


def trial(ctrl, costmap, t_max=120.0):
    x, y, th = START
    v = w = 0.0
    wall, cpu = [], []
    ctrl.reset()
    for _ in range(int(t_max / DT)):
        t0, c0 = time.perf_counter(), time.process_time()
        v, w = ctrl.compute_velocity((x, y, th), (v, w), PATH, GOAL, costmap, DT)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        if ctrl.last_status in (ControllerStatus.SUCCEEDED, ControllerStatus.STUCK):
            break
        a = w * DT
        r = v * DT * np.sinc(a / (2 * math.pi))
        x, y, th = x + r * math.cos(th + a / 2), y + r * math.sin(th + a / 2), th + a
    return wall, cpu, ctrl.last_status, (x, y)


def summary(name, wall, cpu, status, cycles_sim_s):
    ms = lambda xs: statistics.median(xs) * 1e3  # noqa: E731
    p95 = lambda xs: float(np.percentile(xs, 95)) * 1e3  # noqa: E731
    rtf_wall = cycles_sim_s / sum(wall)
    rtf_cpu = cycles_sim_s / max(sum(cpu), 1e-9)
    print(
        f"  {name:<22} cycles {len(wall):4d} ({status.value}), wall median {ms(wall):6.3f} ms "
        f"mean {np.mean(wall) * 1e3:6.3f} p95 {p95(wall):6.3f} | cpu median {ms(cpu):6.3f} ms "
        f"mean {np.mean(cpu) * 1e3:6.3f} | real-time factor wall {rtf_wall:6.1f}x cpu {rtf_cpu:6.1f}x"
    )


def lockstep(costmap, t_max=120.0) -> tuple[int, int]:
    """Vectorised and reference DWB (40 x 80) fed the same inputs every cycle (the reference
    drives); returns (cycles, cycles with a different command)."""
    grid = {"vx_samples": 40, "vtheta_samples": 80}
    ref = make_controller("dwb", scoring="reference", **grid)
    fast = make_controller("dwb", **grid)
    x, y, th = START
    v = w = 0.0
    cycles = diffs = 0
    for _ in range(int(t_max / DT)):
        a = ref.compute_velocity((x, y, th), (v, w), PATH, GOAL, costmap, DT)
        b = fast.compute_velocity((x, y, th), (v, w), PATH, GOAL, costmap, DT)
        cycles += 1
        diffs += a != b
        v, w = a
        if ref.last_status in (ControllerStatus.SUCCEEDED, ControllerStatus.STUCK):
            break
        da = w * DT
        r = v * DT * np.sinc(da / (2 * math.pi))
        x, y, th = x + r * math.cos(th + da / 2), y + r * math.sin(th + da / 2), th + da
    return cycles, diffs


def solver_comparison(costmap, repeat: int) -> None:
    """Hand-written LM vs scipy least_squares (trf, same analytic Jacobian) on one band:
    cold (just initialised from the plan, 10 iterations) and warm (the converged band
    after the robot moved 3 cm, 3 iterations: the per-cycle situation)."""
    from scipy.optimize import least_squares

    from plansys.skills.navigation.controllers.local_path import local_path
    from plansys.skills.navigation.controllers.teb import Band

    ctrl = make_controller("teb")
    pose = (5.0, 6.0, 0.6)
    plan = local_path(PATH, pose[0], pose[1], ctrl.config.lookahead, 0.05)
    ctrl.field.update(costmap, 0, 0, 20, 15)
    vias = plan[8:-1:8]
    vel = (0.2, 0.0)
    cold = ctrl._resize(ctrl._init_band(pose, plan, 0.0))
    ctrl._lambda = 1.0
    done = ctrl.optimise(cold, vel, False, vias, 30)
    warm = Band(done.x.copy(), done.y.copy(), done.th.copy(), done.dt.copy())
    warm.x[0] += 0.03 * math.cos(warm.th[0])
    warm.y[0] += 0.03 * math.sin(warm.th[0])

    for label, band0, iters in (("cold", cold, 10), ("warm", warm, 3)):

        def fun(z, band0=band0):
            return ctrl._residuals(ctrl._apply(band0, z), vel, False, vias, want_jac=False)[0]

        def jac(z, band0=band0):
            return ctrl._residuals(ctrl._apply(band0, z), vel, False, vias)[1]

        z0 = ctrl._vector(band0)
        t_lm, t_ls = [], []
        for _ in range(repeat * 5):
            ctrl._lambda = 1.0
            t = time.process_time()
            b = ctrl.optimise(band0, vel, False, vias, iters)
            t_lm.append(time.process_time() - t)
            t = time.process_time()
            res = least_squares(fun, z0, jac=jac, method="trf", max_nfev=iters + 1)
            t_ls.append(time.process_time() - t)
        c0 = float(fun(z0) @ fun(z0))
        c_lm = float(fun(ctrl._vector(b)) @ fun(ctrl._vector(b)))
        c_ls = float(res.fun @ res.fun)
        m_lm, m_ls = statistics.median(t_lm), statistics.median(t_ls)
        print(
            f"  {label}: {len(z0)} unknowns, {iters} iterations, cost {c0:.3f} -> own LM {c_lm:.3f} "
            f"in {m_lm * 1e3:.3f} ms | least_squares(trf) {c_ls:.3f} in {m_ls * 1e3:.3f} ms | "
            f"time ratio {m_ls / m_lm:.1f}x"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--repeat", type=int, default=3, help="trials per configuration (medians over all cycles)"
    )
    args = ap.parse_args()
    import os

    cm = house()
    configs = [
        ("dwb (12x24, default)", "dwb", {}),
        ("dwb 40x80 reference", "dwb", {"vx_samples": 40, "vtheta_samples": 80, "scoring": "reference"}),
        ("dwb 40x80 vectorised", "dwb", {"vx_samples": 40, "vtheta_samples": 80}),
        ("teb (default)", "teb", {}),
    ]
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} (2 cores, shared)")
    print(f"house costmap {cm.cols} x {cm.rows} cells, path {len(PATH)} points, control period {DT} s")
    for name, kind, over in configs:
        wall, cpu = [], []
        status = None
        for _ in range(args.repeat):
            w, c, status, end = trial(make_controller(kind, **over), cm)
            wall += w
            cpu += c
        summary(name, wall, cpu, status, len(wall) * DT)
    cycles, diffs = lockstep(cm)
    print(
        f"DWB 40x80 vectorised vs reference in lock-step: {diffs} of {cycles} cycles chose a different command"
    )
    print("TEB solver, one cycle's problem:")
    solver_comparison(cm, args.repeat)


if __name__ == "__main__":
    main()
