"""``plansys experiment dose``: τ against each knob of the stack model, per decision layer and controller.

Why: the study's PDDL − BT gap changes sign between controllers (+16.8 s with DWB, −6.5 s
with TEB). A stack property that slows one decision layer's robot (a dispatch delay, a
slower tick, command latency ...) moves τ by its dose-response slope; a gap of opposite signs
needs slopes of opposite signs, or an interaction of decision layer and controller. Each
sweep runs ``trials`` paired trials (world *i* for trial *i* at every dose) for PDDL/BT ×
DWB/TEB at every dose of one knob and reports:

* τ per dose and configuration, with the linear slope (s per unit of dose) per configuration,
  per controller (both decision layers pooled) and per decision layer (both controllers);
* the layer × controller interaction: per trial index, (PDDL − BT on DWB) − (PDDL − BT on
  TEB) at each dose, and its slope against the dose;
* the dose the knob would need for the study's gaps: +16.8 s on DWB and −6.5 s on TEB, if
  the knob differed between the decision layers' stacks (from the slope, and where the
  measured curve reaches it within the swept range), or why no dose can.

Knobs (:data:`KNOBS`): ``latency`` (command latency, 0–0.4 s), ``odom_noise`` (0–5 % of each
increment), ``loc_noise`` (0–5 cm with 0–3°), ``person_noise`` (0–5 cm with 0–3°),
``control_rate`` (10, 20 Hz), ``dispatch_delay`` and ``result_delay`` (0–3 s), ``tick_period``
(event-driven, then 0.1–5 s: the behaviour tree's tick and the PDDL performers' poll).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from plansys.apps.socialnav import study_values
from plansys.apps.socialnav.experiments import RunOptions, make_tasks, run_tasks, write_results
from plansys.apps.socialnav.settings import StudySettings, describe
from plansys.apps.socialnav.stats import format_p, linear_fit, paired, summarize

MISSIONS = ("pddl", "bt")
CONTROLLERS = ("dwb", "teb")
STUDY_GAP = {
    c: study_values.TABLE1[("pddl", c)]["tau"][0] - study_values.TABLE1[("bt", c)]["tau"][0]
    for c in CONTROLLERS
}
DEG = math.pi / 180.0


@dataclass(frozen=True)
class Knob:
    """One swept setting: its doses (numbers; ``texts`` name them in tables) and how a dose
    changes the settings."""

    name: str
    unit: str
    doses: tuple[float, ...]
    apply: Callable[[StudySettings, float], StudySettings]
    texts: tuple[str, ...] = ()
    what: str = ""

    def text(self, dose: float) -> str:
        if self.texts:
            return self.texts[self.doses.index(dose)]
        return f"{dose:g}"


def _stack(**fields: Callable[[float], float]) -> Callable[[StudySettings, float], StudySettings]:
    def apply(s: StudySettings, dose: float) -> StudySettings:
        return s.with_(stack=replace(s.stack, **{k: f(dose) for k, f in fields.items()}))

    return apply


def _tick(s: StudySettings, period: float) -> StudySettings:
    rate: float | str = "event" if period == 0 else 1.0 / period
    return s.with_(bt_rate=rate, pddl_rate=rate)


KNOBS: dict[str, Knob] = {
    "latency": Knob(
        "latency",
        "s",
        (0.0, 0.05, 0.1, 0.2, 0.3, 0.4),
        _stack(command_latency_s=lambda d: d),
        what="command latency, controller to base",
    ),
    "odom_noise": Knob(
        "odom_noise",
        "fraction",
        (0.0, 0.01, 0.02, 0.03, 0.04, 0.05),
        _stack(odom_noise=lambda d: d),
        what="odometry noise, sd of each increment's relative error",
    ),
    "loc_noise": Knob(
        "loc_noise",
        "m",
        (0.0, 0.01, 0.02, 0.03, 0.04, 0.05),
        _stack(loc_noise_xy=lambda d: d, loc_noise_yaw=lambda d: d / 0.05 * 3.0 * DEG),
        texts=("0", "1 cm/0.6°", "2 cm/1.2°", "3 cm/1.8°", "4 cm/2.4°", "5 cm/3°"),
        what="localisation error at each AMCL-like update, sd (with 0.6° per cm)",
    ),
    "person_noise": Knob(
        "person_noise",
        "m",
        (0.0, 0.01, 0.02, 0.03, 0.04, 0.05),
        _stack(person_noise_xy=lambda d: d, person_noise_yaw=lambda d: d / 0.05 * 3.0 * DEG),
        texts=("0", "1 cm/0.6°", "2 cm/1.2°", "3 cm/1.8°", "4 cm/2.4°", "5 cm/3°"),
        what="people-tracking error at 10 Hz, sd (with 0.6° per cm)",
    ),
    "control_rate": Knob(
        "control_rate",
        "Hz",
        (10.0, 20.0),
        _stack(control_rate_hz=lambda d: d),
        what="control rate of the local controller (Nav2's default: 20 Hz)",
    ),
    "dispatch_delay": Knob(
        "dispatch_delay",
        "s",
        (0.0, 0.5, 1.0, 1.5, 2.0, 3.0),
        _stack(dispatch_delay_s=lambda d: d),
        what="delay from the decision layer's request to the skill's goal",
    ),
    "result_delay": Knob(
        "result_delay",
        "s",
        (0.0, 0.5, 1.0, 1.5, 2.0, 3.0),
        _stack(result_delay_s=lambda d: d),
        what="delay from a navigation's end to the decision layer's knowledge of it",
    ),
    "tick_period": Knob(
        "tick_period",
        "s",
        (0.0, 0.1, 0.5, 1.0, 2.0, 5.0),
        _tick,
        texts=("event", "0.1", "0.5", "1", "2", "5"),
        what="the behaviour tree's tick and the PDDL performers' poll period (0: event-driven)",
    ),
}
BASE_DOSE = {"control_rate": 10.0, "tick_period": 1.0}  # the dose the study's settings have (others: 0)


def knob(name: str) -> Knob:
    from plansys.errors import check_choice

    check_choice("dose knob", name, KNOBS)
    return KNOBS[name]


def dose_tasks(name: str | Knob, opts: RunOptions) -> list:
    """The trials :func:`run_dose` runs for one knob (in its order)."""
    k = name if isinstance(name, Knob) else knob(name)
    configs = [{"mission": m, "controller": c} for m in MISSIONS for c in CONTROLLERS]
    tasks = []
    for dose in k.doses:
        st = k.apply(opts.settings, dose)
        tasks += make_tasks(
            "approach", configs, opts.trials, opts.seed, st, labels={"knob": k.name, "dose": dose}
        )
    return tasks


def run_dose(name: str | Knob, opts: RunOptions) -> tuple[list[dict], dict, float]:
    """One knob's sweep (a name of :data:`KNOBS` or a :class:`Knob`), ``opts.trials`` paired
    trials per dose and configuration."""
    k = name if isinstance(name, Knob) else knob(name)
    t0 = time.perf_counter()
    tasks = dose_tasks(k, opts)
    rows = run_tasks(tasks, opts.jobs, opts.progress, opts.scheduler, opts.cache, queue=opts.queue)
    summary = summarize_dose(k, rows, opts)
    wall = time.perf_counter() - t0
    if opts.out_dir is not None:
        title = (
            f"Dose-response of {k.name} ({k.what}): {opts.trials} paired trials per dose and configuration, "
            f"seed {opts.seed}\n\nSettings at dose 0: {describe(opts.settings)}"
        )
        write_results(opts.out_dir, rows, summary, dose_md(summary), title, compress=True)
        if opts.plots:
            from plansys.apps.socialnav import plots

            plots.dose_response(summary, opts.out_dir / f"dose_{k.name}.png")
    return rows, summary, wall


def _fit(rows: list[dict], base: float) -> dict:
    """The slope of τ against the dose, paired: each successful trial's τ minus the same
    world's τ at the study's dose (same configuration), against the dose's distance from it
    (the world's own variance cancels; pooled groups keep their own baselines)."""
    ref = {
        (r["mission"], r["controller"], r["trial"]): r["tau"]
        for r in rows
        if r["dose"] == base and r["success"]
    }
    xs, ys = [], []
    for r in rows:
        k = (r["mission"], r["controller"], r["trial"])
        if r["success"] and k in ref:
            xs.append(r["dose"] - base)
            ys.append(r["tau"] - ref[k])
    return linear_fit(xs, ys)


def summarize_dose(k: Knob, rows: list[dict], opts: RunOptions) -> dict:
    base = BASE_DOSE.get(k.name, 0.0)
    confs = []
    for m in MISSIONS:
        for c in CONTROLLERS:
            group = [r for r in rows if r["mission"] == m and r["controller"] == c]
            per_dose = []
            for dose in k.doses:
                at = [r for r in group if r["dose"] == dose]
                ok = [r for r in at if r["success"]]
                per_dose.append(
                    {
                        "dose": dose,
                        "dose_text": k.text(dose),
                        "trials": len(at),
                        "success_rate": round(len(ok) / len(at), 6) if at else 0.0,
                        "tau": summarize(r["tau"] for r in ok),
                        "time_not_moving": summarize(r["time_not_moving"] for r in ok),
                        "d_t": summarize(r["d_t"] for r in ok),
                        "d_t_localised": summarize(r["d_t_localised"] for r in ok),
                    }
                )
            confs.append(
                {
                    "mission": m,
                    "controller": c,
                    "label": f"{m.upper()}+{c.upper()}",
                    "doses": per_dose,
                    "fit": _fit(group, base),
                }
            )
    by_controller = {c: _fit([r for r in rows if r["controller"] == c], base) for c in CONTROLLERS}
    by_mission = {m: _fit([r for r in rows if r["mission"] == m], base) for m in MISSIONS}
    gaps, inter_x, inter_y = [], [], []
    for dose in k.doses:
        at = {(r["mission"], r["controller"], r["trial"]): r for r in rows if r["dose"] == dose}
        trials = sorted({t for (_m, _c, t) in at})
        entry: dict[str, Any] = {"dose": dose, "dose_text": k.text(dose)}
        for c in CONTROLLERS:
            both = [
                t
                for t in trials
                if at.get(("pddl", c, t), {}).get("success") and at.get(("bt", c, t), {}).get("success")
            ]
            entry[c] = paired(
                [at[("pddl", c, t)]["tau"] for t in both], [at[("bt", c, t)]["tau"] for t in both]
            )
        full = [
            t
            for t in trials
            if all(at.get((m, c, t), {}).get("success") for m in MISSIONS for c in CONTROLLERS)
        ]
        inter = [
            (at[("pddl", "dwb", t)]["tau"] - at[("bt", "dwb", t)]["tau"])
            - (at[("pddl", "teb", t)]["tau"] - at[("bt", "teb", t)]["tau"])
            for t in full
        ]
        entry["interaction"] = summarize(inter)
        inter_x += [dose] * len(inter)
        inter_y += inter
        gaps.append(entry)
    summary = {
        "scenario": "dose",
        "knob": k.name,
        "what": k.what,
        "unit": k.unit,
        "doses": list(k.doses),
        "dose_texts": [k.text(d) for d in k.doses],
        "base_dose": BASE_DOSE.get(k.name, 0.0),
        "seed": opts.seed,
        "trials_per_dose": opts.trials,
        "settings": opts.settings.to_dict(),
        "configurations": confs,
        "by_controller": by_controller,
        "by_mission": by_mission,
        "gap": gaps,
        "interaction_fit": linear_fit(inter_x, inter_y),
    }
    summary["needed"] = {c: needed_dose(summary, c, STUDY_GAP[c]) for c in CONTROLLERS}
    return summary


def _curve(summary: dict, controller: str) -> list[tuple[float, float]]:
    """(dose, mean τ over both decision layers) of ``controller``'s configurations."""
    out = []
    for i, dose in enumerate(summary["doses"]):
        ms = [
            c["doses"][i]["tau"]["mean"]
            for c in summary["configurations"]
            if c["controller"] == controller and c["doses"][i]["tau"]["mean"] is not None
        ]
        if len(ms) == len(MISSIONS):
            out.append((dose, sum(ms) / len(ms)))
    return out


def needed_dose(summary: dict, controller: str, target: float) -> dict:
    """The dose of the knob, given to PDDL's stack only, that would make τ(PDDL) − τ(BT) on
    ``controller`` equal ``target`` (the study's gap): from the paired linear slope, and the
    first dose (linearly interpolated) at which the measured curve moves by ``target`` from
    the study's setting of the knob, or why none can."""
    fit = summary["by_controller"][controller]
    base = summary["base_dose"]
    slope = fit["slope"]
    lo, hi = min(summary["doses"]), max(summary["doses"])
    out: dict[str, Any] = {"target_s": round(target, 6), "slope": slope, "from_slope": None}
    curve = _curve(summary, controller)
    ref = next((m for d, m in curve if d == base), None)
    if ref is not None:
        out["largest_change_s"] = round(max((m - ref for _d, m in curve), key=abs, default=0.0), 6)
    if len(summary["doses"]) == 2:  # a two-level knob (the control rate): no dose in between
        out["why"] = f"two settings only; the other changes τ by {out.get('largest_change_s', 0.0):+.1f} s"
        out["reached_at"] = None
        return out
    if slope is None:
        out["why"] = "no fit (too few successful trials)"
    elif slope == 0 or not math.isfinite(target / slope):
        out["why"] = "τ does not change with it"
    else:
        dose = base + target / slope
        out["from_slope"] = round(dose, 6)
        if dose < lo:
            out["why"] = "impossible: τ moves the other way with this knob"
        elif dose > hi:
            out["why"] = f"beyond the swept range (≤ {hi:g} {summary['unit']})"
        else:
            out["why"] = "within the swept range"
    reached = None
    if ref is not None:
        for (d0, m0), (d1, m1) in zip(curve, curve[1:]):
            if d1 <= base:
                continue
            r0, r1 = m0 - ref, m1 - ref
            if (r0 - target) * (r1 - target) <= 0 and r1 != r0:
                reached = d0 + (target - r0) / (r1 - r0) * (d1 - d0)
                break
    out["reached_at"] = None if reached is None else round(reached, 6)
    return out


def dose_md(summary: dict) -> str:
    unit = summary["unit"]
    texts = summary["dose_texts"]
    lines = [
        f"Knob: {summary['knob']} ({summary['what']}). τ (s) mean (sd) over successful trials, success rate in "
        "brackets:",
        "",
        "| configuration | " + " | ".join(texts) + f" | slope (s per {unit}) [95 % CI] |",
        "|---|" + "---|" * (len(texts) + 1),
    ]
    for c in summary["configurations"]:
        cells = []
        for d in c["doses"]:
            t = d["tau"]
            cells.append(
                "–" if t["mean"] is None else f"{t['mean']:.1f} ({t['sd']:.1f}) [{d['success_rate']:.2f}]"
            )
        lines.append(f"| {c['label']} | " + " | ".join(cells) + f" | {_slope(c['fit'])} |")
    lines += [
        "",
        "| pooled | slope (s per unit) [95 % CI], p |",
        "|---|---|",
    ]
    for c, fit in summary["by_controller"].items():
        lines.append(f"| {c.upper()} (PDDL and BT) | {_slope(fit, True)} |")
    for m, fit in summary["by_mission"].items():
        lines.append(f"| {m.upper()} (DWB and TEB) | {_slope(fit, True)} |")
    lines.append(
        f"| interaction (PDDL − BT on DWB) − (PDDL − BT on TEB) | {_slope(summary['interaction_fit'], True)} |"
    )
    lines += [
        "",
        "| dose | PDDL − BT on DWB (s) | PDDL − BT on TEB (s) | interaction (s) |",
        "|---|---|---|---|",
    ]
    for g in summary["gap"]:
        lines.append(f"| {g['dose_text']} | {_d(g['dwb'])} | {_d(g['teb'])} | {_d(g['interaction'])} |")
    lines += ["", "Dose needed for the study's PDDL − BT gap, if only PDDL's stack had it:", ""]
    for c, n in summary["needed"].items():
        where = (
            ""
            if n.get("reached_at") is None
            else f"; the measured curve reaches it at {n['reached_at']:.3g} {unit}"
        )
        lines.append(
            f"- {c.upper()} {n['target_s']:+.1f} s: "
            + ("–" if n.get("from_slope") is None else f"{n['from_slope']:.3g} {unit} from the slope")
            + f" ({n['why']}){where}; largest change measured {n.get('largest_change_s', 0.0):+.2f} s."
        )
    return "\n".join(lines) + "\n"


def _slope(fit: dict, with_p: bool = False) -> str:
    if fit.get("slope") is None:
        return "–"
    lo, hi = fit["ci95"]
    p = f", p {format_p(fit.get('p'))}" if with_p else ""
    return f"{fit['slope']:+.3g} [{lo:+.3g}, {hi:+.3g}]{p}"


def _d(s: dict) -> str:
    if not s or s.get("mean") is None:
        return "–"
    lo, hi = s["ci95"]
    return f"{s['mean']:+.2f} [{lo:+.2f}, {hi:+.2f}] (n={s['n']})"
