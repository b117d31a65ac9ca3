"""Benchmarks of the navigation skill (prints medians; the machine is shared and noisy).

1. social layer update, 10 people (all moved) on the house map       target <= 2 ms
2. one control cycle (costmap update + local controller), DWB / TEB  targets <= 5 / 15 ms
   plus the rest of the step (goal updater, planner, world, metrics)
3. one approach-and-return trial: simulated seconds per wall second    targets >= 100x / 30x
   and tau against the kinematic floor (d_t / 0.3 m/s, ~27 s for 8 m)
4. DWB and TEB on the same seeds, side by side: tau, d_t, d_min, Psi, accumulated cost

Usage: python benchmarks/bench_nav.py [--trials N] [--controllers dwb,teb]
"""
from __future__ import annotations

import argparse
import statistics
import time


def bench_social_layer(repeats: int = 200) -> float:
    import numpy as np

    from plansys.skills.navigation.costmap import LayeredCostmap
    from plansys.skills.navigation.map_io import house_map
    from plansys.skills.navigation.proxemics import PersonZone, zone_params

    layers = LayeredCostmap(house_map())
    rng = np.random.default_rng(0)
    acts = ["default", "approaching", "escorting", "following", "standing", "running"]
    base = [(rng.uniform(-4, 4), rng.uniform(-5, -1), rng.uniform(0, 6.28), acts[i % len(acts)]) for i in range(10)]
    times = []
    for k in range(repeats):
        zones = [PersonZone(x + 0.01 * (k % 50), y, yaw, zone_params(a), speed=0.0) for x, y, yaw, a in base]
        t = time.perf_counter()
        layers.update(zones)
        times.append(time.perf_counter() - t)
    unchanged = []
    for _ in range(repeats):
        t = time.perf_counter()
        layers.update(zones)
        unchanged.append(time.perf_counter() - t)
    print(f"social layer, 10 people moved : median {statistics.median(times) * 1e3:.3f} ms per update (target <= 2 ms)")
    print(f"social layer, nobody moved    : median {statistics.median(unchanged) * 1e6:.1f} us per update (cached)")
    return statistics.median(times)


class _Timed:
    """Wraps a controller to time compute_velocity without changing it."""

    def __init__(self, inner):
        self.inner = inner
        self.times: list[float] = []
        self.name = getattr(inner, "name", "?")

    @property
    def limits(self):
        return self.inner.limits

    @property
    def last_status(self):
        return getattr(self.inner, "last_status", None)

    def reset(self):
        self.inner.reset()

    def compute_velocity(self, **kw):
        t = time.perf_counter()
        out = self.inner.compute_velocity(**kw)
        self.times.append(time.perf_counter() - t)
        return out


def timed_trial(controller: str, seed: int):
    """One approach-and-return trial with per-part timings (same protocol as run_trial)."""
    from plansys.skills.navigation.controllers import make_controller
    from plansys.skills.navigation.simulation import Simulation, default_people
    from plansys.skills.navigation.trial import draw_person_yaw
    from plansys.skills.navigation.world import HOME_POSE

    yaw = draw_person_yaw(seed)
    wall0 = time.perf_counter()
    ctrl = _Timed(make_controller(controller))
    sim = Simulation(ctrl, people=default_people(yaw), seed=seed)
    setup = time.perf_counter() - wall0
    costmap_t: list[float] = []
    step_t: list[float] = []
    real_refresh = sim.refresh_costmap

    def refresh():
        t = time.perf_counter()
        out = real_refresh()
        costmap_t.append(time.perf_counter() - t)
        return out

    sim.refresh_costmap = refresh
    sim.start_recording()
    loop0 = time.perf_counter()
    cpu0 = time.process_time()
    ok = True
    for leg in ("person", "home"):
        h = sim.navigation.navigate_to_person("person") if leg == "person" else sim.navigation.navigate_to_pose(*HOME_POSE)
        while not h.done and sim.time < 600:
            t = time.perf_counter()
            sim.step()
            step_t.append(time.perf_counter() - t)
        ok = ok and h.status == "succeeded"
    loop = time.perf_counter() - loop0
    cpu = time.process_time() - cpu0
    sim.stop_recording()
    m = sim.metrics(ok)
    n = min(len(costmap_t), len(ctrl.times))
    cycle = [costmap_t[i] + ctrl.times[i] for i in range(n)]
    return {
        "seed": seed, "yaw": yaw, "m": m, "sim_time": sim.time, "wall": loop + setup, "loop": loop, "cpu": cpu, "setup": setup,
        "cycle_ms": statistics.median(cycle) * 1e3 if cycle else float("nan"),
        "ctrl_ms": statistics.median(ctrl.times) * 1e3 if ctrl.times else float("nan"),
        "ctrl_mean_ms": statistics.fmean(ctrl.times) * 1e3 if ctrl.times else float("nan"),
        "ctrl_p90_ms": sorted(ctrl.times)[int(0.9 * len(ctrl.times))] * 1e3 if ctrl.times else float("nan"),
        "step_ms": statistics.median(step_t) * 1e3,
        "rest_ms": (sum(step_t) - sum(ctrl.times)) / len(step_t) * 1e3,
        "solves": sim.planner.solves,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--controllers", default="dwb,teb")
    args = ap.parse_args()
    bench_social_layer()
    rows: dict[str, list[dict]] = {}
    for c in args.controllers.split(","):
        timed_trial(c, 999)  # warm-up (imports, caches)
        rows[c] = [timed_trial(c, seed) for seed in range(args.trials)]
    med = statistics.median
    print()
    print("control cycle = costmap update + local controller (median over all cycles of each trial, then median of trials)")
    for c, rs in rows.items():
        print(f"  {c}: cycle {med(r['cycle_ms'] for r in rs):.2f} ms (controller alone {med(r['ctrl_ms'] for r in rs):.2f} ms, "
              f"mean {med(r['ctrl_mean_ms'] for r in rs):.2f} ms, p90 {med(r['ctrl_p90_ms'] for r in rs):.2f} ms); "
              f"rest of the step (goal updater, planner, world, metrics) {med(r['rest_ms'] for r in rs):.3f} ms mean; "
              f"Dijkstra solves per trial {med(r['solves'] for r in rs):.0f}")
    print()
    print("throughput: simulated seconds per wall second (whole trial incl. set-up; loop only in brackets;")
    print("            per CPU second of this process in braces, which the other users of the machine do not disturb)")
    for c, rs in rows.items():
        rtf = [r["sim_time"] / r["wall"] for r in rs]
        rtf_loop = [r["sim_time"] / r["loop"] for r in rs]
        rtf_cpu = [r["sim_time"] / r["cpu"] for r in rs]
        print(f"  {c}: median {med(rtf):.0f}x [{med(rtf_loop):.0f}x] {{{med(rtf_cpu):.0f}x}}  (min {min(rtf):.0f}x, max {max(rtf):.0f}x), "
              f"set-up {med(r['setup'] for r in rs) * 1e3:.0f} ms")
    print()
    print("same seeds side by side (person yaw drawn from the seed); floor = d_t / 0.3 m/s")
    hdr = f"  {'seed':>4} {'yaw':>5} | " + " | ".join(
        f"{c + ' tau':>9} {'floor':>6} {'d_t':>5} {'d_min':>5} {'Psi_p':>5} {'Psi_pc':>6} {'acc.cost':>8} {'ok':>2}" for c in rows)
    print(hdr)
    n = min(len(rs) for rs in rows.values())
    for i in range(n):
        cells = []
        for c, rs in rows.items():
            m = rs[i]["m"]
            cells.append(f"{m.tau:9.1f} {m.d_t / 0.3:6.1f} {m.d_t:5.2f} {m.d_min:5.2f} {m.psi_personal:5.1f} "
                         f"{m.psi_personal_costmap:6.1f} {m.accumulated_cost:8.1f} {'y' if m.success else 'N':>2}")
        r0 = next(iter(rows.values()))[i]
        print(f"  {r0['seed']:>4} {r0['yaw']:5.2f} | " + " | ".join(cells))
    for c, rs in rows.items():
        ms = [r["m"] for r in rs]
        print(f"  {c} median: tau {med(m.tau for m in ms):.1f} s (floor {med(m.d_t / 0.3 for m in ms):.1f} s), d_t {med(m.d_t for m in ms):.2f} m, "
              f"d_min {med(m.d_min for m in ms):.2f} m, Psi personal {med(m.psi_personal for m in ms):.1f} % "
              f"(costmap {med(m.psi_personal_costmap for m in ms):.1f} %), Psi intimate {med(m.psi_intimate for m in ms):.1f} %, "
              f"accumulated cost {med(m.accumulated_cost for m in ms):.0f}, time not moving {med(m.time_not_moving for m in ms):.1f} s, "
              f"success {sum(m.success for m in ms)}/{len(ms)}")


if __name__ == "__main__":
    main()
