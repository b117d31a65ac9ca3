"""``plansys experiment robustness``: do the reproduction's conclusions survive other seeds and variants?

Why: one master seed gives one sample of 100 worlds per configuration; a conclusion drawn
from it ("DWB is slower than TEB", "Ψ is higher in the small room") must hold for other
master seeds and must not hinge on one detail of the scene. This runs:

* Table 1 (PDDL/BT × DWB/TEB, ``trials`` each) and Table 2 (PDDL+TEB in the small room) for
  ``seeds`` master seeds (``seed`` … ``seed + seeds − 1``): the per-seed means and the spread
  between seeds (sd of the seed means, range);
* Table 1 with a walking person (a passer-by in the room, scene ``house_walking``);
* Table 1 with goal tolerances 0.1, 0.2 (Nav2's, the default) and 0.25 m;

and checks in each the two claims: DWB − TEB τ > 0 (paired 95 % CI above 0, per decision
layer) and Ψ personal higher in the small room than in the house (PDDL+TEB, paired by trial
index: the same person heading; by the study's definition and by the authors' variant).
"""

from __future__ import annotations

import time
from typing import Any

from plansys.apps.socialnav.experiments import RunOptions, make_tasks, run_tasks, write_results
from plansys.apps.socialnav.settings import describe
from plansys.apps.socialnav.stats import format_p, mean_sd, paired, summarize

MISSIONS = ("pddl", "bt")
CONTROLLERS = ("dwb", "teb")
METRICS = ("tau", "d_t", "d_min", "psi_personal", "psi_intimate")
PSI_CLAIM = {  # the Ψ personal variants the small-room claim is checked with
    "psi_personal_footprint_circle_10hz": "as defined (any part of the base, 10 Hz)",
    "psi_personal": "centre, circle (ours before)",
    "psi_personal_costmap_1hz": "authors' costmap variant, 1 Hz",
}
TOLERANCES = (0.1, 0.2, 0.25)


def _configs(scene: str = "house") -> list[dict]:
    cfg = [{"mission": m, "controller": c} for m in MISSIONS for c in CONTROLLERS]
    return [dict(c, scene=scene) for c in cfg] if scene != "house" else cfg


def robustness_tasks(opts: RunOptions, seeds: int = 5) -> list:
    """The trials :func:`run_robustness` runs (in its order)."""
    base, n = opts.settings, opts.trials
    masters = [opts.seed + k for k in range(seeds)]
    tasks = []
    for s in masters:
        tasks += make_tasks("approach", _configs(), n, s, base, labels={"variant": "seed", "master_seed": s})
        tasks += make_tasks(
            "approach",
            [{"mission": "pddl", "controller": "teb", "scene": "small_room"}],
            n,
            s,
            base,
            labels={"variant": "small_room", "master_seed": s},
        )
    tasks += make_tasks(
        "approach",
        _configs("house_walking"),
        n,
        opts.seed,
        base,
        labels={"variant": "walking", "master_seed": opts.seed},
    )
    for tol in TOLERANCES:
        tasks += make_tasks(
            "approach",
            _configs(),
            n,
            opts.seed,
            base.with_(goal_tolerance=tol),
            labels={"variant": f"tolerance {tol:g}", "master_seed": opts.seed},
        )
    return tasks


def run_robustness(opts: RunOptions, seeds: int = 5) -> tuple[dict, float]:
    """Every part (module docstring); returns (summary, wall seconds)."""
    t0 = time.perf_counter()
    base, n = opts.settings, opts.trials
    masters = [opts.seed + k for k in range(seeds)]
    tasks = robustness_tasks(opts, seeds)
    rows = run_tasks(tasks, opts.jobs, opts.progress, opts.scheduler, opts.cache, queue=opts.queue)
    summary = summarize_robustness(rows, masters, opts)
    wall = time.perf_counter() - t0
    if opts.out_dir is not None:
        title = (
            f"Robustness: Table 1 over {seeds} master seeds ({masters[0]}..{masters[-1]}), a walking person, "
            f"goal tolerances {', '.join(f'{t:g}' for t in TOLERANCES)} m; {n} trials per configuration\n\n"
            f"Settings: {describe(base)}"
        )
        write_results(opts.out_dir, rows, summary, robustness_md(summary), title, compress=True)
        if opts.plots:
            from plansys.apps.socialnav import plots

            plots.tau_distributions(
                [r for r in rows if r["success"] and r["variant"] == "seed"],
                opts.out_dir / "tau_per_seed.png",
                key=lambda r: f"seed {r['master_seed']} {r['mission'].upper()}+{r['controller'].upper()}",
                order=[
                    f"seed {s} {m.upper()}+{c.upper()}"
                    for c in CONTROLLERS
                    for m in MISSIONS
                    for s in masters
                ],
                title="τ per master seed and configuration (successful trials)",
            )
    return summary, wall


def _table(rows: list[dict]) -> dict:
    """Per configuration: success rate and each metric's summary; DWB − TEB per decision layer."""
    out: dict[str, Any] = {"configurations": [], "dwb_minus_teb": {}}
    for m in MISSIONS:
        for c in CONTROLLERS:
            group = [r for r in rows if r["mission"] == m and r["controller"] == c]
            ok = [r for r in group if r["success"]]
            out["configurations"].append(
                {
                    "mission": m,
                    "controller": c,
                    "trials": len(group),
                    "success_rate": round(len(ok) / len(group), 6) if group else 0.0,
                    "collisions": sum(int(r["collisions"]) for r in group),
                    **{k: summarize(r[k] for r in ok) for k in METRICS},
                    "psi_personal_footprint_circle_10hz": summarize(
                        r["psi_personal_footprint_circle_10hz"] for r in ok
                    ),
                }
            )
        dwb = {r["trial"]: r for r in rows if r["mission"] == m and r["controller"] == "dwb" and r["success"]}
        teb = {r["trial"]: r for r in rows if r["mission"] == m and r["controller"] == "teb" and r["success"]}
        common = sorted(set(dwb) & set(teb))
        d = paired([dwb[i]["tau"] for i in common], [teb[i]["tau"] for i in common])
        out["dwb_minus_teb"][m] = d | {"holds": d["ci95"][0] is not None and d["ci95"][0] > 0}
    return out


def summarize_robustness(rows: list[dict], masters: list[int], opts: RunOptions) -> dict:
    per_seed = []
    for s in masters:
        seed_rows = [r for r in rows if r["variant"] == "seed" and r["master_seed"] == s]
        entry = {"master_seed": s, **_table(seed_rows)}
        house = {
            r["trial"]: r
            for r in seed_rows
            if r["mission"] == "pddl" and r["controller"] == "teb" and r["success"]
        }
        room = {
            r["trial"]: r
            for r in rows
            if r["variant"] == "small_room" and r["master_seed"] == s and r["success"]
        }
        common = sorted(set(house) & set(room))
        entry["small_room_minus_house"] = {}
        for key in PSI_CLAIM:
            d = paired([room[i][key] for i in common], [house[i][key] for i in common])
            entry["small_room_minus_house"][key] = d | {
                "holds": d["ci95"][0] is not None and d["ci95"][0] > 0
            }
        per_seed.append(entry)
    spread: dict[str, Any] = {}
    for m in MISSIONS:
        for c in CONTROLLERS:
            key = f"{m}_{c}"
            spread[key] = {}
            for metric in METRICS:
                means = [
                    next(x for x in e["configurations"] if x["mission"] == m and x["controller"] == c)[
                        metric
                    ]["mean"]
                    for e in per_seed
                ]
                means = [v for v in means if v is not None]
                s = summarize(means)
                spread[key][metric] = {
                    "mean_of_seed_means": s["mean"],
                    "sd_between_seeds": s["sd"],
                    "min": min(means) if means else None,
                    "max": max(means) if means else None,
                }
    variants = {"walking": _table([r for r in rows if r["variant"] == "walking"])}
    for tol in TOLERANCES:
        variants[f"tolerance {tol:g}"] = _table([r for r in rows if r["variant"] == f"tolerance {tol:g}"])
    claims = {
        "dwb_slower_than_teb": {
            "seeds_holding": sum(all(e["dwb_minus_teb"][m]["holds"] for m in MISSIONS) for e in per_seed),
            "seeds": len(per_seed),
            "variants_holding": [
                v for v, t in variants.items() if all(t["dwb_minus_teb"][m]["holds"] for m in MISSIONS)
            ],
        },
        "psi_higher_in_small_room": {
            key: {
                "seeds_holding": sum(e["small_room_minus_house"][key]["holds"] for e in per_seed),
                "seeds": len(per_seed),
            }
            for key in PSI_CLAIM
        },
    }
    return {
        "scenario": "robustness",
        "seeds": masters,
        "trials_per_configuration": opts.trials,
        "trials": len(rows),
        "settings": opts.settings.to_dict(),
        "per_seed": per_seed,
        "spread": spread,
        "variants": variants,
        "claims": claims,
    }


def _d(d: dict) -> str:
    if d.get("mean") is None:
        return "–"
    lo, hi = d["ci95"]
    return f"{d['mean']:+.3g} [{lo:+.3g}, {hi:+.3g}], p {format_p(d.get('t_p'))}"


def robustness_md(summary: dict) -> str:
    lines = [
        "τ (s) per master seed, mean (sd) over successful trials [success rate]; DWB − TEB paired per decision layer:",
        "",
        "| master seed | PDDL+DWB | PDDL+TEB | BT+DWB | BT+TEB | DWB − TEB (PDDL) | DWB − TEB (BT) |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in summary["per_seed"]:
        by = {(c["mission"], c["controller"]): c for c in e["configurations"]}
        cells = [
            f"{mean_sd(by[(m, c)]['tau'])} [{by[(m, c)]['success_rate']:.2f}]"
            for m, c in (("pddl", "dwb"), ("pddl", "teb"), ("bt", "dwb"), ("bt", "teb"))
        ]
        lines.append(
            f"| {e['master_seed']} | "
            + " | ".join(cells)
            + f" | {_d(e['dwb_minus_teb']['pddl'])} | {_d(e['dwb_minus_teb']['bt'])} |"
        )
    lines += [
        "",
        "Spread between master seeds (sd of the seed means; range):",
        "",
        "| configuration | " + " | ".join(METRICS) + " |",
        "|---|" + "---|" * len(METRICS),
    ]
    for key, metrics in summary["spread"].items():
        cells = []
        for m in METRICS:
            s = metrics[m]
            cells.append(
                "–"
                if s["mean_of_seed_means"] is None
                else f"{s['sd_between_seeds']:.2g} ({s['min']:.3g}–{s['max']:.3g})"
            )
        lines.append(f"| {key.replace('_', '+').upper()} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Ψ personal in the small room minus the house (PDDL+TEB, paired by trial index: the same person heading):",
        "",
        "| master seed | " + " | ".join(PSI_CLAIM.values()) + " |",
        "|---|" + "---|" * len(PSI_CLAIM),
    ]
    for e in summary["per_seed"]:
        lines.append(
            f"| {e['master_seed']} | "
            + " | ".join(_d(e["small_room_minus_house"][k]) for k in PSI_CLAIM)
            + " |"
        )
    lines += [
        "",
        "Variants (master seed {}): τ, DWB − TEB:".format(summary["seeds"][0]),
        "",
        "| variant | PDDL+DWB | PDDL+TEB | BT+DWB | BT+TEB | DWB − TEB (PDDL) | DWB − TEB (BT) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, t in summary["variants"].items():
        by = {(c["mission"], c["controller"]): c for c in t["configurations"]}
        cells = [
            f"{mean_sd(by[(m, c)]['tau'])} [{by[(m, c)]['success_rate']:.2f}, {by[(m, c)]['collisions']} coll.]"
            for m, c in (("pddl", "dwb"), ("pddl", "teb"), ("bt", "dwb"), ("bt", "teb"))
        ]
        lines.append(
            f"| {name} | "
            + " | ".join(cells)
            + f" | {_d(t['dwb_minus_teb']['pddl'])} | {_d(t['dwb_minus_teb']['bt'])} |"
        )
    c = summary["claims"]
    dw = c["dwb_slower_than_teb"]
    lines += [
        "",
        f"Claims: DWB slower than TEB (paired CI above 0 for both decision layers) in {dw['seeds_holding']} of "
        f"{dw['seeds']} master seeds and in the variants {', '.join(dw['variants_holding']) or 'none'}; Ψ personal "
        "higher in the small room (paired CI above 0): "
        + "; ".join(
            f"{PSI_CLAIM[k]} {v['seeds_holding']} of {v['seeds']} seeds"
            for k, v in c["psi_higher_in_small_room"].items()
        )
        + ".",
    ]
    return "\n".join(lines) + "\n"
