"""``plansys experiment factorial``: decision layer × controller × DWB goal behaviour × recoveries.

Why: the two settings in which our defaults depart from Nav2 (DWB's final rotation scored by
RotateToGoal alone; Nav2's recovery behaviours off) are exactly where a decision layer could
matter — a navigation that stalls at its goal is handled by the decision layer (PDDL replans,
the behaviour tree fails) or by Nav2's recoveries. The factorial runs every combination,
{PDDL, BT} × {DWB, TEB} × {goal behaviour ours, Nav2's} × {recoveries off, on}, on the same
worlds (trial *i* of every cell sees world *i*), and reports per cell: success, τ (mean, sd,
quantiles), time standing still, recoveries, collisions; per pair of cells: paired
differences with failures counted (a failed trial's τ is the time limit; success compared by
an exact McNemar test); and which cell, if any, reaches the study's τ and spread.

TEB has no DWB critics, so its two goal-behaviour cells are the same trials (run once and
reported under both labels, :meth:`~plansys.apps.socialnav.settings.StudySettings.for_controller`).
"""

from __future__ import annotations

import json
import time
from typing import Any

from plansys.apps.socialnav import study_values
from plansys.apps.socialnav.experiments import RunOptions, make_tasks, run_tasks, write_results
from plansys.apps.socialnav.settings import StudySettings, describe
from plansys.apps.socialnav.stats import (
    format_p,
    holm,
    mcnemar_exact,
    mean_sd,
    paired,
    quantiles,
    sd_interval,
    study_interval,
    summarize,
)

MISSIONS = ("pddl", "bt")
CONTROLLERS = ("dwb", "teb")
GOALS = ("ours", "nav2")
RECOVERIES = ("off", "on")
TIME_LIMIT_S = 300.0  # scenarios.TIMEOUT_S: a failed trial counts as this long
GOAL_CRITICS = {"ours": "rotate-only", "nav2": "nav2"}


def cell_settings(base: StudySettings, goal: str, behaviours: str) -> StudySettings:
    """The settings of one cell: ``base`` with the goal behaviour and Nav2's recovery
    behaviours (``behaviours`` "off" / "on") set."""
    return base.with_(dwb_goal_critics=GOAL_CRITICS[goal], nav_recoveries=behaviours == "on")


def cells() -> list[dict[str, str]]:
    return [
        {"mission": m, "controller": c, "goal": g, "behaviours": r}
        for c in CONTROLLERS
        for g in GOALS
        for r in RECOVERIES
        for m in MISSIONS
    ]


def factorial_tasks(opts: RunOptions) -> list:
    """Every cell's trials (in :func:`run_factorial`'s order); the recoveries-off cells'
    are those it runs first (:func:`_run_cells`)."""
    tasks = []
    for cell in cells():
        st = cell_settings(opts.settings, cell["goal"], cell["behaviours"])
        cfg = {"mission": cell["mission"], "controller": cell["controller"]}
        labels = {"goal": cell["goal"], "behaviours": cell["behaviours"]}
        tasks += make_tasks("approach", [cfg], opts.trials, opts.seed, st, labels=labels)
    return tasks


def run_factorial(opts: RunOptions) -> tuple[list[dict], dict, float]:
    """Every cell, ``opts.trials`` paired trials each; returns (rows, summary, wall seconds)."""
    t0 = time.perf_counter()
    rows = _run_cells(factorial_tasks(opts), opts)
    summary = summarize_factorial(rows, opts)
    wall = time.perf_counter() - t0
    if opts.out_dir is not None:
        title = (
            f"Factorial: decision layer x controller x DWB goal behaviour x recoveries, {opts.trials} paired "
            f"trials per cell, seed {opts.seed}\n\nSettings (besides the two factors): {describe(opts.settings)}"
        )
        write_results(opts.out_dir, rows, summary, factorial_md(summary), title, compress=True)
        if opts.plots:
            from plansys.apps.socialnav import plots

            plots.tau_distributions(
                [r for r in rows if r["success"]],
                opts.out_dir / "tau_per_cell.png",
                key=cell_label,
                order=[cell_label(c) for c in cells()],
                title="τ per factorial cell (successful trials)",
            )
    return rows, summary, wall


def _run_cells(tasks: list, opts: RunOptions) -> list[dict]:
    """The cells' rows in task order: the recoveries-off cells first; a recoveries-on trial
    whose off twin (same cell otherwise, same world) never had its controller fail is that
    twin's row (reused), since the recovery behaviours act only when the controller fails:
    the same run, not run twice. The others run."""
    cache = {} if opts.cache is None else opts.cache
    off = [t for t in tasks if dict(t.labels)["behaviours"] == "off"]
    on = [t for t in tasks if dict(t.labels)["behaviours"] == "on"]
    by_off = dict(zip((_twin_id(t) for t in off), off))
    off_rows = run_tasks(off, opts.jobs, opts.progress, opts.scheduler, cache, queue=opts.queue)
    for t in on:
        twin = by_off[_twin_id(t)]
        row = cache.get(twin.key()) if twin.deterministic and t.deterministic else None
        if row is not None and row.get("controller_failures") == 0:
            cache.setdefault(t.key(), row)
    on_rows = run_tasks(on, opts.jobs, opts.progress, opts.scheduler, cache, queue=opts.queue)
    done = dict(zip(map(id, off), off_rows)) | dict(zip(map(id, on), on_rows))
    return [done[id(t)] for t in tasks]


def _twin_id(task: Any) -> str:
    """A factorial task without its recoveries setting: its off and on versions share it."""
    settings = [(k, v) for k, v in task.settings if k != "nav_recoveries"]
    labels = [(k, v) for k, v in task.labels if k != "behaviours"]
    return json.dumps([task.scenario, task.config, task.index, task.seed, settings, labels], default=str)


def cell_label(row: dict) -> str:
    return f"{row['mission'].upper()}+{row['controller'].upper()} goal {row['goal']}, recoveries {row['behaviours']}"


def _tau_counted(row: dict) -> float:
    """τ with failures counted: a failed trial takes the whole time limit."""
    return float(row["tau"]) if row["success"] else TIME_LIMIT_S


def _tau_ended(row: dict) -> float:
    """τ until the mission ended, success or not: a failed trial counts until the decision
    layer gave up (PDDL replans until its limit, a behaviour tree fails at the first failure)."""
    return float(row["tau"]) if row["success"] else float(row["tau_notice"])


def summarize_factorial(rows: list[dict], opts: RunOptions) -> dict:
    out_cells = []
    for cell in cells():
        group = [r for r in rows if all(r[k] == v for k, v in cell.items())]
        ok = [r for r in group if r["success"]]
        st = study_values.TABLE1[(cell["mission"], cell["controller"])]["tau"]
        tau = summarize(r["tau"] for r in ok)
        lo, hi = study_interval(*st)
        slo, shi = sd_interval(st[1])
        mean_in = tau["mean"] is not None and lo <= tau["mean"] <= hi
        sd_in = tau["sd"] is not None and tau["n"] >= 2 and slo <= tau["sd"] <= shi
        failures: dict[str, int] = {}
        for r in group:
            if not r["success"]:
                failures[_failure_kind(r)] = failures.get(_failure_kind(r), 0) + 1
        out_cells.append(
            {
                **cell,
                "trials": len(group),
                "success_rate": round(len(ok) / len(group), 6) if group else 0.0,
                "failures": dict(sorted(failures.items())),
                "collisions": sum(int(r["collisions"]) for r in group),
                "tau": tau,
                "tau_quantiles": quantiles(r["tau"] for r in ok),
                "tau_failures_counted": summarize(_tau_counted(r) for r in group),
                "tau_until_end": summarize(_tau_ended(r) for r in group),
                "tau_notice": summarize(r["tau_notice"] for r in ok),
                "time_not_moving": summarize(r["time_not_moving"] for r in ok),
                "recoveries": summarize(r.get("recoveries", 0) for r in group),
                "recoveries_total": sum(int(r.get("recoveries", 0)) for r in group),
                "replans_total": sum(int(r.get("replans", 0)) for r in group),
                "study_tau": list(st),
                "study_tau_ci95": [round(lo, 6), round(hi, 6)],
                "study_sd_ci95": [round(slo, 6), round(shi, 6)],
                "reaches_study_mean": mean_in,
                "reaches_study_sd": sd_in,
                "reaches_study": mean_in and sd_in,
            }
        )
    pairs = factorial_pairs(rows)
    return {
        "scenario": "factorial",
        "seed": opts.seed,
        "trials_per_cell": opts.trials,
        "time_limit_s": TIME_LIMIT_S,
        "settings": opts.settings.to_dict(),
        "cells": out_cells,
        "paired": pairs,
        "reaching_cells": [cell_label(c) for c in out_cells if c["reaches_study"]],
    }


def _failure_kind(row: dict) -> str:
    if int(row.get("collisions", 0)) > 0:
        return "collision"
    if row.get("status") == "timeout":
        return "time limit"
    return "navigation failed"


def _pair(left: list[dict], right: list[dict]) -> dict:
    a = {r["trial"]: r for r in left}
    b = {r["trial"]: r for r in right}
    common = sorted(set(a) & set(b))
    both = [i for i in common if a[i]["success"] and b[i]["success"]]
    only_a = sum(1 for i in common if a[i]["success"] and not b[i]["success"])
    only_b = sum(1 for i in common if b[i]["success"] and not a[i]["success"])
    return {
        "pairs": len(common),
        "both_succeeded": len(both),
        "only_left_succeeded": only_a,
        "only_right_succeeded": only_b,
        "neither": len(common) - len(both) - only_a - only_b,
        "success_p": mcnemar_exact(only_a, only_b),
        "tau_both_succeeded": paired([a[i]["tau"] for i in both], [b[i]["tau"] for i in both]),
        "tau_failures_counted": paired(
            [_tau_counted(a[i]) for i in common], [_tau_counted(b[i]) for i in common]
        ),
        "tau_until_end": paired([_tau_ended(a[i]) for i in common], [_tau_ended(b[i]) for i in common]),
    }


def factorial_pairs(rows: list[dict]) -> list[dict]:
    """PDDL − BT per (controller, goal, recoveries) and DWB − TEB per (mission, goal, recoveries)."""

    def select(**where: str) -> list[dict]:
        return [r for r in rows if all(r[k] == v for k, v in where.items())]

    out = []
    for c in CONTROLLERS:
        for g in GOALS:
            for rec in RECOVERIES:
                entry = {"difference": "pddl - bt", "controller": c, "goal": g, "behaviours": rec}
                entry |= _pair(
                    select(mission="pddl", controller=c, goal=g, behaviours=rec),
                    select(mission="bt", controller=c, goal=g, behaviours=rec),
                )
                study = study_values.TABLE1[("pddl", c)]["tau"][0] - study_values.TABLE1[("bt", c)]["tau"][0]
                entry["study_gap"] = round(study, 6)
                out.append(entry)
    for m in MISSIONS:
        for g in GOALS:
            for rec in RECOVERIES:
                entry = {"difference": "dwb - teb", "mission": m, "goal": g, "behaviours": rec}
                entry |= _pair(
                    select(mission=m, controller="dwb", goal=g, behaviours=rec),
                    select(mission=m, controller="teb", goal=g, behaviours=rec),
                )
                study = study_values.TABLE1[(m, "dwb")]["tau"][0] - study_values.TABLE1[(m, "teb")]["tau"][0]
                entry["study_gap"] = round(study, 6)
                out.append(entry)
    # Holm over the family of τ tests (failures counted) and the family of success tests
    for key, family in (
        ("tau_p_holm", "tau_failures_counted"),
        ("tau_end_p_holm", "tau_until_end"),
        ("success_p_holm", "success_p"),
    ):
        ps = [(e[family]["t_p"] if isinstance(e[family], dict) else e[family]) for e in out]
        for e, adj in zip(out, holm(ps)):
            e[key] = None if adj is None else float(f"{adj:.6g}")
    return out


def _diff(d: dict) -> str:
    if d.get("mean") is None:
        return "–"
    lo, hi = d["ci95"]
    return f"{d['mean']:+.3g} [{lo:+.3g}, {hi:+.3g}]"


def factorial_md(summary: dict) -> str:
    """The cells, the paired differences and which cell reaches the study's τ and spread."""
    lines = [
        "| cell | success | τ (s) mean (sd) | τ quantiles 5/25/50/75/95 | τ, failures at the limit | "
        "τ, failures until given up | standing still (s) | recoveries (total) | collisions | failures | study τ | "
        "reaches study mean / sd |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in summary["cells"]:
        q = c["tau_quantiles"]
        qs = "–" if q["q50"] is None else "/".join(f"{q[k]:.0f}" for k in ("q5", "q25", "q50", "q75", "q95"))
        fails = ", ".join(f"{k} {v}" for k, v in c["failures"].items()) or "–"
        st = c["study_tau"]
        lines.append(
            f"| {cell_label(c)} | {c['success_rate']:.2f} | {mean_sd(c['tau'])} | {qs} | {mean_sd(c['tau_failures_counted'])} | "
            f"{mean_sd(c['tau_until_end'])} | {mean_sd(c['time_not_moving'])} | {c['recoveries_total']} | {c['collisions']} | {fails} | "
            f"{st[0]:g} ({st[1]:g}) | {'yes' if c['reaches_study_mean'] else 'no'} / "
            f"{'yes' if c['reaches_study_sd'] else 'no'} |"
        )
    reaching = summary["reaching_cells"]
    lines += [
        "",
        "A cell reaches the study when its τ mean lies in the study's 95 % interval of the mean and its sd "
        "in the study's 95 % chi-square interval of the sd (100 trials). "
        + (
            "Cells that reach it: " + "; ".join(reaching) + "."
            if reaching
            else "No cell reaches both the study's τ and its spread."
        ),
        "",
        "Paired differences (same world per trial index): τ over the pairs where both succeeded; with failures "
        f"counted as the {summary['time_limit_s']:g} s limit; and with failures counted until the decision layer "
        "gave up (paired t-tests, each family Holm-adjusted over its "
        f"{len(summary['paired'])} comparisons); success by an exact McNemar test (Holm-adjusted).",
        "",
        "| difference | where | pairs | both ok / only left / only right / neither | τ, both ok (s) | "
        "τ, failures at the limit (s), p | τ, failures until given up (s), p | success p | study gap (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for p in summary["paired"]:
        where = p.get("controller") or p.get("mission")
        lines.append(
            f"| {p['difference'].upper()} | {where.upper()}, goal {p['goal']}, recoveries {p['behaviours']} | "
            f"{p['pairs']} | {p['both_succeeded']} / {p['only_left_succeeded']} / {p['only_right_succeeded']} / "
            f"{p['neither']} | {_diff(p['tau_both_succeeded'])} | {_diff(p['tau_failures_counted'])}, "
            f"{format_p(p['tau_p_holm'])} | {_diff(p['tau_until_end'])}, {format_p(p['tau_end_p_holm'])} | "
            f"{format_p(p['success_p_holm'])} | {p['study_gap']:+.2f} |"
        )
    return "\n".join(lines) + "\n"


def cell_of(summary: dict, **where: Any) -> dict:
    return next(c for c in summary["cells"] if all(c[k] == v for k, v in where.items()))
