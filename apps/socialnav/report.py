"""``plansys experiment all``: every table and figure of the study, and ``report.md`` beside it.

Parts (each in its own sub-folder of ``--out``, with its trials, summary and plots):

* ``table1/`` — scenario 1, PDDL/BT × DWB/TEB, the study's settings (deliberation
  modelled: the deterministic cost model);
* ``table1_measured/``, ``table1_zero_cost/`` — the same trials (same worlds) with the
  measured wall time charged and with free deliberation: τ in every mode, and the per-pair
  differences (modelled − measured shows the cost model is faithful to the machine);
* ``deliberation/`` — PDDL + TEB with a planner that sleeps 1.5 s per call, measured vs
  zero-cost, and the cost model with a 1.5 s planning call: shows the decision layer *can*
  move τ here;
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
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from plansys.apps.socialnav import study_values
from plansys.apps.socialnav.deliberation import MODES
from plansys.apps.socialnav.experiments import (
    APPROACH_METRICS,
    RunOptions,
    approach_table_md,
    approach_tasks,
    dialog_tasks,
    paired_differences,
    run_approach_experiment,
    run_dialog_experiment,
    split_machine,
)
from plansys.apps.socialnav.settings import StudySettings, cost_text, describe
from plansys.apps.socialnav.stats import format_p, holm, mean_sd, summarize

DELAY_S = 1.5


def run_table2(opts: RunOptions) -> tuple[list[dict], dict, float]:
    """Table 2: PDDL + TEB in the small room (labelled simulated)."""
    return run_approach_experiment(
        ["pddl"],
        ["teb"],
        opts,
        scene="small_room",
        title=f"Table 2 (SIMULATED small room, 6.0 m x 4.0 m, modelled on the study's real-robot scenario): "
        f"PDDL+TEB, {opts.trials} trials, seed {opts.seed}",
    )


def table2_md(summary: dict) -> str:
    (s,) = summary["configurations"]
    out = ["| metric | ours (simulated small room) | study (real robot) |", "|---|---|---|"]
    for m in APPROACH_METRICS:
        out.append(
            f"| {study_values.METRIC_LABELS[m]} | {mean_sd(s[m])} | {study_values.REAL_ROBOT_PDDL_TEB[m]:g} |"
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
    """PDDL + TEB, same worlds: a planner that sleeps ``delay_s`` per call, measured vs
    zero-cost, and the cost model told that a planning call costs ``delay_s`` ("modelled")."""
    from plansys.apps.socialnav.experiments import world_seed
    from plansys.apps.socialnav.scenarios import approach_trial
    from plansys.apps.socialnav.stats import paired

    out: dict[str, Any] = {"delay_s": delay_s, "trials": trials}
    slow_model = settings.deliberation_costs.__class__.from_value(
        {**settings.deliberation_costs.to_dict(), "plan_call_ms": 1000.0 * delay_s}
    )
    variants = {
        "measured": (settings.with_(deliberation="measured"), True),
        "zero-cost": (settings.with_(deliberation="zero-cost"), True),
        "modelled": (settings.with_(deliberation="modelled", deliberation_costs=slow_model), False),
    }
    taus: dict[str, list[float]] = {}
    for mode, (s, sleeps) in variants.items():
        taus[mode] = []
        for i in range(trials):
            planner = SlowPlanner(delay_s) if sleeps else None
            row = approach_trial(
                "pddl", "teb", world_seed(seed, i), settings=s, series=False, planner=planner
            )
            taus[mode].append(row["tau"] if row["success"] else float("nan"))
        out[mode] = summarize(taus[mode])
    out["measured_minus_zero_cost"] = paired(taus["measured"], taus["zero-cost"])
    out["modelled_minus_zero_cost"] = paired(taus["modelled"], taus["zero-cost"])
    return out


def run_all(opts: RunOptions, knobs: list[str] | None = None, seeds: int = 5) -> tuple[int, float]:
    """Every part (see the module docstring); returns (number of trials, wall seconds).
    ``knobs``: the dose sweeps to run (None: every knob); ``seeds``: the robustness run's
    master seeds.

    The parts share one cache of finished trials: a trial asked for twice (Table 1's cells in
    the factorial, the dose sweeps' study settings, the robustness run's first master seed)
    runs once."""
    from plansys.apps.socialnav import dose as dose_sweeps
    from plansys.apps.socialnav import factorial, robustness, startup

    out_dir = Path(opts.out_dir or "results/all")
    opts = opts.with_(cache={} if opts.cache is None else opts.cache)
    trials, seed, settings = opts.trials, opts.seed, opts.settings
    load0 = list(os.getloadavg())
    t0 = time.perf_counter()
    with ExitStack() as stack:
        if opts.queue is None and opts.jobs > 1 and not opts.scheduler:
            from plansys.apps.socialnav.experiments import run_task
            from plansys.apps.socialnav.trial_queue import TrialQueue

            opts = opts.with_(queue=stack.enter_context(TrialQueue(opts.jobs, run_task)))
        both, ctls = ["pddl", "bt"], ["dwb", "teb"]
        mode_opts = {
            m: opts.with_(out_dir=out_dir / mode_key(m), settings=settings.with_(deliberation=m))
            for m in MODES
            if m != settings.deliberation
        }
        dialog_trials = max(1, trials // 4)
        dialog_opts = opts.with_(trials=dialog_trials, out_dir=out_dir / "dialog")
        fine = settings.with_(goal_tolerance=0.1)  # the variant in which every request re-positions the robot
        fine_opts = dialog_opts.with_(out_dir=out_dir / "dialog_tolerance_0.1", settings=fine)
        fac_opts = opts.with_(out_dir=out_dir / "factorial")
        dose_trials = max(1, trials // 5)
        dose_opts = {
            name: opts.with_(trials=dose_trials, out_dir=out_dir / "dose" / name)
            for name in knobs or list(dose_sweeps.KNOBS)
        }
        rob_opts = opts.with_(out_dir=out_dir / "robustness")
        if opts.queue is not None:  # every part's trials, in the order the parts ask for them
            plan = approach_tasks(both, ctls, opts)
            for m_opts in mode_opts.values():
                plan += approach_tasks(both, ctls, m_opts)
            plan += approach_tasks(["pddl"], ["teb"], opts, scene="small_room")  # Table 2
            plan += dialog_tasks(both, [True, False], dialog_opts)
            plan += dialog_tasks(both, [True, False], fine_opts)
            plan += [t for t in factorial.factorial_tasks(fac_opts) if dict(t.labels)["behaviours"] == "off"]
            for name, d_opts in dose_opts.items():
                plan += dose_sweeps.dose_tasks(name, d_opts)
            plan += robustness.robustness_tasks(rob_opts, seeds=seeds)
            cache = opts.cache
            opts.queue.submit([t for t in plan if not (t.deterministic and t.key() in cache)])
        walls: dict[str, float] = {}  # wall seconds per part (machine.json)
        rows1, table1, walls["table1"] = run_approach_experiment(
            both, ctls, opts.with_(out_dir=out_dir / "table1")
        )
        # the same trials in the other deliberation modes: τ every way (folders table1_<mode>)
        by_mode = {settings.deliberation: rows1}
        other_tables = {}
        for mode, m_opts in mode_opts.items():
            key = mode_key(mode)
            rows_m, other_tables[key], walls[key] = run_approach_experiment(both, ctls, m_opts)
            by_mode[mode] = rows_m
        modes = _tau_modes(by_mode)
        breakdown = _breakdown(rows1)
        delib = deliberation_check(min(trials, 5), seed, settings)
        (out_dir / "deliberation").mkdir(parents=True, exist_ok=True)
        (out_dir / "deliberation" / "deliberation.json").write_text(json.dumps(delib, indent=2) + "\n")
        _rows2, table2, walls["table2"] = run_table2(opts.with_(out_dir=out_dir / "table2"))
        _rows3, dialog, walls["dialog"] = run_dialog_experiment(both, [True, False], dialog_opts)
        _rows4, dialog_fine, walls["dialog_tolerance_0.1"] = run_dialog_experiment(
            both, [True, False], fine_opts
        )
        _rows5, fac, walls["factorial"] = factorial.run_factorial(fac_opts)
        doses = {}
        for name, d_opts in dose_opts.items():
            _r, doses[name], walls[f"dose/{name}"] = dose_sweeps.run_dose(name, d_opts)
        rob, walls["robustness"] = robustness.run_robustness(rob_opts, seeds=seeds)
    # the machine measurements last, when no trial worker is left running beside them
    from plansys.apps.socialnav.resources import run_resources

    res_trials = max(1, min(trials, 5))
    resources, walls["resources"] = run_resources(
        opts.with_(trials=res_trials, out_dir=out_dir / "resources", scheduler=None, queue=None)
    )
    cold = max(1, min(10, trials))
    t3, walls["table3"] = startup.run_table3(opts.with_(out_dir=out_dir / "table3", queue=None), cold=cold)
    wall = time.perf_counter() - t0
    n = (
        4 * len(MODES) * trials
        + 3 * delib["trials"]
        + trials
        + 8 * dialog_trials
        + 5 * res_trials
        + 16 * trials
        + sum(len(d["doses"]) * 4 * dose_trials for d in doses.values())
        + rob["trials"]
    )
    results = {
        "seed": seed,
        "settings": settings.to_dict(),
        "table1": split_machine(table1)[0],
        **{key: split_machine(t)[0] for key, t in other_tables.items()},
        "tau_modes": modes,
        "tau_breakdown": breakdown,
        "table2": split_machine(table2)[0],
        "dialog": split_machine(dialog)[0],
        "dialog_tolerance_0.1": split_machine(dialog_fine)[0],
        "factorial": fac,
        "dose": doses,
        "robustness": rob,
    }
    (out_dir / "summary.json").write_text(json.dumps(results, indent=2) + "\n")
    parts = {}
    for part in ("table1", *other_tables, "table2", "dialog", "dialog_tolerance_0.1", "factorial", "robustness",
                 *(f"dose/{k}" for k in doses)):  # fmt: skip
        f = out_dir / part / "machine.json"
        if f.exists():
            m = json.loads(f.read_text())
            parts[part] = {k: m.get(k) for k in ("trials_run", "trials_reused", "cpu_s_run")}
    machine = {
        "wall_s": round(wall, 1),
        "trials": n,
        "jobs": opts.jobs,
        "wall_s_per_part": {k: round(v, 1) for k, v in walls.items()},
        "cpu_per_part": parts,
        "load_average_start": load0,
        "load_average": list(os.getloadavg()),
        "deliberation_check": delib,
        "resources": resources,
        "table3": t3,
        "table1": split_machine(table1)[1],
        **{key: split_machine(t)[1] for key, t in other_tables.items()},
    }
    (out_dir / "machine.json").write_text(json.dumps(machine, indent=2) + "\n")
    render_report(out_dir)
    return n, wall


def render_report(out_dir: Path) -> Path:
    """Write ``report.md`` from a finished run's ``summary.json`` and ``machine.json`` (so a
    report can be re-rendered without running the trials again), with the resources table's
    network column from ``resources/network.json`` when the run did not measure it itself
    (``plansys experiment network --out DIR/resources``)."""
    from plansys.apps.socialnav.network import with_network

    out_dir = Path(out_dir)
    results = json.loads((out_dir / "summary.json").read_text())
    machine = json.loads((out_dir / "machine.json").read_text())
    machine["resources"] = with_network(machine["resources"], out_dir / "resources")
    table1 = json.loads(json.dumps(results["table1"]))
    per = {(m["mission"], m["controller"]): m for m in machine["table1"]["configurations"]}
    for entry in table1["configurations"]:
        entry["machine"] = per[(entry["mission"], entry["controller"])]
    path = out_dir / "report.md"
    path.write_text(report_md({**results, "table1": table1}, machine))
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


def mode_key(mode: str) -> str:
    """The folder / summary key of Table 1 in another deliberation mode: ``table1_zero_cost``."""
    return "table1_" + mode.replace("-", "_")


def _tau_modes(by_mode: dict[str, list[dict]]) -> list[dict]:
    """τ per pair of deliberation modes (modelled − measured, modelled − zero-cost, measured −
    zero-cost) per configuration, paired by trial index (same world)."""
    out = []
    present = [m for m in MODES if m in by_mode]
    for i, a in enumerate(present):
        for b in present[i + 1 :]:
            for m in ("pddl", "bt"):
                for c in ("dwb", "teb"):
                    rows = [
                        dict(r, mode=mode)
                        for mode in (a, b)
                        for r in by_mode[mode]
                        if r["mission"] == m and r["controller"] == c
                    ]
                    for d in paired_differences(rows, "mode", a, b, "mission", ["tau"]):
                        out.append(
                            {
                                "difference": f"{a} - {b}",
                                "mission": m,
                                "controller": c,
                                "pairs": d["pairs"],
                                "tau": d["tau"],
                            }
                        )
    return out


def _fmt_ci(s: dict | None) -> str:
    if not s or s.get("mean") is None:
        return "–"
    return f"{s['mean']:.2f} ({s['sd']:.2g}) [{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}]"


def _diff(d: dict) -> str:
    if d.get("mean") is None:
        return "–"
    return f"{d['mean']:+.2f} s [{d['ci95'][0]:+.2f}, {d['ci95'][1]:+.2f}]"


def _by(summary: dict) -> dict[tuple[str, str], dict]:
    return {(s["mission"], s["controller"]): s for s in summary["configurations"]}


def report_md(results: dict, machine: dict) -> str:
    """The whole report from a run's results (``summary.json``, Table 1 with its machine
    figures attached) and machine measurements (``machine.json``)."""
    from plansys.apps.socialnav.experiments import dialog_table_md
    from plansys.apps.socialnav.resources import resources_md

    settings = StudySettings(**results["settings"])
    table1 = results["table1"]
    other_modes = {m: results[mode_key(m)] for m in MODES if mode_key(m) in results}
    tables_by_mode = {settings.deliberation: table1, **other_modes}
    tables_by_mode = {m: tables_by_mode[m] for m in MODES if m in tables_by_mode}
    by = _by(table1)
    delib = machine["deliberation_check"]
    lines = [
        "# The study, reproduced: every table and figure",
        "",
        _header(results, machine),
        "",
        f"Settings (the study's unless stated): {describe(settings)}.",
        "",
        "Contents: differences to the study and what explains them · Table 1 · metrics as the study defines them · "
        "τ distributions · τ in every deliberation mode · the factorial (goal behaviour, recoveries) · "
        "dose-response of the stack model · Table 2 · Table 3 (start-up to moving) · robustness · fig. 14 · "
        "fig. 15/16 · Table 4 · threats to validity.",
        "",
    ]
    if "factorial" in results:
        from plansys.apps.socialnav.report_findings import differences_md

        lines += [
            "## Differences to the study, each with the experiment that isolates it",
            "",
            differences_md(results, machine),
        ]
    lines += [
        "## Table 1 (scenario 1: approach the person, return home)",
        "",
        approach_table_md(table1["configurations"], table1["paired"]),
        _breakdown_lines(by, results["tau_breakdown"]),
        "",
    ]
    if "psi_variants" in table1["configurations"][0]:
        from plansys.apps.socialnav.report_metrics import metrics_md

        lines += ["## Metrics as the study defines them, beside the variants", "", metrics_md(table1)]
    if "factorial" in results:
        lines += [
            "## τ distributions",
            "",
            "![τ per factorial cell](factorial/tau_per_cell.png)",
            "",
            "Violins with boxes of τ over the successful trials of each factorial cell (its top four rows per "
            "controller are Table 1); the study publishes mean and sd only.",
            "",
        ]
    lines += [
        "## τ in every deliberation mode (same worlds, paired)",
        "",
        f"Modes: modelled = the cost model (ms: {cost_text(settings.deliberation_costs)}; constants measured by "
        "`benchmarks/bench_deliberation.py`; deterministic, the default); measured = each "
        "callback's and planning call's wall time on this machine (not byte-reproducible); zero-cost = free.",
        "",
        "| configuration | " + " | ".join(f"τ {m} (s)" for m in tables_by_mode) + " |",
        "|---|" + "---|" * len(tables_by_mode),
    ]
    for m, c in by:
        cells = []
        for t in tables_by_mode.values():
            entry = _by(t).get((m, c))
            cells.append(_fmt_ci(entry["tau"]) if entry else "–")
        lines.append(f"| {m.upper()}+{c.upper()} | " + " | ".join(cells) + " |")
    family = [d["tau"].get("t_p") for d in results["tau_modes"]]
    adjusted = holm(family)
    lines += [
        "",
        f"| difference | configuration | pairs | τ difference (s) [95 % CI], p (Holm over {sum(p is not None for p in family)}) |",
        "|---|---|---|---|",
    ]
    for d, p_adj in zip(results["tau_modes"], adjusted):
        t = d["tau"]
        ci = "–" if t["mean"] is None else f"{t['mean']:+.4f} [{t['ci95'][0]:+.4f}, {t['ci95'][1]:+.4f}]"
        p = "" if p_adj is None else f", p {format_p(p_adj)}"
        lines.append(
            f"| {d['difference']} | {d['mission'].upper()}+{d['controller'].upper()} | {d['pairs']} | {ci}{p} |"
        )
    dm, dd = delib["measured_minus_zero_cost"], delib["modelled_minus_zero_cost"]
    lines += [
        "",
        "Mechanism: our planner answers in ~2 ms and a BT tick takes ~0.1 ms, against a 0.1 s control "
        "period, so charging deliberation rarely moves the world by even one step and τ hardly differs between "
        f"modes. Check with a planner that sleeps {delib['delay_s']} s per call (PDDL+TEB, {delib['trials']} "
        f"paired trials): τ measured {mean_sd(delib['measured'])} s, zero-cost {mean_sd(delib['zero-cost'])} s, "
        f"difference {_diff(dm)}; the cost model with a {delib['delay_s']} s planning call: τ "
        f"{mean_sd(delib['modelled'])} s, difference to zero-cost {_diff(dd)}.",
        "",
    ]
    if "factorial" in results:
        from plansys.apps.socialnav.factorial import factorial_md

        lines += [
            "## The factorial: decision layer × controller × DWB goal behaviour × recoveries",
            "",
            f"{results['factorial']['trials_per_cell']} paired trials per cell (world *i* in trial *i* of every "
            "cell). Goal behaviour 'ours' scores DWB's final rotation with RotateToGoal alone; 'nav2' keeps every "
            "critic in the sum, as Nav2 does. Recoveries 'on' are Nav2's: retry, spin 1.57 rad, wait 5 s, back up "
            "0.15 m, 6 rounds. TEB has no DWB critics, so its two goal-behaviour cells are the same trials.",
            "",
            factorial_md(results["factorial"]),
        ]
    if "dose" in results:
        lines += ["## Dose-response of the stack model", "", _dose_overview(results["dose"])]
    lines += [
        "## Table 2 (the approach mission in a smaller room; SIMULATED, PDDL+TEB)",
        "",
        "Room 6.0 m × 4.0 m, person 3.0 m from home (chosen so the round trip scales d_t by the real robot's "
        "6.89/7.9; map generated by `apps/socialnav/maps/make_small_room_map.py`).",
        "",
        table2_md(results["table2"]),
        _table2_mechanism(results),
        "",
    ]
    if "table3" in machine:
        from plansys.apps.socialnav.startup import table3_md

        lines += [
            "## Table 3 (mission controller start-up until the robot starts moving)",
            "",
            "The study's definition, measured two ways. Cold: a fresh process, from its spawn to the first velocity "
            "command at the base. Warm: the mission started again in a running process. Both are wall clock on this "
            "machine (machine.json), with the components.",
            "",
            table3_md(machine["table3"]),
        ]
    if "robustness" in results:
        from plansys.apps.socialnav.robustness import robustness_md

        lines += [
            "## Robustness: master seeds, a walking person, goal tolerances",
            "",
            "![τ per master seed](robustness/tau_per_seed.png)",
            "",
            robustness_md(results["robustness"]),
        ]
    dialog, dialog_fine = results["dialog"], results["dialog_tolerance_0.1"]
    resources = machine["resources"]
    lines += [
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
        _reversing_note(settings),
        "",
        "## Fig. 15/16 (CPU and memory per configuration, idle baseline)",
        "",
        "![fig 15](resources/fig15_cpu.png) ![fig 16](resources/fig16_memory.png)",
        "",
        resources_md(resources),
        _resources_mechanism(resources),
        "",
    ]
    if "factorial" in results:
        from plansys.apps.socialnav.report_findings import table4_md, threats_md

        lines += [
            "## Table 4 (ratings 1–5 by a stated rule)",
            "",
            table4_md(results, machine),
            "## Threats to validity",
            "",
            threats_md(results),
        ]
    return "\n".join(lines)


def _header(results: dict, machine: dict) -> str:
    """How the run was made: command, wall and CPU time, the load, the timing targets."""
    trials = results["table1"]["trials_per_configuration"]
    parts = machine.get("cpu_per_part", {})
    run = sum((p.get("trials_run") or 0) for p in parts.values())
    cpu = sum((p.get("cpu_s_run") or 0.0) for p in parts.values())
    la0 = machine.get("load_average_start", [float("nan")])[0]
    la1 = machine["load_average"][0]
    text = (
        f"Generated by `{_command(results, machine)}` in {machine['wall_s']:.0f} s "
        f"({machine['trials']} trials asked for, {machine['jobs']} worker(s), load average {la0:.1f} at the start and "
        f"{la1:.1f} at the end; Table 1, {4 * trials} trials: "
        f"{machine.get('wall_s_per_part', {}).get('table1', float('nan')):.0f} s). All numbers are simulated "
        "(the embedded 2-D world), mean (sd) [95 % CI] over successful trials; p-values are adjusted for multiple "
        "comparisons (Holm) within each table and printed as '< 1e-16' below double precision, never as 0."
    )
    if run:
        walls = machine.get("wall_s_per_part", {})
        dose_parts = [k for k in parts if k.startswith("dose/")]
        dose_cpu = [parts[k]["cpu_s_run"] or 0.0 for k in dose_parts]
        fac = parts.get("factorial", {})
        text += (
            f"\n\nMachine time: {run} trials were run ({machine['trials'] - run} asked for twice and run once), "
            f"{cpu:.0f} CPU s in all, {cpu / run:.2f} CPU s per trial. At that CPU time a quiet 2-core machine "
            f"needs about {cpu / 2 / 60:.0f} min of trials. Targets: the factorial took {walls.get('factorial', float('nan')):.0f} s wall "
            f"and {fac.get('cpu_s_run') or 0:.0f} CPU s for {fac.get('trials_run') or 0} new trials "
            f"(≈{(fac.get('cpu_s_run') or 0) / 2 / 60:.1f} min on 2 quiet cores; target 20 min for 16 × 100); one dose "
            f"sweep took {max((walls.get(k, 0.0) for k in dose_parts), default=0):.0f} s wall at most and "
            f"{max(dose_cpu, default=0):.0f} CPU s at most (≈{max(dose_cpu, default=0) / 2 / 60:.1f} min on 2 quiet cores; "
            "target 3 min); the whole run, target 30 min. Wall times depend on the machine's load, given above."
        )
    return text


def _command(results: dict, machine: dict) -> str:
    """The ``plansys experiment all`` command line of a run (its sizes, seed and workers)."""
    from plansys.apps.socialnav.dose import KNOBS

    words = ["plansys experiment all", f"--trials {results['table1']['trials_per_configuration']}"]
    if "robustness" in results:
        words.append(f"--seeds {len(results['robustness']['seeds'])}")
    if "dose" in results and list(results["dose"]) != list(KNOBS):
        words.append(f"--knobs {','.join(results['dose'])}")
    words += [f"--seed {results['seed']}", f"--jobs {machine['jobs']}"]
    return " ".join(words)


def _breakdown_lines(by: dict, breakdown: dict) -> str:
    """Where each configuration's τ goes (the kinematic floor and the time lost per phase)."""
    lines = ["Where τ goes (kinematic floor d_t/v_max and the time lost above it per phase, mean):", ""]
    for (m, c), s in by.items():
        b = breakdown.get(f"{m}_{c}")
        if s["tau"]["mean"] is None or b is None:
            continue
        parts = ", ".join(f"{p} {b[p]:.1f} s" for p in PHASES if abs(b[p]) >= 0.05)
        lines.append(
            f"- {m.upper()}+{c.upper()} τ {s['tau']['mean']:.1f} s = floor {b['floor']:.1f} s + {parts}."
        )
    return "\n".join(lines)


def _dose_overview(doses: dict) -> str:
    """One table over every knob (slopes, interaction, the dose the study's gaps need), the plots."""
    lines = [
        "Each knob of the stack model swept alone (the others ideal), PDDL/BT × DWB/TEB, "
        f"{next(iter(doses.values()))['trials_per_dose']} paired trials per dose. Slopes are of τ over the successful "
        "trials (s per unit of the knob, 95 % CI), paired: each trial against the same world at the study's setting of "
        "the knob. The interaction is the slope of (PDDL − BT on DWB) − (PDDL − BT "
        "on TEB). 'Dose for the study's gap' is the dose that only PDDL's stack would need for +16.8 s on DWB and "
        "−6.5 s on TEB. Per-dose tables: `dose/<knob>/summary.md`.",
        "",
        "| knob (unit) | doses | DWB slope | TEB slope | PDDL slope | BT slope | interaction slope | dose for +16.8 s on DWB | dose for −6.5 s on TEB |",
        "|---|---|---|---|---|---|---|---|---|",
    ]

    def sl(fit: dict) -> str:
        if fit.get("slope") is None:
            return "–"
        return f"{fit['slope']:+.3g} [{fit['ci95'][0]:+.3g}, {fit['ci95'][1]:+.3g}]"

    def need(n: dict) -> str:
        where = (
            "" if n.get("reached_at") is None else f"; the measured curve reaches it at {n['reached_at']:.3g}"
        )
        if n.get("from_slope") is None or n["why"].startswith("impossible"):
            return n.get("why", "–") + where
        return f"{n['from_slope']:.3g} ({n['why']}{where})"

    for name, s in doses.items():
        lines.append(
            f"| {name} ({s['unit']}) | {', '.join(s['dose_texts'])} | {sl(s['by_controller']['dwb'])} | "
            f"{sl(s['by_controller']['teb'])} | {sl(s['by_mission']['pddl'])} | {sl(s['by_mission']['bt'])} | "
            f"{sl(s['interaction_fit'])} | {need(s['needed']['dwb'])} | {need(s['needed']['teb'])} |"
        )
    lines += ["", "Success rate per dose (all four configurations):", ""]
    lines += ["| knob | " + " | ".join(f"dose {i + 1}" for i in range(6)) + " |", "|---|" + "---|" * 6]
    for name, s in doses.items():
        rates = []
        for i, text in enumerate(s["dose_texts"]):
            rs = [c["doses"][i]["success_rate"] for c in s["configurations"]]
            rates.append(f"{text}: " + "/".join(f"{r:.2f}" for r in rs))
        lines.append(f"| {name} | " + " | ".join(rates + ["–"] * (6 - len(rates))) + " |")
    lines += [
        "",
        "(success rates in the order PDDL+DWB / PDDL+TEB / BT+DWB / BT+TEB)",
        "",
        " ".join(f"![{n}](dose/{n}/dose_{n}.png)" for n in doses),
        "",
    ]
    return "\n".join(lines)


def _table2_mechanism(results: dict) -> str:
    rob = results.get("robustness")
    text = (
        "The study's real-robot τ (65.6 s) includes the TIAGo's real dynamics and localisation; ours is the same "
        "controller on an ideal unicycle (not explained; see the dose sweeps for what latency and noise add)."
    )
    if rob:
        claim = rob["claims"]["psi_higher_in_small_room"]
        parts = [f"{v['seeds_holding']} of {v['seeds']} master seeds ({k})" for k, v in claim.items()]
        text += (
            " 'Ψ personal higher in the small room' (paired by trial index against the house, PDDL+TEB) holds in "
            + "; ".join(parts)
            + " (robustness section)."
        )
    return text


def _reversing_note(settings: StudySettings) -> str:
    """Why a 'move away' re-positioning can fail (the BT dialog failures of earlier runs)."""
    if settings.teb_backwards > 0:
        return (
            f"TEB reverses at up to {settings.teb_backwards:g} m/s here (teb_local_planner's `max_vel_x_backwards` "
            "default, which the study's parameter file keeps). A second 'move away' asks for a pose ~0.23 m "
            "behind a robot that faces the person; backing up reaches it. Forward-only (`--teb-backwards 0`, our "
            "earlier TEB), the band converges to that reverse, which may not be driven, the command is (0, 0), and "
            "the navigation fails after the progress checker's 10 s: the PDDL executor replans and the next "
            "attempt (now facing away) succeeds, the behaviour tree's ServeRequests fails the mission (BT adaptive "
            "23/25 in the run before this change, 25/25 with reversing)."
        )
    return (
        "TEB is forward-only in this run (`--teb-backwards 0`): a 'move away' goal ~0.23 m behind a robot that faces "
        "the person can leave it standing still (the band converges to a reverse it may not drive) until the "
        "progress checker fails the navigation; PDDL replans, the behaviour tree fails the mission."
    )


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
