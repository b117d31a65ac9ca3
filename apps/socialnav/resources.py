"""Fig. 15/16: CPU (user / system) and peak memory per configuration against an idle baseline.

Why fresh processes: a process's peak resident memory only ever grows, so a worker that ran
a BT trial after a PDDL one would report the larger of both. Every trial here runs in its
own spawned interpreter (imports, world and mission built inside it), and the idle
baseline is measured the same way in the same run: the same world stepped with no mission.

What the numbers mean: the study measured the whole ROS 2 + Gazebo stack in real time. Our
stack runs faster than real time, so CPU is reported as the share of one core the trial
would use *if it ran in real time*: CPU seconds (user, system) per simulated second × 100.
Memory is the process's peak RSS (Python, numpy, the planner, the world), not a ROS stack.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from plansys.apps.socialnav.settings import StudySettings, describe

if TYPE_CHECKING:
    from plansys.apps.socialnav.experiments import RunOptions
from plansys.apps.socialnav.stats import mean_sd, summarize

CONFIGS = [
    {"scenario": "idle", "config": {"controller": "dwb"}},
    {"scenario": "approach", "config": {"mission": "pddl", "controller": "dwb"}},
    {"scenario": "approach", "config": {"mission": "pddl", "controller": "teb"}},
    {"scenario": "approach", "config": {"mission": "bt", "controller": "dwb"}},
    {"scenario": "approach", "config": {"mission": "bt", "controller": "teb"}},
]


def label(c: dict) -> str:
    cfg = c["config"]
    if c["scenario"] == "idle":
        return "idle"
    return f"{cfg['mission']}_{cfg['controller']}"


def run_resources(opts: RunOptions) -> tuple[dict, float]:
    """``opts.trials`` fresh-process trials per configuration (idle baseline included), on
    ``opts.jobs`` local processes (a Dask scheduler is not used: the measurement is of this
    machine)."""
    import multiprocessing as mp

    from plansys.apps.socialnav.experiments import Progress, Task, world_seed

    trials, seed, jobs, out_dir = opts.trials, opts.seed, opts.jobs, opts.out_dir

    # not "measured": without a warm-up a process's first planning call includes its imports,
    # and charging those would lengthen the trial this process happens to measure
    settings = opts.settings
    if settings.deliberation == "measured":
        settings = settings.with_(deliberation="modelled")
    st = tuple(sorted(settings.to_dict().items()))
    tasks = [
        (label(c), Task(c["scenario"], tuple(sorted(c["config"].items())), i, world_seed(seed, i), st))
        for c in CONFIGS
        for i in range(trials)
    ]
    t0 = time.perf_counter()
    rows: list[dict | None] = [None] * len(tasks)
    bar = Progress(len(tasks), enabled=opts.progress)
    ctx = mp.get_context("spawn")
    with ctx.Pool(max(1, jobs), maxtasksperchild=1) as pool:
        for i, row in pool.imap_unordered(_measure, list(enumerate(t for _, t in tasks)), chunksize=1):
            rows[i] = dict(row, configuration=tasks[i][0])
            bar.advance()
    bar.close()
    wall = time.perf_counter() - t0
    summary = summarize_resources([r for r in rows if r is not None], trials, seed, settings)
    if opts.ros2_traffic:  # the network column, measured now (network.json beside, as measured apart)
        from plansys.apps.socialnav.network import measure_network, write_network

        traffic = measure_network(trials, seed)
        summary["ros2_traffic"] = traffic["configurations"]
        if out_dir is not None:
            write_network(traffic, out_dir)
    if out_dir is not None:
        from plansys.apps.socialnav.network import with_network

        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "resources.json").write_text(json.dumps(summary, indent=2) + "\n")
        (out_dir / "resources.md").write_text(
            f"# Resources per configuration (fig. 15/16), {trials} fresh-process trials each\n\n"
            f"Settings: {describe(settings)}\n\n{resources_md(with_network(summary, out_dir))}"
        )
        if opts.plots:
            from plansys.apps.socialnav import plots as _plots

            _plots.resource_bars(summary, out_dir)
    return summary, wall


def _measure(item: tuple[int, Any]) -> tuple[int, dict]:
    """One trial in this (fresh) process: CPU user/system per simulated second, peak RSS."""
    import resource

    from plansys.apps.socialnav import scenarios
    from plansys.apps.socialnav.experiments import run_task

    i, task = item
    scenarios.skip_warm_up()  # an idle or BT process must not load the planner for a PDDL warm-up
    row = run_task(task)
    usage = resource.getrusage(resource.RUSAGE_SELF)  # the whole process: imports included
    sim = float(row.get("tau") or 0.0) or 1e-9
    return i, {
        "success": bool(row["success"]),
        "sim_s": sim,
        "cpu_user_pct": 100.0 * row["cpu_user_s"] / sim,
        "cpu_system_pct": 100.0 * row["cpu_system_s"] / sim,
        "process_cpu_user_s": usage.ru_utime,
        "process_cpu_system_s": usage.ru_stime,
        "peak_rss_mb": _peak_rss_mb(usage.ru_maxrss),
        "wall_s": row["wall_s"],
    }


def _peak_rss_mb(ru_maxrss_kb: int) -> float:
    """This process's peak RSS since its exec: Linux's VmHWM (ru_maxrss survives exec, so in a
    spawned child it would report the larger parent's peak), else ru_maxrss."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return ru_maxrss_kb / 1024.0


def summarize_resources(rows: list[dict], trials: int, seed: int, settings: StudySettings) -> dict:
    from plansys.apps.socialnav import study_values

    out = []
    for c in CONFIGS:
        name = label(c)
        group = [r for r in rows if r["configuration"] == name]
        entry = {
            "configuration": name,
            "trials": len(group),
            "cpu_user_pct": summarize(r["cpu_user_pct"] for r in group),
            "cpu_system_pct": summarize(r["cpu_system_pct"] for r in group),
            "peak_rss_mb": summarize(r["peak_rss_mb"] for r in group),
        }
        if name != "idle":
            m, ctl = name.split("_")
            entry["study_cpu_user_pct"] = study_values.CPU_USER_PCT.get((m, ctl))
            entry["study_memory_gb"] = study_values.MEMORY_GB.get(m)
        else:
            entry["study_memory_gb"] = study_values.MEMORY_GB["idle"]
        out.append(entry)
    return {
        "seed": seed,
        "trials_per_configuration": trials,
        "settings": settings.to_dict(),
        "configurations": out,
    }


def resources_md(summary: dict) -> str:
    idle = next(c for c in summary["configurations"] if c["configuration"] == "idle")
    base = idle["peak_rss_mb"]["mean"] or 0.0
    lines = [
        "CPU: % of one core if the trial ran in real time (CPU s per simulated s × 100); memory: peak RSS "
        "of the trial's own process. The study measured the whole ROS 2 + Gazebo stack.",
        "",
        "| configuration | CPU user % | CPU system % | study CPU user % | peak RSS MB | above idle MB | study memory GB "
        "| DDS kB/s (ours) | study network kB/s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    traffic = summary.get("ros2_traffic") or {}
    for c in summary["configurations"]:
        rss = c["peak_rss_mb"]["mean"] or 0.0
        name = c["configuration"]
        dds = _dds_cell(traffic[name]) if name in traffic else "–"
        lines.append(
            f"| {name} | {mean_sd(c['cpu_user_pct'])} | {mean_sd(c['cpu_system_pct'])} | "
            f"{c.get('study_cpu_user_pct') if c.get('study_cpu_user_pct') is not None else '–'} | "
            f"{mean_sd(c['peak_rss_mb'])} | {rss - base:+.1f} | {c.get('study_memory_gb', '–')} | {dds} | "
            f"{_study_network(name)} |"
        )
    lines += [
        "",
        "DDS kB/s (ours): our transport, not the study's: ROS 2 Kilted's Fast DDS between `plansys sim approach "
        "--ros2` and the trial's mission process, every byte on a private namespace's loopback (no shared "
        "memory), per sim second of one approach trial (= kB/s at real time); discovery included. "
        + _traffic_source(summary)
        + " The study's network figure is its whole system's outgoing traffic (Gazebo, Nav2, the decision layer).",
    ]
    return "\n".join(lines) + "\n"


def _dds_cell(entry: dict) -> str:
    """kB per sim second: mean (sd) over the trials, and how many succeeded when not all."""
    cell = f"{entry['kb_per_sim_s']:.1f}"
    n = entry.get("trials", 1)
    if n > 1:
        cell += f" ({entry.get('kb_per_sim_s_sd', 0.0):.1f})"
    if entry.get("successes", n) < n:
        cell += f", {entry['successes']}/{n} succeeded"
    return cell


def _traffic_source(summary: dict) -> str:
    traffic = summary.get("ros2_traffic") or {}
    if not traffic:
        return (
            "Not measured in this run: add `--ros2-traffic`, or run `plansys experiment network --out` this "
            "folder (needs plansys[ros2] and root)."
        )
    n = max((e.get("trials", 1) for e in traffic.values()), default=1)
    how = (
        f"Measured apart by `plansys experiment network` ({summary['ros2_traffic_source']} beside this report)"
        if summary.get("ros2_traffic_source")
        else "Measured with `--ros2-traffic`"
    )
    return f"{how}: {n} trial(s) per configuration, mean (sd)."


def _study_network(configuration: str) -> str:
    from plansys.apps.socialnav import study_values

    lo_hi = study_values.NETWORK_KBPS.get(configuration.split("_")[0])
    return "–" if lo_hi is None or configuration == "idle" else f"{lo_hi[0]}–{lo_hi[1]}"
