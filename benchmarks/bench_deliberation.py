"""Calibrate the deliberation cost model: what each kind of decision-layer work costs here.

Runs trials in ``measured`` mode (every callback and planning call charged its wall time)
with the clock's calibration hook on, then fits the constants of
:class:`plansys.apps.socialnav.deliberation.CostModel`:

* planning: least squares of the measured call time on (1, actions in the returned plan);
* callbacks: non-negative least squares of each callback's measured time on the counts of
  the work it noted (one executor-engine callback, performer poll or BT tick, plus the
  skill requests it issued). Means, not medians: the measured mode charges the sum of the
  wall times, and the model must reproduce that sum (medians are printed beside them).

It prints the fitted constants in milliseconds (the defaults in ``deliberation.py`` come
from this script), then, on the same trials, the charged deliberation per trial measured
vs what the fitted model charges for the same work (the model's faithfulness), and the
load average.

Usage: python benchmarks/bench_deliberation.py [--trials N]   (N seeds per configuration, default 3)
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

KINDS = ("executor_callback", "dispatch", "performer_poll", "bt_tick", "other_callback")


def run(trials: int) -> list[tuple]:
    from plansys.apps.socialnav import scenarios
    from plansys.apps.socialnav.deliberation import DeliberationClock
    from plansys.apps.socialnav.experiments import world_seed
    from plansys.apps.socialnav.settings import StudySettings

    scenarios.warm_up()
    measured = StudySettings(deliberation="measured")
    per_trial: list[tuple] = []
    for i in range(trials):
        seed = world_seed(0, i)
        jobs = [
            (
                "approach",
                m,
                c,
                lambda m=m, c=c, seed=seed: scenarios.approach_trial(
                    m, c, seed, settings=measured, series=False
                ),
            )
            for m in ("pddl", "bt")
            for c in ("dwb", "teb")
        ] + [
            (
                "dialog",
                m,
                "teb",
                lambda m=m, seed=seed: scenarios.dialog_trial(m, True, seed, settings=measured),
            )
            for m in ("pddl", "bt")
        ]
        for scenario, mission, controller, fn in jobs:
            log: list[tuple] = []
            DeliberationClock.record_to = log
            try:
                row = fn()
            finally:
                DeliberationClock.record_to = None
            per_trial.append((scenario, mission, controller, row.get("charged_s", 0.0), log))
    return per_trial


def _winsorized(groups: dict, q: float) -> dict:
    """Each group's values clipped at its ``q`` quantile: a preemption by another process (the
    machine is shared) is not a cost of the work itself."""
    import numpy as np

    return {k: np.minimum(np.array(v), np.quantile(v, q)) for k, v in groups.items()}


def fit(per_trial: list[tuple]) -> dict[str, float]:
    import numpy as np
    from scipy.optimize import nnls

    plans: dict[int, list[float]] = {}
    calls: dict[tuple, list[float]] = {}
    for *_, log in per_trial:
        for e in log:
            if e[0] == "plan":
                plans.setdefault(e[1], []).append(e[2])
            else:
                calls.setdefault(tuple(e[1].get(k, 0) for k in KINDS), []).append(e[2])
    raw = [v for vs in plans.values() for v in vs]
    plans_w = _winsorized(plans, 0.95)
    sizes = sorted(plans_w)
    means = np.array([plans_w[n].mean() for n in sizes])
    if len(sizes) > 1:
        a_mat = np.column_stack([np.ones(len(sizes)), sizes])
        w = np.sqrt([len(plans_w[n]) for n in sizes])
        coef, *_ = np.linalg.lstsq(a_mat * w[:, None], means * w, rcond=None)
        plan_call, plan_action = float(coef[0]), float(coef[1])
        if plan_action < 0 or plan_call < 0:
            plan_call, plan_action = float(np.concatenate(list(plans_w.values())).mean()), 0.0
    else:
        plan_call, plan_action = float(means[0]), 0.0
    calls_w = _winsorized(calls, 0.99)
    x = np.array([k for k, v in calls_w.items() for _ in v], dtype=float)
    y = np.concatenate(list(calls_w.values()))
    coef, _ = nnls(x, y)
    out = {"plan_call_ms": plan_call * 1e3, "plan_action_ms": plan_action * 1e3}
    out.update({f"{k}_ms": float(v) * 1e3 for k, v in zip(KINDS, coef)})
    print(
        f"planning calls: {len(raw)}, median {statistics.median(raw) * 1e3:.3f} ms, mean {statistics.fmean(raw) * 1e3:.3f} ms; "
        + ", ".join(
            f"{n} action(s): {len(plans[n])} calls, median {statistics.median(plans[n]) * 1e3:.3f} ms, "
            f"mean clipped at p95 {plans_w[n].mean() * 1e3:.3f} ms"
            for n in sizes
        )
    )
    print(f"callbacks: {len(y)} (fit: non-negative least squares, each kind of work clipped at its p99)")
    for k in KINDS:
        alone = calls.get(tuple(int(j == k) for j in KINDS))
        if alone:
            print(
                f"  {k:18s} alone: {len(alone):5d} callbacks, median {statistics.median(alone) * 1e3:.4f} ms, "
                f"mean {statistics.fmean(alone) * 1e3:.4f} ms"
            )
    return out


def faithfulness(per_trial: list[tuple], costs: dict[str, float]) -> None:
    from plansys.apps.socialnav.deliberation import CostModel

    model = CostModel.from_value({k: round(v, 4) for k, v in costs.items()})
    print("\ncharged deliberation per trial, measured vs the fitted model for the same work (ms):")
    groups: dict[tuple, list[tuple[float, float]]] = {}
    for scenario, mission, controller, charged, log in per_trial:
        modelled = 0.0
        for e in log:
            if e[0] == "plan":
                modelled += model.plan_s(e[1])
            else:
                modelled += sum(n * model.callback_s(k) for k, n in e[1].items())
        groups.setdefault((scenario, mission, controller), []).append((charged, modelled))
    for key, vals in groups.items():
        m = statistics.fmean(v[0] for v in vals) * 1e3
        mo = statistics.fmean(v[1] for v in vals) * 1e3
        print(f"  {'/'.join(key):22s} measured {m:8.3f}   modelled {mo:8.3f}   ({len(vals)} trials)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=3, help="seeds per configuration (default 3)")
    a = ap.parse_args()
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    per_trial = run(a.trials)
    costs = fit(per_trial)
    print("\nfitted cost model (ms), the CostModel defaults / --deliberation-costs:")
    print("  " + ",".join(f"{k}={v:.4g}" for k, v in costs.items()))
    faithfulness(per_trial, costs)
    print(
        f"\n{len(per_trial)} trials in {time.perf_counter() - t0:.1f} s; "
        f"load average {load0:.2f} at the start, {os.getloadavg()[0]:.2f} at the end"
    )


if __name__ == "__main__":
    main()
