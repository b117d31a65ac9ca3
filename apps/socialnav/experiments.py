"""The study's experiments: paired trials, parallel workers, per-trial rows, summaries.

Why this design:

* **Paired trials.** Trial *i* of every configuration gets the same world seed,
  :func:`world_seed` of ``(seed, i)`` only: the same person heading, people and noise for
  PDDL and BT, DWB and TEB, whatever the tick rates or other settings. Differences between
  configurations are then measured per pair (:func:`paired_differences`: mean, 95 % CI
  and paired tests), which resolves effects far below the trial-to-trial spread. The
  decision layers draw no random numbers of their own (the native planner and the trees
  are deterministic); one that does must seed itself from :func:`mission_seed`, a
  separate stream, so it cannot disturb the world's.
* **Determinism independent of workers.** Rows are sorted back into task order, so the
  same seed gives the same ``trials.csv`` and summaries with any ``--jobs`` or a Dask
  cluster (``--scheduler``). Machine measurements (CPU, memory, wall time, reaction time)
  are reported beside the results, never mixed into them. The default deliberation mode,
  ``modelled``, charges a deterministic cost model, so results are byte-identical; with
  ``deliberation="measured"`` the simulated world itself depends on the measured wall time
  (by design) and is not.
* **One process per worker, fork-started**, each trial a pure function of its task.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from plansys.apps.socialnav import study_values
from plansys.apps.socialnav.settings import StudySettings, describe
from plansys.apps.socialnav.stats import format_p, holm, paired, summarize

APPROACH_METRICS = ("tau", "d_t", "d_min", "psi_personal", "psi_intimate")
# variants of a study metric, each compared with the same study value: (study metric, label)
VARIANTS = {
    "d_min_interaction": ("d_min", "d_min at the interaction pose"),
    "psi_personal_costmap_study": ("psi_personal", "authors' costmap variant at 1 Hz (as the study)"),
    "psi_intimate_costmap_study": ("psi_intimate", "authors' costmap variant at 1 Hz (as the study)"),
    "psi_personal_costmap": ("psi_personal", "authors' costmap variant at 10 Hz"),
    "psi_intimate_costmap": ("psi_intimate", "authors' costmap variant at 10 Hz"),
}
DIALOG_METRICS = ("psi_personal", "psi_intimate", "d_min")
# further per-trial columns summarised per configuration (τ to the notice, d_t on the believed
# pose, time standing still); psi_columns(): every Ψ variant (plansys.skills.navigation.psi)
EXTRA_METRICS = ("tau_notice", "d_t_localised", "time_not_moving")
INTIMATE_RADIUS, ROBOT_RADIUS = 0.45, 0.22


def psi_columns() -> tuple[str, ...]:
    """The Ψ variant columns of a trial row (% and seconds; imported when needed: numpy)."""
    from plansys.skills.navigation.psi import VARIANT_KEYS

    return (*VARIANT_KEYS, *(k + "_s" for k in VARIANT_KEYS))


MEASURED = ("cpu_s", "cpu_user_s", "cpu_system_s", "wall_s", "peak_rss_mb", "charged_s")


def _hash(*parts: Any) -> int:
    key = json.dumps(parts, sort_keys=True, default=str)
    return int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "big") >> 1


def world_seed(seed: int, index: int) -> int:
    """The world of trial ``index``: a 63-bit seed from (seed, index) only (paired design)."""
    return _hash("world", int(seed), int(index))


def mission_seed(seed: int, config: dict, index: int) -> int:
    """A separate stream for a decision layer's own randomness (none of ours draws any)."""
    return _hash("mission", int(seed), sorted(config.items()), int(index))


@dataclass(frozen=True, slots=True)
class RunOptions:
    """How to run an experiment, whichever it is: trials per configuration, seed, workers
    (``jobs`` local processes or a Dask ``scheduler``), where to write (``out_dir``; None:
    nowhere), PNG ``plots``, a ``progress`` bar, and the study ``settings``. Every runner
    (:func:`run_approach_experiment`, :func:`run_dialog_experiment`, ``report.run_table2``,
    ``report.run_all``, ``resources.run_resources``) takes one, so a new knob is added once."""

    trials: int
    seed: int = 0
    jobs: int = 1
    out_dir: Path | None = None
    plots: bool = True
    progress: bool = True
    settings: StudySettings = field(default_factory=StudySettings)
    scheduler: str | None = None
    ros2_traffic: bool = False  # resources: also each configuration's DDS traffic through ROS 2
    cache: dict | None = None  # rows of trials already run (task key -> row), shared by the parts of a run
    queue: Any = None  # a trial_queue.TrialQueue shared by the parts of a run (None: a pool per call)

    def with_(self, **changes: Any) -> RunOptions:
        return replace(self, **changes)


@dataclass(frozen=True, slots=True)
class Task:
    scenario: str  # "approach" | "dialog" | "idle"
    config: tuple[tuple[str, Any], ...]  # sorted (key, value) pairs: hashable, picklable
    index: int
    seed: int  # the world seed
    settings: tuple[tuple[str, Any], ...] = ()
    labels: tuple[tuple[str, Any], ...] = ()  # added to the row, not given to the trial (e.g. a cell's name)

    @property
    def config_dict(self) -> dict:
        return dict(self.config)

    def key(self) -> str:
        """What determines the trial's result (labels do not): equal keys, equal rows."""
        return json.dumps([self.scenario, self.config, self.index, self.seed, self.settings], default=str)

    @property
    def deterministic(self) -> bool:
        return dict(self.settings).get("deliberation") != "measured"


def make_tasks(
    scenario: str,
    configs: Iterable[dict],
    trials: int,
    seed: int,
    settings: StudySettings | None = None,
    first: int = 0,
    labels: dict | None = None,
) -> list[Task]:
    """``trials`` tasks per configuration (trial indices ``first``...), each configuration's
    settings those of its controller (:meth:`StudySettings.for_controller`), ``labels`` added
    to every row."""
    base = settings or StudySettings()
    lab = tuple(sorted((labels or {}).items()))
    out = []
    for cfg in configs:
        st = base.for_controller(cfg["controller"]) if "controller" in cfg else base
        st_items = tuple(sorted(st.to_dict().items()))
        out += [
            Task(scenario, tuple(sorted(cfg.items())), i, world_seed(seed, i), st_items, lab)
            for i in range(first, first + trials)
        ]
    return out


def run_task(task: Task) -> dict:
    """Worker body: run one trial, measure its CPU time and memory, return a flat row."""
    import resource

    from plansys.apps.socialnav import scenarios

    scenarios.warm_up()
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    wall0 = time.perf_counter()
    settings = StudySettings(**dict(task.settings))
    if task.scenario == "idle":
        row = scenarios.idle_trial(seed=task.seed, settings=settings, **task.config_dict)
    else:
        fn = scenarios.approach_trial if task.scenario == "approach" else scenarios.dialog_trial
        row = fn(seed=task.seed, settings=settings, **task.config_dict)
    for k in [k for k in row if k.startswith("_")]:
        row.pop(k)
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    row.update(task.config_dict)
    row.update(dict(task.labels))
    row["trial"] = task.index
    row["seed"] = task.seed
    row["cpu_user_s"] = r1.ru_utime - r0.ru_utime
    row["cpu_system_s"] = r1.ru_stime - r0.ru_stime
    row["cpu_s"] = row["cpu_user_s"] + row["cpu_system_s"]
    row["wall_s"] = time.perf_counter() - wall0
    row["peak_rss_mb"] = r1.ru_maxrss / 1024.0
    return row


def run_tasks(
    tasks: list[Task],
    jobs: int = 1,
    progress: bool = True,
    scheduler: str | None = None,
    cache: dict | None = None,
    queue: Any = None,
) -> list[dict]:
    """Run every task on ``jobs`` local worker processes (1: in this process), on the Dask
    cluster at ``scheduler`` (``tcp://HOST:PORT``) or on ``queue`` (a
    :class:`~plansys.apps.socialnav.trial_queue.TrialQueue` the parts of a run share);
    rows come back in task order.

    A trial is a pure function of its task (unless its deliberation is ``measured``), so
    tasks with equal keys run once and share the row, as do tasks found in ``cache`` (a dict
    of task key -> row that this call also fills): a row that was not run for this task has
    ``reused`` True (its CPU figures are the original run's)."""
    cache = {} if cache is None else cache
    first: dict[str, int] = {}
    todo: list[int] = []
    for i, t in enumerate(tasks):
        if not t.deterministic:
            todo.append(i)
            continue
        k = t.key()
        if k in cache or k in first:
            continue
        first[k] = i
        todo.append(i)
    if queue is not None and not scheduler:
        bar = Progress(len(todo), enabled=progress)
        try:
            fresh = queue.rows([tasks[i] for i in todo], bar.advance)
        finally:
            bar.close()
    else:
        fresh = _run_all([tasks[i] for i in todo], jobs, progress, scheduler)
    ran: dict[int, dict] = {}
    for i, row in zip(todo, fresh):
        ran[i] = row
        if tasks[i].deterministic:
            own = {k for k, _ in tasks[i].labels} | {"reused"}
            cache[tasks[i].key()] = {k: v for k, v in row.items() if k not in own}
    out = []
    for i, t in enumerate(tasks):
        if i in ran:
            row = dict(ran[i], reused=False)
        else:
            row = dict(cache[t.key()], reused=True)
            row.update(t.config_dict)
            row.update(dict(t.labels))
            row["trial"], row["seed"] = t.index, t.seed
        out.append(row)
    return out


def _run_all(tasks: list[Task], jobs: int, progress: bool, scheduler: str | None) -> list[dict]:
    if not tasks:
        return []
    if scheduler:
        from plansys.apps.socialnav.cluster import run_on_cluster

        return run_on_cluster(tasks, scheduler, run_task, Progress(len(tasks), enabled=progress))
    jobs = max(1, min(int(jobs), len(tasks) or 1))
    results: list[dict | None] = [None] * len(tasks)
    bar = Progress(len(tasks), enabled=progress)
    try:
        if jobs == 1:
            for i, t in enumerate(tasks):
                results[i] = run_task(t)
                bar.advance()
        else:
            import multiprocessing as mp

            from plansys.apps.socialnav import scenarios

            scenarios.warm_up()  # once here, inherited by every forked worker (not once per worker)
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
    return i, run_task(task)


class Progress:
    """A progress bar on stderr (rich when it is a terminal, a plain counter otherwise)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.done, self.enabled = total, 0, enabled and total > 0
        self._rich = None
        self._t0 = time.perf_counter()
        if self.enabled and sys.stderr.isatty():
            from rich.progress import Progress as RichProgress

            self._rich = RichProgress(transient=True)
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
# Summaries
# ---------------------------------------------------------------------------
def _config_keys(rows: list[dict], names: tuple[str, ...]) -> list[tuple]:
    seen: list[tuple] = []
    for r in rows:
        k = tuple(r[n] for n in names)
        if k not in seen:
            seen.append(k)
    return seen


def _machine(group: list[dict]) -> dict:
    """Machine measurements of a group of trials (never part of the seed-determined results)."""
    sim = sum(r.get("tau") or 0.0 for r in group)
    cpu = sum(r["cpu_s"] for r in group)
    return {
        "cpu_s": round(cpu, 3),
        "cpu_user_s": round(sum(r["cpu_user_s"] for r in group), 3),
        "cpu_system_s": round(sum(r["cpu_system_s"] for r in group), 3),
        "wall_s": round(sum(r["wall_s"] for r in group), 3),
        "sim_per_wall": round(sim / max(1e-9, sum(r["wall_s"] for r in group)), 1),
        "peak_rss_mb": round(max(r["peak_rss_mb"] for r in group), 1),
        "charged_s": summarize(r.get("charged_s") for r in group),
        "reaction_first_command_s": summarize(r.get("reaction_first_command_s") for r in group),
    }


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
            "collisions": sum(int(r["collisions"]) for r in group),
        }
        for m in (*APPROACH_METRICS, *VARIANTS, *EXTRA_METRICS):
            entry[m] = summarize(r.get(m) for r in ok)
        entry["psi_variants"] = {k: summarize(r.get(k) for r in ok) for k in psi_columns()}
        entry["trials_base_within_intimate"] = sum(
            1 for r in ok if r["d_min"] < INTIMATE_RADIUS + ROBOT_RADIUS
        )  # the centre came closer than 0.45 + 0.22 m: some part of the base was inside the intimate circle
        entry["tau_notice_whole_seconds"] = sum(
            1 for r in ok if abs(r["tau_notice"] - round(r["tau_notice"])) < 1e-6
        )
        entry["tau_whole_seconds"] = sum(1 for r in ok if abs(r["tau"] - round(r["tau"])) < 1e-6)
        entry["study"] = {m: list(v) for m, v in study_values.TABLE1.get(key, {}).items()}
        entry["machine"] = _machine(group)
        out.append(entry)
    return out


def paired_differences(
    rows: list[dict], by: str, a: str, b: str, within: str, metrics: Iterable[str]
) -> list[dict]:
    """Per-pair ``a − b`` of each metric (pairs: same trial index, same ``within`` value,
    both trials successful), e.g. by="mission", a="pddl", b="bt", within="controller"."""
    out = []
    for w in sorted({r[within] for r in rows}, key=str):
        left = {r["trial"]: r for r in rows if r[by] == a and r[within] == w and r["success"]}
        right = {r["trial"]: r for r in rows if r[by] == b and r[within] == w and r["success"]}
        common = sorted(set(left) & set(right))
        if not common:
            continue
        entry: dict[str, Any] = {"difference": f"{a} - {b}", within: w, "pairs": len(common)}
        for m in metrics:
            entry[m] = paired([left[i][m] for i in common], [right[i][m] for i in common])
        out.append(entry)
    return out


def approach_pairs(rows: list[dict]) -> list[dict]:
    missions = {r["mission"] for r in rows}
    controllers = {r["controller"] for r in rows}
    metrics = (*APPROACH_METRICS, *VARIANTS)
    out = []
    if {"pddl", "bt"} <= missions:
        out += paired_differences(rows, "mission", "pddl", "bt", "controller", metrics)
    if {"dwb", "teb"} <= controllers:
        out += paired_differences(rows, "controller", "dwb", "teb", "mission", metrics)
    return out


def _fmt(s: dict | None) -> str:
    if not s or s.get("mean") is None:
        return "–"
    lo, hi = s["ci95"]
    return f"{s['mean']:.3g} ({s['sd']:.2g}) [{lo:.3g}, {hi:.3g}]"


def _fmt_diff(s: dict, p_adjusted: float | None = None) -> str:
    if s.get("mean") is None:
        return "–"
    lo, hi = s["ci95"]
    p = "" if p_adjusted is None else f", p {format_p(p_adjusted)}"
    return f"{s['mean']:+.3g} [{lo:+.3g}, {hi:+.3g}]{p}"


def approach_table_md(summary: list[dict], pairs: list[dict] | None = None) -> str:
    """Table-1-style markdown: ours as mean (sd) [95 % CI] beside the study's mean (sd), then
    the paired differences (mean [95 % CI], paired t-test p)."""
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
    for m, (base, label) in VARIANTS.items():
        cells = []
        for s in summary:
            st = study_values.TABLE1.get((s["mission"], s["controller"]), {}).get(base)
            cells += [_fmt(s[m]), f"{st[0]:g} ({st[1]:g})" if st else "–"]
        lines.append(f"| {study_values.METRIC_LABELS[base]}, {label} | " + " | ".join(cells) + " |")
    lines.append("| success rate | " + " | ".join(f"{s['success_rate']:.2f} | –" for s in summary) + " |")
    lines.append("| collisions | " + " | ".join(f"{s['collisions']} | –" for s in summary) + " |")
    lines.append(
        "| CPU s, all trials (machine) | "
        + " | ".join(f"{s['machine']['cpu_s']:.1f} | –" for s in summary)
        + " |"
    )
    lines.append(
        "| charged deliberation s/trial (machine) | "
        + " | ".join(f"{_fmt(s['machine']['charged_s'])} | –" for s in summary)
        + " |"
    )
    text = "\n".join(lines) + "\n"
    if pairs:
        family = [p[m].get("t_p") for p in pairs for m in APPROACH_METRICS]
        adjusted = iter(holm(family))
        text += (
            "\nPaired differences (same world per trial index; mean [95 % CI], paired t-test p, Holm-adjusted "
            f"over the {sum(x is not None for x in family)} tests of this table; no p where every difference is 0):\n\n"
        )
        text += "| difference | pairs | " + " | ".join(
            study_values.METRIC_LABELS[m] for m in APPROACH_METRICS
        )
        text += " |\n|---|---|" + "---|" * len(APPROACH_METRICS) + "\n"
        for p in pairs:
            where = p.get("controller") or p.get("mission")
            text += f"| {p['difference'].upper()} ({str(where).upper()}) | {p['pairs']} | "
            text += " | ".join(_fmt_diff(p[m], next(adjusted)) for m in APPROACH_METRICS) + " |\n"
    return text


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
        entry["machine"] = _machine(all_trials)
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
LABEL_KEYS = (
    "mission",
    "controller",
    "adaptive",
    "goal",
    "behaviours",
    "knob",
    "dose",
    "variant",
    "master_seed",
)


def write_results(
    out_dir: Path, rows: list[dict], summary: dict, table_md: str, title: str, compress: bool = False
) -> None:
    """``trials.csv`` (one row per trial; ``trials.csv.gz`` with ``compress``, for the big
    sweeps), ``summary.json`` (seed-determined results: no machine measurement in it),
    ``machine.json`` (CPU, memory, wall, charged time), ``summary.md`` (title naming the
    settings, then the tables)."""
    import gzip
    import io

    out_dir.mkdir(parents=True, exist_ok=True)
    flat = [{k: v for k, v in r.items() if k not in SERIES_KEYS} for r in rows]
    cols: list[str] = []
    seen: set[str] = set()
    for r in flat:
        for k in r:
            if k not in seen:
                seen.add(k)
                cols.append(k)
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=cols)
    w.writeheader()
    for r in flat:
        w.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in r.items()})
    if compress:
        with gzip.GzipFile(out_dir / "trials.csv.gz", "wb", mtime=0) as fh:
            fh.write(buf.getvalue().encode())
    else:
        (out_dir / "trials.csv").write_text(buf.getvalue(), newline="")
    results, machine = split_machine(summary)
    machine["trials_run"] = sum(1 for r in rows if not r.get("reused"))
    machine["trials_reused"] = sum(1 for r in rows if r.get("reused"))
    machine["cpu_s_run"] = round(sum(r.get("cpu_s", 0.0) for r in rows if not r.get("reused")), 3)
    (out_dir / "summary.json").write_text(json.dumps(results, indent=2) + "\n")
    (out_dir / "machine.json").write_text(json.dumps(machine, indent=2) + "\n")
    (out_dir / "summary.md").write_text(f"# {title}\n\n{table_md}")


def split_machine(summary: dict) -> tuple[dict, dict]:
    """(results without machine measurements, the measurements per configuration)."""
    results = json.loads(json.dumps(summary))
    machine = []
    for entry in results.get("configurations", []):
        m = entry.pop("machine", None)
        if m is not None:
            machine.append({k: entry[k] for k in LABEL_KEYS if k in entry} | m)
    return results, {"configurations": machine}


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------------------
# Whole experiments (what the CLI runs)
# ---------------------------------------------------------------------------
def approach_configs(missions: list[str], controllers: list[str]) -> list[dict]:
    return [{"mission": m, "controller": c} for m in missions for c in controllers]


def approach_tasks(
    missions: list[str], controllers: list[str], opts: RunOptions, scene: str = "house"
) -> list[Task]:
    """The trials :func:`run_approach_experiment` runs (in its order)."""
    configs = approach_configs(missions, controllers)
    if scene != "house":
        configs = [dict(c, scene=scene) for c in configs]
    return make_tasks("approach", configs, opts.trials, opts.seed, opts.settings)


def dialog_tasks(
    missions: list[str], adaptive: list[bool], opts: RunOptions, controller: str = "teb"
) -> list[Task]:
    """The trials :func:`run_dialog_experiment` runs (in its order)."""
    configs = [{"mission": m, "adaptive": a, "controller": controller} for m in missions for a in adaptive]
    return make_tasks("dialog", configs, opts.trials, opts.seed, opts.settings)


def run_approach_experiment(
    missions: list[str],
    controllers: list[str],
    opts: RunOptions,
    scene: str = "house",
    title: str | None = None,
) -> tuple[list[dict], dict, float]:
    """Scenario 1 for every mission x controller; returns (rows, summary, wall seconds)."""
    trials, seed, settings, out_dir = opts.trials, opts.seed, opts.settings, opts.out_dir
    t0 = time.perf_counter()
    rows = run_tasks(
        approach_tasks(missions, controllers, opts, scene),
        opts.jobs,
        opts.progress,
        opts.scheduler,
        opts.cache,
        queue=opts.queue,
    )
    summary = {
        "scenario": "approach",
        "scene": scene,
        "seed": seed,
        "trials_per_configuration": trials,
        "settings": settings.to_dict(),
        "configurations": summarize_approach(rows),
        "paired": approach_pairs(rows),
    }
    wall = time.perf_counter() - t0
    if out_dir is not None:
        title = title or (
            f"Scenario 1 (approach and return, {scene}): {trials} trials per configuration, seed {seed}"
        )
        table = approach_table_md(summary["configurations"], summary["paired"])
        write_results(out_dir, rows, summary, table, f"{title}\n\nSettings: {describe(settings)}")
        if opts.plots:
            from plansys.apps.socialnav import plots as _plots
            from plansys.apps.socialnav.world_setup import scene_of

            _plots.approach_plots(rows, out_dir, [scene_of(scene).person_xy])
    return rows, summary, wall


def run_dialog_experiment(
    missions: list[str],
    adaptive: list[bool],
    opts: RunOptions,
    controller: str = "teb",
) -> tuple[list[dict], dict, float]:
    """Scenario 2 for every mission x (adaptive, ignoring); returns (rows, summary, wall seconds)."""
    trials, seed, settings, out_dir = opts.trials, opts.seed, opts.settings, opts.out_dir
    t0 = time.perf_counter()
    rows = run_tasks(
        dialog_tasks(missions, adaptive, opts, controller),
        opts.jobs,
        opts.progress,
        opts.scheduler,
        opts.cache,
        queue=opts.queue,
    )
    summary = {
        "scenario": "dialog",
        "seed": seed,
        "trials_per_configuration": trials,
        "controller": controller,
        "settings": settings.to_dict(),
        "configurations": summarize_dialog(rows),
    }
    wall = time.perf_counter() - t0
    if out_dir is not None:
        title = (
            f"Scenario 2 (dialog: 2x move away, 3x get close): {trials} trials per configuration, "
            f"seed {seed}, controller {controller}\n\nSettings: {describe(settings)}"
        )
        write_results(out_dir, rows, summary, dialog_table_md(summary["configurations"]), title)
        if opts.plots:
            from plansys.apps.socialnav import plots as _plots
            from plansys.apps.socialnav.world_setup import PERSON_XY

            _plots.dialog_plots(rows, summary["configurations"], out_dir, [PERSON_XY])
    return rows, summary, wall
