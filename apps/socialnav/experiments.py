"""The study's experiments: trial runner, parallel workers, per-trial rows, summaries.

Why this design:

* **Determinism independent of workers.** Every trial's seed is derived from
  ``(seed, configuration, trial index)`` by hashing (:func:`trial_seed`), never from a
  worker id or the order in which workers finish; rows are re-sorted by (configuration,
  index). The same seed therefore gives the same ``trials.csv`` and the same metric
  summaries whatever ``--jobs`` is. (CPU seconds and peak memory are *measurements* of the
  machine, reported beside the results; they naturally differ between runs.)
* **One process per worker, fork-started**, each trial a pure function of its task, so a
  worker can run any trial; the parent only collects results and draws the progress bar.
* The study's numbers (:mod:`study_values`) are written beside ours in ``summary.md``.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from plansys.apps.socialnav import study_values
from plansys.apps.socialnav.stats import summarize

APPROACH_METRICS = ("tau", "d_t", "d_min", "psi_personal", "psi_intimate")
# the authors' variants (social cost under the robot centre), compared with the same study values
AUTHORS_VARIANTS = {"psi_personal_costmap": "psi_personal", "psi_intimate_costmap": "psi_intimate"}
DIALOG_METRICS = ("psi_personal", "psi_intimate", "d_min")


def trial_seed(seed: int, config: dict, index: int) -> int:
    """A 63-bit seed from (seed, configuration, trial index): stable across processes and runs."""
    key = json.dumps([int(seed), sorted(config.items()), int(index)], sort_keys=True, default=str)
    return int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "big") >> 1


@dataclass(frozen=True, slots=True)
class Task:
    scenario: str  # "approach" | "dialog"
    config: tuple[tuple[str, Any], ...]  # sorted (key, value) pairs: hashable, picklable
    index: int
    seed: int

    @property
    def config_dict(self) -> dict:
        return dict(self.config)


def make_tasks(scenario: str, configs: Iterable[dict], trials: int, seed: int) -> list[Task]:
    tasks = []
    for cfg in configs:
        items = tuple(sorted(cfg.items()))
        for i in range(trials):
            tasks.append(Task(scenario, items, i, trial_seed(seed, cfg, i)))
    return tasks


def _run_task(task: Task) -> dict:
    """Worker body: run one trial, measure its CPU time, return a flat row (+ series)."""
    import resource

    cpu0 = time.process_time()
    wall0 = time.perf_counter()
    from plansys.apps.socialnav import scenarios

    fn = scenarios.approach_trial if task.scenario == "approach" else scenarios.dialog_trial
    row = fn(seed=task.seed, **task.config_dict)
    for k in [k for k in row if k.startswith("_")]:
        row.pop(k)
    row.update(task.config_dict)
    row["trial"] = task.index
    row["seed"] = task.seed
    row["cpu_s"] = time.process_time() - cpu0
    row["wall_s"] = time.perf_counter() - wall0
    row["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return row


def run_tasks(tasks: list[Task], jobs: int = 1, progress: bool = True) -> list[dict]:
    """Run every task on ``jobs`` worker processes (1: in this process); rows in task order."""
    jobs = max(1, min(int(jobs), len(tasks) or 1))
    results: list[dict | None] = [None] * len(tasks)
    bar = _Progress(len(tasks), enabled=progress)
    try:
        if jobs == 1:
            for i, t in enumerate(tasks):
                results[i] = _run_task(t)
                bar.advance()
        else:
            import multiprocessing as mp

            ctx = mp.get_context("fork")
            with ctx.Pool(jobs, maxtasksperchild=None) as pool:
                for i, row in pool.imap_unordered(_indexed, list(enumerate(tasks)), chunksize=1):
                    results[i] = row
                    bar.advance()
    finally:
        bar.close()
    return [r for r in results if r is not None]


def _indexed(item: tuple[int, Task]) -> tuple[int, dict]:
    i, task = item
    return i, _run_task(task)


class _Progress:
    """A progress bar on stderr (rich when it is a terminal, a plain counter otherwise)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.done, self.enabled = total, 0, enabled and total > 0
        self._rich = None
        self._t0 = time.perf_counter()
        if self.enabled and sys.stderr.isatty():
            from rich.progress import Progress

            self._rich = Progress(transient=True)
            self._rich.start()
            self._task = self._rich.add_task("trials", total=total)

    def advance(self) -> None:
        self.done += 1
        if not self.enabled:
            return
        if self._rich is not None:
            self._rich.advance(self._task)
        elif self.done == self.total or self.done % max(1, self.total // 20) == 0:
            el = time.perf_counter() - self._t0
            print(f"trials {self.done}/{self.total} ({el:.1f} s)", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._rich is not None:
            self._rich.stop()


# ---------------------------------------------------------------------------
# Scenario 1: approach and return
# ---------------------------------------------------------------------------
def approach_configs(missions: list[str], controllers: list[str]) -> list[dict]:
    return [{"mission": m, "controller": c} for m in missions for c in controllers]


def summarize_approach(rows: list[dict]) -> list[dict]:
    out = []
    for key in _config_keys(rows, ("mission", "controller")):
        group = [r for r in rows if (r["mission"], r["controller"]) == key]
        ok = [r for r in group if r["success"]]
        entry: dict[str, Any] = {
            "mission": key[0],
            "controller": key[1],
            "trials": len(group),
            "success_rate": round(len(ok) / len(group), 6) if group else 0.0,
        }
        for m in (*APPROACH_METRICS, *AUTHORS_VARIANTS):
            entry[m] = summarize(r[m] for r in ok)
        entry["reaction_first_command_s"] = summarize(r.get("reaction_first_command_s") for r in group)
        entry["cpu_s"] = round(sum(r["cpu_s"] for r in group), 3)
        entry["peak_rss_mb"] = round(max(r["peak_rss_mb"] for r in group), 1)
        entry["study"] = {m: list(v) for m, v in study_values.TABLE1.get(key, {}).items()}
        out.append(entry)
    return out


def approach_table_md(summary: list[dict]) -> str:
    """Table-1-style markdown: ours as mean (sd) [95 % CI] beside the study's mean (sd)."""
    lines = [
        "| metric | "
        + " | ".join(f"{s['mission'].upper()}+{s['controller'].upper()} ours | study" for s in summary)
        + " |",
        "|---" * (1 + 2 * len(summary)) + "|",
    ]
    for m in APPROACH_METRICS:
        cells = []
        for s in summary:
            st = study_values.TABLE1.get((s["mission"], s["controller"]), {}).get(m)
            cells += [_fmt(s[m]), f"{st[0]:g} ({st[1]:g})" if st else "–"]
        lines.append(f"| {study_values.METRIC_LABELS[m]} | " + " | ".join(cells) + " |")
    for m, base in AUTHORS_VARIANTS.items():
        cells = []
        for s in summary:
            st = study_values.TABLE1.get((s["mission"], s["controller"]), {}).get(base)
            cells += [_fmt(s[m]), f"{st[0]:g} ({st[1]:g})" if st else "–"]
        lines.append(
            f"| {study_values.METRIC_LABELS[base]}, authors' costmap variant | " + " | ".join(cells) + " |"
        )
    lines.append("| success rate | " + " | ".join(f"{s['success_rate']:.2f} | –" for s in summary) + " |")
    lines.append("| CPU s (all trials) | " + " | ".join(f"{s['cpu_s']:.1f} | –" for s in summary) + " |")
    lines.append(
        "| peak RSS MB (worker) | " + " | ".join(f"{s['peak_rss_mb']:.0f} | –" for s in summary) + " |"
    )
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# Scenario 2: dialog requests
# ---------------------------------------------------------------------------
def summarize_dialog(rows: list[dict]) -> list[dict]:
    out = []
    for key in _config_keys(rows, ("mission", "adaptive")):
        all_trials = [r for r in rows if (r["mission"], r["adaptive"]) == key]
        group = [r for r in all_trials if r["success"]]  # metrics over completed trials only
        entry: dict[str, Any] = {
            "mission": key[0],
            "adaptive": bool(key[1]),
            "trials": len(all_trials),
            "success_rate": round(len(group) / len(all_trials), 6) if all_trials else 0.0,
            "controller": all_trials[0].get("controller", "teb") if all_trials else None,
        }
        for m in DIALOG_METRICS:
            entry[m] = summarize(r[m] for r in group)
        n_inter = max((len(r["per_interaction"]) for r in group), default=0)
        per = []
        for i in range(n_inter):
            vals = [r["per_interaction"][i] for r in group if i < len(r["per_interaction"])]
            per.append(
                {
                    "interaction": vals[0]["interaction"],
                    "psi_personal": summarize(v["psi_personal"] for v in vals),
                    "psi_intimate": summarize(v["psi_intimate"] for v in vals),
                    "distance": summarize(v["distance"] for v in vals),
                }
            )
        entry["per_interaction"] = per
        entry["cpu_s"] = round(sum(r["cpu_s"] for r in all_trials), 3)
        entry["peak_rss_mb"] = round(max(r["peak_rss_mb"] for r in all_trials), 1)
        out.append(entry)
    return out


def dialog_table_md(summary: list[dict]) -> str:
    lines = [
        "| configuration | Ψ personal (%) | Ψ intimate (%) | d_min (m) | success rate |",
        "|---|---|---|---|---|",
    ]
    for s in summary:
        name = f"{s['mission'].upper()} {'adaptive' if s['adaptive'] else 'ignores requests'}"
        lines.append(
            f"| {name} | {_fmt(s['psi_personal'])} | {_fmt(s['psi_intimate'])} | {_fmt(s['d_min'])} "
            f"| {s['success_rate']:.2f} |"
        )
    lines += ["", "The study reports scenario 2 as a figure (fig. 14), without a table of numbers.", ""]
    lines += [
        "",
        "Per interaction (Ψ against the person's current zones; distance = mean robot-person distance):",
        "",
        "| configuration | interaction | Ψ personal (%) | Ψ intimate (%) | distance (m) |",
        "|---|---|---|---|---|",
    ]
    for s in summary:
        name = f"{s['mission'].upper()} {'adaptive' if s['adaptive'] else 'ignores'}"
        for p in s["per_interaction"]:
            lines.append(
                f"| {name} | {p['interaction']} | {_fmt(p['psi_personal'])} | {_fmt(p['psi_intimate'])} | {_fmt(p['distance'])} |"
            )
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# Writing results
# ---------------------------------------------------------------------------
SERIES_KEYS = ("series", "trajectory", "per_interaction", "interaction_windows")


def write_results(out_dir: Path, rows: list[dict], summary: list[dict], table_md: str, title: str) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    flat = [{k: v for k, v in r.items() if k not in SERIES_KEYS} for r in rows]
    cols: list[str] = []
    for r in flat:
        cols += [k for k in r if k not in cols]
    with open(out_dir / "trials.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for r in flat:
            w.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in r.items()})
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out_dir / "summary.md").write_text(f"# {title}\n\n{table_md}")


def _config_keys(rows: list[dict], names: tuple[str, ...]) -> list[tuple]:
    seen: list[tuple] = []
    for r in rows:
        k = tuple(r[n] for n in names)
        if k not in seen:
            seen.append(k)
    return seen


def _fmt(s: dict) -> str:
    if s.get("mean") is None:
        return "–"
    lo, hi = s["ci95"]
    return f"{s['mean']:.3g} ({s['sd']:.2g}) [{lo:.3g}, {hi:.3g}]"


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------------------
# Whole experiments (what the CLI runs)
# ---------------------------------------------------------------------------
def with_bt_rate(configs: list[dict], bt_rate: float | str) -> list[dict]:
    """Give BT configurations a tick rate other than the study's 1 Hz.

    The rate enters a configuration (and so its trial seeds) only when it differs from the
    default, so results with the default stay identical to runs made before the option.
    """
    if bt_rate == 1.0:
        return configs
    return [dict(c, rate=bt_rate) if c.get("mission") == "bt" else c for c in configs]


def _bt_rate_label(bt_rate: float | str) -> str:
    return "event-driven" if bt_rate == "event" else f"{float(bt_rate):g} Hz"


def run_approach_experiment(
    missions: list[str],
    controllers: list[str],
    trials: int,
    seed: int = 0,
    jobs: int = 1,
    out_dir: Path | None = None,
    plots: bool = True,
    progress: bool = True,
    bt_rate: float | str = 1.0,
) -> tuple[list[dict], list[dict], float]:
    """Scenario 1 for every mission x controller; returns (rows, summary, wall seconds)."""
    t0 = time.perf_counter()
    tasks = make_tasks(
        "approach", with_bt_rate(approach_configs(missions, controllers), bt_rate), trials, seed
    )
    rows = run_tasks(tasks, jobs, progress)
    summary = summarize_approach(rows)
    wall = time.perf_counter() - t0
    if out_dir is not None:
        title = (
            f"Scenario 1 (approach and return): {trials} trials per configuration, seed {seed}, "
            f"BT ticked at {_bt_rate_label(bt_rate)}"
        )
        write_results(out_dir, rows, summary, approach_table_md(summary), title)
        if plots:
            from plansys.apps.socialnav import plots as _plots
            from plansys.apps.socialnav.world_setup import PERSON_XY

            _plots.approach_plots(rows, out_dir, [PERSON_XY])
    return rows, summary, wall


def run_dialog_experiment(
    missions: list[str],
    adaptive: list[bool],
    trials: int,
    seed: int = 0,
    jobs: int = 1,
    out_dir: Path | None = None,
    plots: bool = True,
    progress: bool = True,
    controller: str = "teb",
    bt_rate: float | str = 1.0,
) -> tuple[list[dict], list[dict], float]:
    """Scenario 2 for every mission x (adaptive, ignoring); returns (rows, summary, wall seconds)."""
    t0 = time.perf_counter()
    configs = with_bt_rate(
        [{"mission": m, "adaptive": a, "controller": controller} for m in missions for a in adaptive], bt_rate
    )
    rows = run_tasks(make_tasks("dialog", configs, trials, seed), jobs, progress)
    summary = summarize_dialog(rows)
    wall = time.perf_counter() - t0
    if out_dir is not None:
        title = (
            f"Scenario 2 (dialog: 2x move away, 3x get close): {trials} trials per configuration, "
            f"seed {seed}, controller {controller}, BT ticked at {_bt_rate_label(bt_rate)}"
        )
        write_results(out_dir, rows, summary, dialog_table_md(summary), title)
        if plots:
            from plansys.apps.socialnav import plots as _plots
            from plansys.apps.socialnav.world_setup import PERSON_XY

            _plots.dialog_plots(rows, summary, out_dir, [PERSON_XY])
    return rows, summary, wall
