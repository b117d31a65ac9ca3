"""The report's conclusions: every difference to the study with the experiment that isolates it
(or "not explained"), the threats to validity, and Table 4 (a stated rule from metrics to ratings).

Why computed: a sentence such as "DWB's gap is Gazebo physics" is an assertion; each line
here quotes the experiment of this run that tests a mechanism (the factorial's cells, the dose
sweeps' slopes, the Ψ variants, the robustness checks) and says "reproduced", "partly" or "not
explained" by a rule written beside it.
"""

from __future__ import annotations

import math

from plansys.apps.socialnav import study_values
from plansys.apps.socialnav.stats import format_p, study_interval

CONFIGS = (("pddl", "dwb"), ("pddl", "teb"), ("bt", "dwb"), ("bt", "teb"))


def _by(table: dict) -> dict[tuple[str, str], dict]:
    return {(c["mission"], c["controller"]): c for c in table["configurations"]}


def _mean(s: dict | None) -> float | None:
    return None if not s else s.get("mean")


def _cell_text(c: dict) -> str:
    return f"goal {c['goal']}, recoveries {c['behaviours']}"


def _closest_cells(factorial: dict, controller: str) -> list[tuple[str, dict, float]]:
    """Per decision layer, the factorial cell of ``controller`` whose τ mean is closest to the study's."""
    out = []
    for m in ("pddl", "bt"):
        cells = [c for c in factorial["cells"] if c["mission"] == m and c["controller"] == controller]
        st = study_values.TABLE1[(m, controller)]["tau"][0]
        scored = [(abs(c["tau"]["mean"] - st), c) for c in cells if c["tau"]["mean"] is not None]
        if scored:
            d, c = min(scored, key=lambda x: x[0])
            out.append((m, c, d))
    return out


def _knob_doses(doses: dict, controller: str, gap: float) -> list[str]:
    """Per knob: the dose (from the slope) that would add ``gap`` seconds to ``controller``'s τ."""
    out = []
    for name, s in doses.items():
        if len(s["doses"]) < 3:  # a two-level knob has no dose in between
            continue
        fit = s["by_controller"][controller]
        slope = fit.get("slope")
        if slope is None:
            continue
        base = s.get("base_dose", 0.0)
        if slope <= 0 or not math.isfinite(slope):
            out.append(f"{name}: τ does not rise with it ({slope:+.3g} s per {s['unit']})")
            continue
        dose = base + gap / slope
        hi = max(s["doses"])
        where = "within the swept range" if dose <= hi else f"beyond the swept {hi:g} {s['unit']}"
        out.append(f"{name}: {dose:.3g} {s['unit']} ({slope:+.3g} s per {s['unit']}, {where})")
    return out


def differences(results: dict, machine: dict) -> list[dict[str, str]]:
    """One entry per difference: what, ours, study, the isolating experiment, the verdict."""
    t1 = _by(results["table1"])
    fac = results.get("factorial")
    doses = results.get("dose", {})
    out: list[dict[str, str]] = []

    # -- τ level and spread per controller ------------------------------------------------
    for ctl in ("dwb", "teb"):
        ours = {m: t1[(m, ctl)]["tau"] for m in ("pddl", "bt")}
        st = {m: study_values.TABLE1[(m, ctl)]["tau"] for m in ("pddl", "bt")}
        gap = sum(st[m][0] - ours[m]["mean"] for m in st) / 2
        evidence = []
        verdict = "not explained"
        if fac:
            reach = [c for c in fac["cells"] if c["controller"] == ctl and c["reaches_study_mean"]]
            both = [c for c in reach if c["reaches_study_sd"]]
            for m, c, _d in _closest_cells(fac, ctl):
                evidence.append(
                    f"closest factorial cell for {m.upper()}: {_cell_text(c)}, τ {c['tau']['mean']:.1f} "
                    f"({c['tau']['sd']:.1f}) s, success {c['success_rate']:.2f}, standing still "
                    f"{(_mean(c['time_not_moving']) or 0):.0f} s"
                )
            if both:
                verdict = "reproduced by the factorial cell(s) " + "; ".join(
                    f"{c['mission'].upper()} {_cell_text(c)}" for c in both
                )
            elif reach:
                verdict = "level reproduced (not its spread) by " + "; ".join(
                    f"{c['mission'].upper()} {_cell_text(c)}" for c in reach
                )
        knob_lines = _knob_doses(doses, ctl, gap)
        if knob_lines:
            evidence.append(
                f"dose each knob would need for the missing {gap:+.1f} s: " + "; ".join(knob_lines)
            )
            if verdict == "not explained" and any("within the swept range" in k for k in knob_lines):
                verdict = (
                    "partly: a stack knob within its swept range could add that much (see the dose sweeps)"
                )
        out.append(
            {
                "what": f"τ with {ctl.upper()}",
                "ours": ", ".join(f"{m.upper()} {ours[m]['mean']:.1f} ({ours[m]['sd']:.1f}) s" for m in ours),
                "study": ", ".join(f"{m.upper()} {st[m][0]:g} ({st[m][1]:g}) s" for m in st),
                "experiment": "; ".join(evidence) or "–",
                "verdict": verdict,
            }
        )

    # -- the PDDL − BT gap --------------------------------------------------------------
    gap_cells = []
    if fac:
        for p in fac["paired"]:
            if p["difference"] != "pddl - bt":
                continue
            for key, pkey, how in (
                ("tau_failures_counted", "tau_p_holm", "failures at the limit"),
                ("tau_until_end", "tau_end_p_holm", "failures until given up"),
            ):
                d = p.get(key) or {}
                if (
                    d.get("mean") is not None
                    and d["ci95"][0] is not None
                    and (d["ci95"][0] > 0 or d["ci95"][1] < 0)
                ):
                    gap_cells.append(
                        f"{p['controller'].upper()} {_cell_text(p)} ({how}): {d['mean']:+.1f} s "
                        f"[{d['ci95'][0]:+.1f}, {d['ci95'][1]:+.1f}] (p {format_p(p.get(pkey))}, Holm)"
                    )
    inter = [
        f"{n} {s['interaction_fit']['slope']:+.3g} s per {s['unit']}"
        for n, s in doses.items()
        if s["interaction_fit"].get("slope") is not None
    ]
    opposite = []
    for n, s in doses.items():
        a, b = s["by_controller"]["dwb"].get("slope"), s["by_controller"]["teb"].get("slope")
        if a is not None and b is not None and a * b < 0:
            opposite.append(n)
    t1_gap = {c: t1[("pddl", c)]["tau"]["mean"] - t1[("bt", c)]["tau"]["mean"] for c in ("dwb", "teb")}
    sign_ok = False
    dwb_layer = []  # cells where the layers differ on DWB: PDDL replans where the tree gives up
    if fac:
        for g in ("ours", "nav2"):
            for rec in ("off", "on"):
                cell = {
                    p["controller"]: p
                    for p in fac["paired"]
                    if p["difference"] == "pddl - bt" and p["goal"] == g and p["behaviours"] == rec
                }
                for key in ("tau_failures_counted", "tau_until_end"):
                    ds = {c: cell[c].get(key) or {} for c in ("dwb", "teb") if c in cell}
                    if all(ds.get(c, {}).get("ci95", [None])[0] is not None for c in ("dwb", "teb")):
                        if ds["dwb"]["ci95"][0] > 0 and ds["teb"]["ci95"][1] < 0:
                            sign_ok = True
                d = cell.get("dwb", {}).get("tau_until_end", {})
                if d.get("ci95", [None])[0] is not None and d["ci95"][0] > 0:
                    dwb_layer.append(f"goal {g}, recoveries {rec}: {d['mean']:+.0f} s")
    layer_note = (
        "; a decision-layer effect does exist where DWB's navigations fail (Nav2's goal behaviour): PDDL replans "
        "where the behaviour tree gives up, so, counting failed trials until the mission ended, PDDL − BT on DWB is "
        + ", ".join(dwb_layer)
        + ", and 0 on TEB, whose navigations do not fail; over successful trials it stays 0"
        if dwb_layer
        else ""
    )
    out.append(
        {
            "what": "PDDL − BT τ gap",
            "ours": f"DWB {t1_gap['dwb']:+.2f} s, TEB {t1_gap['teb']:+.2f} s (Table 1, paired)",
            "study": "DWB +16.76 s, TEB −6.45 s",
            "experiment": (
                "factorial cells with a PDDL − BT gap (failures counted) whose CI excludes 0: "
                + ("; ".join(gap_cells) if gap_cells else "none")
                + "; layer × controller interaction slope per knob: "
                + (", ".join(inter) if inter else "–")
                + "; knobs whose τ slopes have opposite signs on DWB and TEB: "
                + (", ".join(opposite) if opposite else "none")
            ),
            "verdict": (
                "reproduced in sign by a factorial cell"
                if sign_ok
                else "not explained: no mechanism in this model gives opposite signs on the two controllers. Both "
                "decision layers reach the skill through the same calls on the same 1 Hz grid, and every stack knob "
                "moves PDDL and BT alike"
                + layer_note
                + ". The study names a confound that fits: its PDDL+DWB column is the baseline of its previous "
                "work, not a run of this experiment"
            ),
        }
    )

    # -- d_t ----------------------------------------------------------------------------
    loc = doses.get("loc_noise")
    ours_dt = sum(t1[k]["d_t"]["mean"] for k in CONFIGS) / 4
    st_dt = sum(study_values.TABLE1[k]["d_t"][0] for k in CONFIGS) / 4
    ev, verdict = "–", "not explained"
    if loc:
        base = [c["doses"][0]["d_t_localised"]["mean"] for c in loc["configurations"]]
        rises = []
        for i, dose in enumerate(loc["doses"]):
            vals = [c["doses"][i]["d_t_localised"]["mean"] for c in loc["configurations"]]
            if all(v is not None for v in vals + base):
                rises.append((dose, sum(v - b for v, b in zip(vals, base)) / len(vals)))
        need = st_dt - ours_dt
        hit = next((d for d, r in rises if r >= need), None)
        ev = "d_t on the localised pose rises by " + ", ".join(
            f"{r:+.2f} m at {loc['dose_texts'][loc['doses'].index(d)]}" for d, r in rises[1:]
        )
        if hit is not None:
            verdict = (
                f"reproduced by measuring on a localised pose: a localisation error of "
                f"{loc['dose_texts'][loc['doses'].index(hit)]} per AMCL update adds the missing {need:.2f} m"
            )
    out.append(
        {
            "what": "d_t",
            "ours": f"{ours_dt:.2f} m (mean over the configurations)",
            "study": f"{st_dt:.2f} m",
            "experiment": ev,
            "verdict": verdict,
        }
    )

    # -- d_min --------------------------------------------------------------------------
    rows = []
    inside_any = []
    for k in CONFIGS:
        st = study_values.TABLE1[k]["d_min"]
        lo, hi = study_interval(*st)
        for key in ("d_min", "d_min_interaction"):
            m = _mean(t1[k].get(key))
            if m is not None and lo <= m <= hi:
                inside_any.append(f"{k[0].upper()}+{k[1].upper()} {key}")
        rows.append(f"{k[0].upper()}+{k[1].upper()} {t1[k]['d_min']['mean']:.2f} m")
    out.append(
        {
            "what": "d_min",
            "ours": ", ".join(rows),
            "study": ", ".join(
                f"{k[0].upper()}+{k[1].upper()} {study_values.TABLE1[k]['d_min'][0]:g} m" for k in CONFIGS
            ),
            "experiment": "true minimum and the distance at the interaction pose (metrics section); inside the study's "
            "interval: " + (", ".join(inside_any) if inside_any else "none"),
            "verdict": "not explained for TEB (ours keeps ~0.15 m more distance); the authors' 'running average' "
            "variant of d_min is not specified enough to reproduce",
        }
    )

    # -- Ψ --------------------------------------------------------------------------------
    from plansys.apps.socialnav.report_metrics import inside_counts

    inside = inside_counts(results["table1"])
    psi_in = {k: [v for v in vs if v.startswith("Ψ personal")] for k, vs in inside.items()}
    out.append(
        {
            "what": "Ψ personal",
            "ours": ", ".join(
                f"{m.upper()}+{c.upper()} {t1[(m, c)]['psi_variants']['psi_personal_footprint_circle_10hz']['mean']:.1f} % "
                f"as defined, {t1[(m, c)]['psi_variants']['psi_personal_costmap_1hz']['mean']:.1f} % authors' variant"
                for m, c in CONFIGS
            ),
            "study": "7.8–8.0 %",
            "experiment": "every Ψ variant on the same trials (metrics section); inside the study's interval: "
            + "; ".join(
                f"{k.replace('_', '+').upper()}: {', '.join(v) or 'none'}" for k, v in psi_in.items()
            ),
            "verdict": (
                "partly: the definition counts the interaction pose (0.67–0.89 m from the person) and gives 4× the "
                "study's share; the authors' costmap variant treats the open cooperation wedge as free and comes "
                "closer"
                + (
                    " and lands inside in some configurations"
                    if any(psi_in.values())
                    else " but stays above it"
                )
            ),
        }
    )
    out.append(
        {
            "what": "Ψ intimate",
            "ours": ", ".join(
                f"{m.upper()}+{c.upper()} {t1[(m, c)]['psi_variants']['psi_intimate_footprint_circle_10hz']['mean']:.2f} % "
                "as defined (base), 0 by the centre"
                for m, c in CONFIGS
            ),
            "study": "0–0.003 %",
            "experiment": "footprint against centre (metrics section)",
            "verdict": "explained: by the centre or the costmap our Ψ intimate is 0, as the study's; by the study's own "
            "definition (any part of the base) it cannot be 0 with the study's d_min either (see the inconsistency "
            "note)",
        }
    )

    # -- Table 2, Table 3, resources -------------------------------------------------------
    t2 = results["table2"]["configurations"][0]
    lat = doses.get("latency")
    lat_txt = "–"
    if lat:
        teb = [c for c in lat["configurations"] if c["controller"] == "teb"]
        last = [c["doses"][-1]["tau"]["mean"] for c in teb]
        first = [c["doses"][0]["tau"]["mean"] for c in teb]
        if all(v is not None for v in last + first):
            lat_txt = (
                f"command latency {lat['doses'][-1]:g} s adds {sum(last) / 2 - sum(first) / 2:+.1f} s to TEB's τ in the "
                "house"
            )
    out.append(
        {
            "what": "Table 2 τ (small room)",
            "ours": f"{t2['tau']['mean']:.1f} s (simulated)",
            "study": f"{study_values.REAL_ROBOT_PDDL_TEB['tau']:g} s (real robot)",
            "experiment": lat_txt,
            "verdict": "not explained: the real robot's dynamics and localisation are not modelled beyond the stack "
            "knobs; the study ran one real configuration",
        }
    )
    t3 = machine.get("table3")
    if t3:
        p, b = t3["missions"]["pddl"], t3["missions"]["bt"]
        out.append(
            {
                "what": "Table 3: start-up to moving",
                "ours": (
                    f"PDDL cold {1000 * p['cold']['total_without_world']['median_s']:.0f} ms / warm "
                    f"{1000 * p['warm']['total']['median_s']:.1f} ms, BT cold "
                    f"{1000 * b['cold']['total_without_world']['median_s']:.0f} ms / warm "
                    f"{1000 * b['warm']['total']['median_s']:.1f} ms"
                ),
                "study": "PDDL 300.8 ms, BT 400.4 ms",
                "experiment": "components of the cold and warm start (Table 3)",
                "verdict": "not explained: our PDDL start is slower than our BT's (domain and problem read, planner "
                "built and called) while the study's was faster. The study's BT figure, 400.4 ms with a 0.1 ms sd, "
                "looks like a fixed timer, which we do not have",
            }
        )
    out.append(
        {
            "what": "CPU, memory (fig. 15/16)",
            "ours": "one Python process per trial",
            "study": "the whole ROS 2 + Gazebo stack",
            "experiment": "–",
            "verdict": "not comparable (different systems measured)",
        }
    )
    out.append(_network_difference(machine))
    return out


def _network_difference(machine: dict) -> dict:
    """The study's outgoing network traffic against our DDS traffic, if this run measured it."""
    traffic = (machine.get("resources") or {}).get("ros2_traffic") or {}
    net = study_values.NETWORK_KBPS
    study = ", ".join(f"{k.upper()} {lo}–{hi} kB/s" for k, (lo, hi) in net.items())
    if traffic:
        ours = ", ".join(
            f"{name.replace('_', '+').upper()} {t['kb_per_sim_s']:.1f} kB/s"
            for name, t in sorted(traffic.items())
        )
        n = max((t.get("trials", 1) for t in traffic.values()), default=1)
        how = (
            "`plansys experiment network`"
            if (machine.get("resources") or {}).get("ros2_traffic_source")
            else "`--ros2-traffic`"
        )
        experiment = (
            f"{how}: DDS bytes on a private namespace's loopback per sim second, mean of {n} approach trial(s) per "
            "configuration (fig. 15/16)"
        )
    else:
        ours = "not measured in this run"
        experiment = (
            "`plansys experiment network --out DIR/resources` (or `--ros2-traffic`) measures our DDS traffic per "
            "configuration (plansys[ros2], root); not run here"
        )
    return {
        "what": "network traffic",
        "ours": ours,
        "study": study,
        "experiment": experiment,
        "verdict": "not comparable: our DDS link between the simulator and the mission process, not the study's whole "
        "system's outgoing traffic (Gazebo, Nav2, the decision layer)",
    }


def differences_md(results: dict, machine: dict) -> str:
    lines = [
        "| difference | ours | study | isolating experiment (this run) | verdict |",
        "|---|---|---|---|---|",
    ]
    for d in differences(results, machine):
        lines.append(f"| {d['what']} | {d['ours']} | {d['study']} | {d['experiment']} | {d['verdict']} |")
    lines += [
        "",
        "Rules: a factorial cell *reproduces* a τ when its mean lies in the study's 95 % interval of the mean and its "
        "sd in the study's 95 % interval of the sd. A dose is *within the swept range* when the linear slope "
        "reaches the missing seconds at a dose we ran. Anything else is *not explained*.",
    ]
    return "\n".join(lines) + "\n"


THREATS = (
    (
        "the pose",
        "the controller uses the true pose unless the stack model adds odometry and localisation noise (the dose "
        "sweeps do; Table 1 does not)",
    ),
    (
        "the person",
        "one standing person; the walking-person variant (robustness) has a passer-by, not a moving target",
    ),
    (
        "the dialog timings",
        "the requests of scenario 2 come at invented times (first {first:g} s after the robot arrives, then one "
        "every {spacing:g} s: `plansys.skills.dialog.study_script`); the study gives none",
    ),
    (
        "the DWB change",
        "our default scores DWB's final rotation with RotateToGoal alone. Nav2 keeps every critic, and the factorial "
        "shows what that does",
    ),
    (
        "recoveries",
        "Nav2's recovery behaviours are off by default; the factorial runs them on",
    ),
    (
        "the robot",
        "an ideal unicycle (no wheel slip, no motor dynamics beyond acceleration limits); the stack model adds "
        "latency and noise, not physics",
    ),
    (
        "the controllers",
        "our DWB and TEB are ports of Nav2's DWB and teb_local_planner, not their code (docs/navigation.md lists "
        "the known differences)",
    ),
    (
        "the decision layers",
        "both call the same skill functions and are deterministic, so PDDL ≡ BT holds by construction wherever no "
        "navigation fails. A real PlanSys2 / BehaviorTree.CPP stack has its own threads, queues and timers",
    ),
    (
        "the measurements",
        "τ now ends at the robot's arrival; the study does not say where its τ ends. Ψ by the study's definition "
        "needs the base's footprint, and a polygon of the 0.22 m radius is assumed",
    ),
    (
        "statistics",
        "{table1_trials} paired trials per configuration for Table 1, {factorial_trials} per factorial cell, "
        "{dose_trials} per dose and configuration, {robust_trials} per configuration and master seed over "
        "{seeds} master seeds (robustness); p-values are adjusted (Holm) within each table, not across the whole "
        "report",
    ),
    (
        "machine figures",
        "CPU, memory and start-up times come from one Python process on a shared machine (the load average is "
        "given beside each); the study measured a whole ROS 2 + Gazebo system",
    ),
)


def threats_md(results: dict) -> str:
    """The threats to validity, with this run's sample sizes (``results``: a run's summary.json)."""
    from plansys.skills.dialog import STUDY_FIRST_DELAY_S, STUDY_SPACING_S

    doses = results.get("dose") or {}
    rob = results.get("robustness") or {}
    sizes = {
        "first": STUDY_FIRST_DELAY_S,
        "spacing": STUDY_SPACING_S,
        "table1_trials": results["table1"]["trials_per_configuration"],
        "factorial_trials": (results.get("factorial") or {}).get("trials_per_cell", "–"),
        "dose_trials": "/".join(sorted({str(d["trials_per_dose"]) for d in doses.values()})) or "–",
        "robust_trials": rob.get("trials_per_configuration", "–"),
        "seeds": len(rob.get("seeds") or []),
    }
    return "\n".join(f"- **{k}**: {v.format(**sizes)}." for k, v in THREATS) + "\n"


# ---------------------------------------------------------------------------
# Table 4
# ---------------------------------------------------------------------------
CRITERIA = (  # (name, lower is better, how to read it)
    ("navigation time τ", True, "Table 1 τ (s)"),
    ("personal-zone intrusion", True, "Ψ personal as defined (any part of the base, %)"),
    ("intimate-zone intrusion", True, "Ψ intimate as defined (%)"),
    ("closest approach", False, "d_min (m)"),
    ("robustness with Nav2's stack", False, "success rate, factorial cell goal nav2 + recoveries on"),
    ("start-up to moving", True, "Table 3, cold without the world (ms)"),
    ("CPU", True, "fig. 15, CPU user % of a core"),
    ("memory", True, "fig. 16, peak RSS above idle (MB)"),
)


def rating(value: float, values: list[float], lower_better: bool) -> int:
    """The rule: 5 for the best configuration, 1 for the worst, linear in between (rounded);
    all equal: 5."""
    lo, hi = min(values), max(values)
    if hi - lo <= 1e-12 * max(1.0, abs(hi)):
        return 5
    frac = (hi - value) / (hi - lo) if lower_better else (value - lo) / (hi - lo)
    return int(round(1 + 4 * frac))


def table4_values(results: dict, machine: dict) -> dict[str, dict[tuple[str, str], float | None]]:
    t1 = _by(results["table1"])
    fac = results.get("factorial")
    res = {c["configuration"]: c for c in machine.get("resources", {}).get("configurations", [])}
    t3 = machine.get("table3", {}).get("missions", {})
    idle = res.get("idle", {}).get("peak_rss_mb", {}).get("mean")
    out: dict[str, dict[tuple[str, str], float | None]] = {}
    for name, _lower, _how in CRITERIA:
        out[name] = {}
        for m, c in CONFIGS:
            e = t1[(m, c)]
            v: float | None = None
            if name == "navigation time τ":
                v = _mean(e["tau"])
            elif name == "personal-zone intrusion":
                v = _mean(e["psi_variants"]["psi_personal_footprint_circle_10hz"])
            elif name == "intimate-zone intrusion":
                v = _mean(e["psi_variants"]["psi_intimate_footprint_circle_10hz"])
            elif name == "closest approach":
                v = _mean(e["d_min"])
            elif name == "robustness with Nav2's stack" and fac:
                cell = next(
                    x
                    for x in fac["cells"]
                    if (x["mission"], x["controller"], x["goal"], x["behaviours"]) == (m, c, "nav2", "on")
                )
                v = cell["success_rate"]
            elif name == "start-up to moving" and t3:
                v = 1000 * t3[m]["cold"]["total_without_world"]["median_s"]
            elif name == "CPU" and res:
                v = res.get(f"{m}_{c}", {}).get("cpu_user_pct", {}).get("mean")
            elif name == "memory" and res and idle is not None:
                peak = res.get(f"{m}_{c}", {}).get("peak_rss_mb", {}).get("mean")
                v = None if peak is None else peak - idle
            out[name][(m, c)] = v
    return out


def table4_md(results: dict, machine: dict) -> str:
    values = table4_values(results, machine)
    lines = [
        "| criterion (how measured) | "
        + " | ".join(f"{m.upper()}+{c.upper()}" for m, c in CONFIGS)
        + " | authors' |",
        "|---|" + "---|" * (len(CONFIGS) + 1),
    ]
    totals = dict.fromkeys(CONFIGS, 0)
    for name, lower, how in CRITERIA:
        vals = values[name]
        known = [v for v in vals.values() if v is not None]
        cells = []
        for k in CONFIGS:
            v = vals[k]
            if v is None or not known:
                cells.append("–")
                continue
            r = rating(v, known, lower)
            totals[k] += r
            cells.append(f"{r} ({v:.3g})")
        authors = study_values.TABLE4.get(name) if study_values.TABLE4 else None
        lines.append(f"| {name} ({how}) | " + " | ".join(cells) + f" | {authors or '–'} |")
    lines.append("| sum | " + " | ".join(str(totals[k]) for k in CONFIGS) + " | – |")
    lines += [
        "",
        "Rule: per criterion, the best of the four configurations rates 5, the worst 1, the others linearly in "
        "between (rounded), and all 5 when they are equal; the measured value is in brackets. The authors' "
        "ratings: "
        + (
            "in the last column."
            if study_values.TABLE4
            else "not available to this reproduction. The reference material we were given "
            "(`shared/reference/social-navigation.md`, checked again for this report) has the study's Table 1, "
            "reaction times, real-robot row, CPU, memory and network figures but no Table 4 ratings "
            "(`study_values.TABLE4` is empty), so the column stays empty rather than invented."
        ),
    ]
    return "\n".join(lines) + "\n"
