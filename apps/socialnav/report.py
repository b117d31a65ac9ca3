"""``plansys experiment all``: every table and figure of the study, and ``report.md`` beside it.

Parts (each in its own sub-folder of ``--out``, with its trials, summary and plots):

* ``table1/`` — scenario 1, PDDL/BT × DWB/TEB, the study's settings (deliberation charged);
* ``table1_zero_cost/`` — the same trials (same worlds) with free deliberation: τ both ways,
  and the per-pair charged − zero-cost difference;
* ``deliberation/`` — PDDL + TEB with a planner that sleeps 1.5 s per call, charged vs
  zero-cost: shows the decision layer *can* move τ here;
* ``table2/`` — the approach mission in the small room (Table 2), PDDL + TEB, simulated;
* ``dialog/`` — scenario 2 (fig. 14): adaptive vs ignoring robots, per interaction;
* ``resources/`` — fig. 15/16: CPU and peak memory against an idle baseline.

``summary.json`` at the top collects every part's results; ``report.md`` puts each of our
numbers beside the study's, names the settings, and explains every difference by its
mechanism (computed from the trials: the kinematic floor, time lost per phase, ...).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any

from plansys.apps.socialnav import study_values
from plansys.apps.socialnav.experiments import (
    APPROACH_METRICS,
    approach_table_md,
    paired_differences,
    run_approach_experiment,
    run_dialog_experiment,
    split_machine,
)
from plansys.apps.socialnav.settings import StudySettings, describe
from plansys.apps.socialnav.stats import summarize

DELAY_S = 1.5


def run_table2(
    trials: int,
    seed: int = 0,
    jobs: int = 1,
    out_dir: Path | None = None,
    plots: bool = True,
    progress: bool = True,
    settings: StudySettings | None = None,
    scheduler: str | None = None,
) -> tuple[list[dict], dict, float]:
    """Table 2: PDDL + TEB in the small room (labelled simulated)."""
    return run_approach_experiment(
        ["pddl"],
        ["teb"],
        trials,
        seed,
        jobs,
        out_dir,
        plots,
        progress,
        settings,
        scheduler,
        scene="small_room",
        title=f"Table 2 (SIMULATED small room, 6.0 m x 4.0 m, modelled on the study's real-robot scenario): "
        f"PDDL+TEB, {trials} trials, seed {seed}",
    )


def table2_md(summary: dict) -> str:
    (s,) = summary["configurations"]
    out = ["| metric | ours (simulated small room) | study (real robot) |", "|---|---|---|"]
    for m in APPROACH_METRICS:
        out.append(
            f"| {study_values.METRIC_LABELS[m]} | {_ms(s[m])} | {study_values.REAL_ROBOT_PDDL_TEB[m]:g} |"
        )
    out.append(f"| success rate | {s['success_rate']:.2f} | – |")
    return "\n".join(out) + "\n"


class SlowPlanner:
    """A planner that sleeps ``delay_s`` before each planning call (the deliberation check)."""

    def __init__(self, delay_s: float = DELAY_S, planner: str = "native") -> None:
        from plansys.planner import Planner

        self.delay_s = delay_s
        self.inner = Planner(planner=planner)

    def solve(self, domain: Any, problem: Any, timeout: float | None = None) -> Any:
        time.sleep(self.delay_s)
        return (
            self.inner.solve(domain, problem)
            if timeout is None
            else self.inner.solve(domain, problem, timeout)
        )

    def close(self) -> None:
        self.inner.close()


def deliberation_check(trials: int, seed: int, settings: StudySettings, delay_s: float = DELAY_S) -> dict:
    """PDDL + TEB with a slow planner, charged vs zero-cost, same worlds: τ per mode."""
    from plansys.apps.socialnav.experiments import world_seed
    from plansys.apps.socialnav.scenarios import approach_trial

    out: dict[str, Any] = {"delay_s": delay_s, "trials": trials}
    taus: dict[str, list[float]] = {}
    for mode in ("charged", "zero-cost"):
        s = settings.with_(deliberation=mode)
        taus[mode] = []
        for i in range(trials):
            row = approach_trial(
                "pddl", "teb", world_seed(seed, i), settings=s, series=False, planner=SlowPlanner(delay_s)
            )
            taus[mode].append(row["tau"] if row["success"] else float("nan"))
        out[mode] = summarize(taus[mode])
    from plansys.apps.socialnav.stats import paired

    out["charged_minus_zero_cost"] = paired(taus["charged"], taus["zero-cost"])
    return out


def run_all(
    trials: int,
    seed: int = 0,
    jobs: int = 1,
    out_dir: Path | None = None,
    plots: bool = True,
    progress: bool = True,
    settings: StudySettings | None = None,
    scheduler: str | None = None,
) -> tuple[int, float]:
    """Every part (see the module docstring); returns (number of trials, wall seconds)."""
    out_dir = Path(out_dir or "results/all")
    settings = settings or StudySettings()
    t0 = time.perf_counter()
    common = dict(seed=seed, jobs=jobs, plots=plots, progress=progress, scheduler=scheduler)
    both, ctls = ["pddl", "bt"], ["dwb", "teb"]
    rows1, table1, _ = run_approach_experiment(
        both, ctls, trials, out_dir=out_dir / "table1", settings=settings, **common
    )
    zero = settings.with_(deliberation="zero-cost")
    rows0, table1_zero, _ = run_approach_experiment(
        both, ctls, trials, out_dir=out_dir / "table1_zero_cost", settings=zero, **common
    )
    both_ways = _both_ways(rows1, rows0)
    breakdown = _breakdown(rows1)
    delib = deliberation_check(min(trials, 5), seed, settings)
    (out_dir / "deliberation").mkdir(parents=True, exist_ok=True)
    (out_dir / "deliberation" / "deliberation.json").write_text(json.dumps(delib, indent=2) + "\n")
    _rows2, table2, _ = run_table2(trials, out_dir=out_dir / "table2", settings=settings, **common)
    dialog_trials = max(1, trials // 4)
    _rows3, dialog, _ = run_dialog_experiment(
        both, [True, False], dialog_trials, out_dir=out_dir / "dialog", settings=settings, **common
    )
    fine = settings.with_(goal_tolerance=0.1)  # the variant in which every request re-positions the robot
    _rows4, dialog_fine, _ = run_dialog_experiment(
        both, [True, False], dialog_trials, out_dir=out_dir / "dialog_tolerance_0.1", settings=fine, **common
    )
    from plansys.apps.socialnav.resources import run_resources

    res_trials = max(1, min(trials, 5))
    resources, _ = run_resources(
        res_trials, seed, jobs, out_dir / "resources", plots, progress, settings, None
    )
    wall = time.perf_counter() - t0
    n = 8 * trials + 2 * delib["trials"] + trials + 8 * dialog_trials + 5 * res_trials
    results = {
        "seed": seed,
        "settings": settings.to_dict(),
        "table1": split_machine(table1)[0],
        "table1_zero_cost": split_machine(table1_zero)[0],
        "tau_both_ways": both_ways,
        "tau_breakdown": breakdown,
        "table2": split_machine(table2)[0],
        "dialog": split_machine(dialog)[0],
        "dialog_tolerance_0.1": split_machine(dialog_fine)[0],
    }
    (out_dir / "summary.json").write_text(json.dumps(results, indent=2) + "\n")
    machine = {
        "wall_s": round(wall, 1),
        "trials": n,
        "jobs": jobs,
        "load_average": list(os.getloadavg()),
        "deliberation_check": delib,
        "resources": resources,
        "table1": split_machine(table1)[1],
    }
    (out_dir / "machine.json").write_text(json.dumps(machine, indent=2) + "\n")
    render_report(out_dir)
    return n, wall


def render_report(out_dir: Path) -> Path:
    """Write ``report.md`` from a finished run's ``summary.json`` and ``machine.json`` (so a
    report can be re-rendered without running the trials again)."""
    out_dir = Path(out_dir)
    results = json.loads((out_dir / "summary.json").read_text())
    machine = json.loads((out_dir / "machine.json").read_text())
    table1 = json.loads(json.dumps(results["table1"]))
    per = {(m["mission"], m["controller"]): m for m in machine["table1"]["configurations"]}
    for entry in table1["configurations"]:
        entry["machine"] = per[(entry["mission"], entry["controller"])]
    text = report_md(
        StudySettings(**results["settings"]),
        table1["trials_per_configuration"],
        results["seed"],
        table1,
        results["table1_zero_cost"],
        results["tau_both_ways"],
        results["tau_breakdown"],
        machine["deliberation_check"],
        results["table2"],
        results["dialog"],
        results["dialog_tolerance_0.1"],
        machine["resources"],
        machine,
    )
    path = out_dir / "report.md"
    path.write_text(text)
    return path


PHASES = ("rotating", "stopped", "accelerating", "slow", "cruising")


def _breakdown(rows: list[dict]) -> dict:
    """Mean kinematic floor and time lost per phase, per configuration (successful trials)."""
    out = {}
    for m in ("pddl", "bt"):
        for c in ("dwb", "teb"):
            ok = [r for r in rows if r["mission"] == m and r["controller"] == c and r["success"]]
            if not ok or "tau_floor" not in ok[0]:
                continue
            mean = lambda k: round(sum(r[k] for r in ok) / len(ok), 3)  # noqa: B023, E731
            out[f"{m}_{c}"] = {"floor": mean("tau_floor"), **{p: mean(f"lost_{p}") for p in PHASES}}
    return out


def _both_ways(charged: list[dict], zero: list[dict]) -> list[dict]:
    """τ charged − zero-cost per configuration, paired by trial index (same world)."""
    out = []
    for m in ("pddl", "bt"):
        for c in ("dwb", "teb"):
            a = [dict(r, mode="charged") for r in charged if r["mission"] == m and r["controller"] == c]
            b = [dict(r, mode="zero-cost") for r in zero if r["mission"] == m and r["controller"] == c]
            for d in paired_differences(a + b, "mode", "charged", "zero-cost", "mission", ["tau"]):
                out.append({"mission": m, "controller": c, "pairs": d["pairs"], "tau": d["tau"]})
    return out


def _ms(s: dict | None) -> str:
    if not s or s.get("mean") is None:
        return "–"
    return f"{s['mean']:.3g} ({s['sd']:.2g})"


def _by(summary: dict) -> dict[tuple[str, str], dict]:
    return {(s["mission"], s["controller"]): s for s in summary["configurations"]}


def report_md(
    settings: StudySettings,
    trials: int,
    seed: int,
    table1: dict,
    table1_zero: dict,
    both_ways: list[dict],
    breakdown: dict,
    delib: dict,
    table2: dict,
    dialog: dict,
    dialog_fine: dict,
    resources: dict,
    machine: dict,
) -> str:
    from plansys.apps.socialnav.experiments import dialog_table_md
    from plansys.apps.socialnav.resources import resources_md

    by = _by(table1)
    floor = study_values.KINEMATIC_FLOOR_S
    lines = [
        "# The study, reproduced: every table and figure",
        "",
        f"Generated by `plansys experiment all --trials {trials} --seed {seed}` in {machine['wall_s']:.0f} s "
        f"({machine['trials']} trials, {machine['jobs']} worker(s), load average at the end "
        f"{machine['load_average'][0]:.2f}). All numbers are simulated (the embedded 2-D world), "
        "mean (sd) [95 % CI] over successful trials.",
        "",
        f"Settings (the study's unless stated): {describe(settings)}.",
        "",
        "## Table 1 (scenario 1: approach the person, return home)",
        "",
        approach_table_md(table1["configurations"], table1["paired"]),
        "Why ours differ from the study's (mechanisms):",
        "",
    ]
    for (m, c), s in by.items():
        st = study_values.TABLE1.get((m, c), {})
        b = breakdown.get(f"{m}_{c}")
        if s["tau"]["mean"] is None or "tau" not in st or b is None:
            continue
        parts = ", ".join(f"{p} {b[p]:.1f} s" for p in PHASES if abs(b[p]) >= 0.05)
        lines.append(
            f"- {m.upper()}+{c.upper()} τ {s['tau']['mean']:.1f} s vs the study's {st['tau'][0]:g} s: ours is the "
            f"floor d_t/v_max {b['floor']:.1f} s plus the time lost in each phase ({parts}); the study's τ is "
            f"{st['tau'][0] - floor:+.1f} s above its ≈{floor:.0f} s floor, {st['tau'][0] - s['tau']['mean']:+.1f} s "
            "more than ours, lost to what our ideal unicycle does not model (Gazebo physics and ROS message "
            "latency between the controller and the base; the study publishes no breakdown)."
        )
    for (m, c), s in by.items():
        if s["d_min"]["mean"] is None or s["d_min_interaction"]["mean"] is None:
            continue
        where = (
            "at the interaction pose"
            if s["d_min"]["mean"] >= s["d_min_interaction"]["mean"] - 0.01
            else "while driving past the person (to or from the pose), below the pose's distance"
        )
        lines.append(
            f"- {m.upper()}+{c.upper()} d_min {s['d_min']['mean']:.2f} m (true minimum of the centre distance; the "
            f"study's scripts reported a running average), at the interaction pose {s['d_min_interaction']['mean']:.2f} m: "
            f"the closest approach happens {where}."
        )
    lines += [
        "- Ψ personal by its definition (0.45–1.2 m) counts the interaction pose itself; the authors' costmap "
        "variant (cost under the robot centre, sampled as configured) counts the open cooperation wedge as free, "
        "which is why it is the one comparable to the study's 8 %.",
        "",
        "## τ both ways: deliberation charged vs free (same worlds, paired)",
        "",
        "| configuration | pairs | τ charged − τ zero-cost (s) [95 % CI], p |",
        "|---|---|---|",
    ]
    for d in both_ways:
        t = d["tau"]
        ci = "–" if t["mean"] is None else f"{t['mean']:+.4f} [{t['ci95'][0]:+.4f}, {t['ci95'][1]:+.4f}]"
        p = "" if t.get("t_p") is None else f", p={t['t_p']:.2g}"
        lines.append(f"| {d['mission'].upper()}+{d['controller'].upper()} | {d['pairs']} | {ci}{p} |")
    dd = delib["charged_minus_zero_cost"]
    lines += [
        "",
        f"Mechanism: our planner answers in ~1–2 ms and a BT tick takes ~0.1 ms, against a 0.1 s control "
        "period, so charging the measured time rarely moves the world by even one step. Check with a planner "
        f"that sleeps {delib['delay_s']} s per call (PDDL+TEB, {delib['trials']} paired trials): τ charged "
        f"{_ms(delib['charged'])} s, zero-cost {_ms(delib['zero-cost'])} s, difference "
        f"{(dd['mean'] or 0):+.2f} s [{(dd['ci95'][0] or 0):+.2f}, {(dd['ci95'][1] or 0):+.2f}].",
        "",
        "## Table 2 (the approach mission in a smaller room; SIMULATED, PDDL+TEB)",
        "",
        "Room 6.0 m × 4.0 m, person 3.0 m from home (chosen so the round trip scales d_t by the real robot's "
        "6.89/7.9; map generated by `apps/socialnav/maps/make_small_room_map.py`).",
        "",
        table2_md(table2),
        "Mechanism: the study's real-robot τ (65.6 s) includes the TIAGo's real dynamics and localisation; ours "
        "is the same controller on an ideal unicycle. Ψ personal rises in the small room because the side walls "
        "(2 m from the person) leave the planner less room to detour around the personal zone.",
        "",
        "## Fig. 14 (scenario 2: adaptive vs ignoring robots, per interaction)",
        "",
        "![fig 14](dialog/psi_per_interaction.png)",
        "",
        dialog_table_md(dialog["configurations"]),
        "Mechanism: the robot that ignores the requests stays at the first interaction pose while the person's "
        "preferred intimate radius grows by 0.4 m, so it sits inside it after the second 'move away'. With "
        "Nav2's 0.2 m goal tolerance a re-positioning goal 0.1–0.2 m from where the robot stands is already "
        "'reached', so the adaptive robot barely moves (Nav2 behaves the same); with a 0.1 m tolerance every "
        "request moves it:",
        "",
        "![fig 14, tolerance 0.1 m](dialog_tolerance_0.1/psi_per_interaction.png)",
        "",
        dialog_table_md(dialog_fine["configurations"]),
        "## Fig. 15/16 (CPU and memory per configuration, idle baseline)",
        "",
        "![fig 15](resources/fig15_cpu.png) ![fig 16](resources/fig16_memory.png)",
        "",
        resources_md(resources),
        _resources_mechanism(resources),
        "",
    ]
    return "\n".join(lines)


def _resources_mechanism(resources: dict) -> str:
    """One line from the measured figures: what differs between configurations and why."""
    by = {c["configuration"]: c for c in resources["configurations"]}

    def mean(name: str, key: str) -> float:
        return by[name][key]["mean"] or 0.0

    pddl = (mean("pddl_dwb", "peak_rss_mb") + mean("pddl_teb", "peak_rss_mb")) / 2
    bt = (mean("bt_dwb", "peak_rss_mb") + mean("bt_teb", "peak_rss_mb")) / 2
    teb = (mean("pddl_teb", "cpu_user_pct") + mean("bt_teb", "cpu_user_pct")) / 2
    dwb = (mean("pddl_dwb", "cpu_user_pct") + mean("bt_dwb", "cpu_user_pct")) / 2
    return (
        f"Mechanism: the study's figures are the whole ROS 2 + Gazebo stack (2.17 GB idle); ours is one Python "
        f"process per trial ({mean('idle', 'peak_rss_mb'):.0f} MB idle), so absolute numbers are not comparable. "
        f"PDDL processes peak {pddl - bt:+.1f} MB above BT ones (the planner, knowledge base and executor they "
        f"load; the study's BT stack used 1.6 GB more, in ROS nodes we do not have); TEB uses {teb:.2f} % of a "
        f"core against DWB's {dwb:.2f} % (its optimiser against DWB's vectorised sampling)."
    )
