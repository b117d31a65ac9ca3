"""Reaction-time benchmark: PDDL vs BT front-end, warm (one process) and cold (fresh processes).

Prints medians (and p95) of mission start -> first non-zero velocity command, the study's
variant (action issued -> navigation goal active), the per-stage breakdown, the BT/PDDL
ratio measured side by side in this run, and the study's numbers.

    python benchmarks/bench_reaction.py [--repeats 100] [--cold 10]
"""

from __future__ import annotations

import argparse

from plansys.apps.socialnav import reaction
from plansys.apps.socialnav.study_values import REACTION_S


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=100)
    ap.add_argument("--cold", type=int, default=10, help="cold repetitions per front-end (0: skip)")
    ap.add_argument("--controller", default="dwb")
    a = ap.parse_args()
    medians: dict[tuple[str, str], float] = {}
    for mode, n in (("warm", a.repeats), ("cold", a.cold)):
        if n <= 0:
            continue
        for mission in ("pddl", "bt"):
            samples = (
                reaction.measure_warm(mission, n, a.controller)
                if mode == "warm"
                else reaction.measure_cold(mission, n, a.controller)
            )
            for r in reaction.summarize_samples(mission, samples, mode):
                medians[(mode, mission, r["definition"])] = r["median_s"]
                parts = ", ".join(f"{k} {v * 1e3:.2f}" for k, v in r["breakdown"].items())
                extra = ""
                if mode == "cold":
                    extra = (
                        f" | setup {r['setup_median_s']:.2f} s, process start -> first command "
                        f"{r['process_to_first_command_median_s']:.2f} s"
                    )
                print(
                    f"{mode} {mission:>4} {r['definition']:<13} n={r['n']:<4} median {r['median_s'] * 1e3:8.2f} ms"
                    f"  p95 {r['p95_s'] * 1e3:8.2f} ms  [{parts}]{extra}"
                )
        for d in ("first_command", "goal_active"):
            p, b = medians[(mode, "pddl", d)], medians[(mode, "bt", d)]
            print(f"{mode} ratio BT/PDDL {d}: {b / p:.2f}")
    for mission in ("pddl", "bt"):  # the navigation skill's best case: costmap unchanged since the last goal
        samples = reaction.measure_warm(mission, a.repeats, a.controller, fresh_zone=False)
        r = reaction.summarize_samples(mission, samples)[0]
        parts = ", ".join(f"{k} {v * 1e3:.2f}" for k, v in r["breakdown"].items())
        print(
            f"warm, unchanged costmap {mission:>4} first_command median {r['median_s'] * 1e3:.2f} ms [{parts}]"
        )
    print(f"study (mean): PDDL {REACTION_S['pddl'][0]:.4f} s, BT {REACTION_S['bt'][0]:.4f} s")


if __name__ == "__main__":
    main()
