"""Experiments: paired seeded trials, parallel workers, summaries with t-based CIs, the CLI's files."""

from __future__ import annotations

import csv
import json
import math

import pytest

from plansys.apps.socialnav import experiments as ex
from plansys.apps.socialnav.stats import summarize
from plansys.cli.main import main

# machine measurements: they differ between any two runs, whatever the seed
MEASURED = {*ex.MEASURED, "reaction_first_command_s", "reaction_goal_active_s"}
FAST = ["--dwb-grid", "12x24", "--deliberation", "zero-cost"]


def test_summary_is_mean_sd_and_a_t_distribution_interval():
    s = summarize([1.0, 2.0, 3.0, 4.0])
    assert s["mean"] == 2.5 and s["n"] == 4
    assert s["sd"] == pytest.approx(1.2909944, rel=1e-6)
    half = 3.1824463 * 1.2909944 / 2  # t(0.975, 3) * sd / sqrt(n)
    assert s["ci95"] == pytest.approx([2.5 - half, 2.5 + half], rel=1e-6)
    assert summarize([5.0]) == {"mean": 5.0, "sd": 0.0, "ci95": [5.0, 5.0], "n": 1}
    assert summarize([float("nan"), 1.0, 3.0])["n"] == 2


def test_world_seeds_depend_on_seed_and_index_only_so_trials_are_paired():
    a = ex.world_seed(7, 3)
    assert a == ex.world_seed(7, 3) and len({a, ex.world_seed(8, 3), ex.world_seed(7, 4)}) == 3
    tasks = ex.make_tasks("approach", ex.approach_configs(["pddl", "bt"], ["dwb", "teb"]), 3, seed=7)
    by_index = {}
    for t in tasks:
        by_index.setdefault(t.index, set()).add(t.seed)
    assert all(len(seeds) == 1 for seeds in by_index.values())  # one world per trial index
    assert ex.mission_seed(7, {"mission": "bt"}, 3) != ex.world_seed(7, 3)  # a separate stream


def test_settings_do_not_change_the_worlds():
    from plansys.apps.socialnav.settings import StudySettings

    cfg = ex.approach_configs(["pddl", "bt"], ["dwb"])
    base = [t.seed for t in ex.make_tasks("approach", cfg, 2, 0)]
    other = StudySettings(bt_rate="event", pddl_rate=10.0, deliberation="zero-cost")
    assert [t.seed for t in ex.make_tasks("approach", cfg, 2, 0, other)] == base


def test_same_seed_same_results_with_one_and_two_workers(tmp_path):
    outs = []
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}"
        code = main(
            [
                "experiment",
                "approach",
                "--mission",
                "both",
                "--controller",
                "dwb",
                "--trials",
                "2",
                "--seed",
                "11",
                "--jobs",
                str(jobs),
                "--out",
                str(out),
                "--quiet",
                "--no-plots",
                *FAST,
            ]
        )
        assert code == 0
        outs.append(out)
    s1, s2 = ((o / "summary.json").read_text() for o in outs)
    assert s1 == s2  # byte-identical: machine measurements live in machine.json
    s1 = json.loads(s1)
    rows1, rows2 = (
        [{k: v for k, v in r.items() if k not in MEASURED} for r in csv.DictReader(open(o / "trials.csv"))]
        for o in outs
    )
    assert rows1 == rows2 and len(rows1) == 4
    assert len({r["person_yaw"] for r in rows1 if r["mission"] == "pddl"}) == 2  # redrawn per trial
    # paired: trial i of PDDL and of BT saw the same person
    yaws = {(r["mission"], r["trial"]): r["person_yaw"] for r in rows1}
    assert yaws[("pddl", "0")] == yaws[("bt", "0")] and yaws[("pddl", "1")] == yaws[("bt", "1")]

    assert s1["settings"]["dwb_grid"] == "12x24" and s1["settings"]["deliberation"] == "zero-cost"
    (pair,) = s1["paired"]
    assert pair["difference"] == "pddl - bt" and pair["pairs"] == 2
    assert {"mean", "ci95", "t_p", "wilcoxon_p"} <= set(pair["tau"])
    entry = s1["configurations"][0]
    assert {
        "mission",
        "controller",
        "trials",
        "success_rate",
        "tau",
        "d_t",
        "d_min",
        "psi_personal",
        "psi_intimate",
        "collisions",
    } <= set(entry)
    assert set(entry["tau"]) >= {"mean", "sd", "ci95"}
    assert entry["trials"] == 2 and entry["success_rate"] == 1.0
    machine = json.loads((outs[0] / "machine.json").read_text())["configurations"][0]
    assert machine["cpu_s"] > 0 and machine["peak_rss_mb"] > 10 and machine["cpu_user_s"] > 0
    md = (outs[0] / "summary.md").read_text()
    assert "89.28 (17.64)" in md and "72.52 (12.65)" in md  # the study's τ beside ours
    assert "DWB 12x24 samples (fast grid, not the study's)" in md and "deliberation zero-cost" in md
    assert "Paired differences" in md


def test_the_default_settings_give_byte_identical_summaries_with_one_and_two_workers(tmp_path):
    """The study's defaults (40x80 DWB, deliberation modelled) are deterministic: the cost model
    charges the same simulated time whatever the machine's load or the worker a trial ran on."""
    texts, charged = [], []
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}"
        argv = ["experiment", "approach", "--trials", "1", "--seed", "4", "--jobs", str(jobs)]
        assert main([*argv, "--out", str(out), "--quiet", "--no-plots"]) == 0
        texts.append((out / "summary.json").read_text())
        charged.append([r["charged_s"] for r in csv.DictReader(open(out / "trials.csv"))])
    assert texts[0] == texts[1]
    s = json.loads(texts[0])
    assert s["settings"]["deliberation"] == "modelled" and s["settings"]["dwb_grid"] == "40x80"
    assert len(s["configurations"]) == 4 and all(c["success_rate"] == 1.0 for c in s["configurations"])
    assert charged[0] == charged[1] and all(float(c) > 0 for c in charged[0])  # charged, identically


def test_dialog_experiment_summaries_and_plots(tmp_path):
    from plansys.apps.socialnav.settings import StudySettings

    opts = ex.RunOptions(trials=1, seed=3, out_dir=tmp_path, progress=False, settings=StudySettings())
    rows, summary, _wall = ex.run_dialog_experiment(["pddl"], [True, False], opts)
    summary = summary["configurations"]
    by = {s["adaptive"]: s for s in summary}
    assert set(by) == {True, False}
    for s in summary:
        assert {
            "mission",
            "adaptive",
            "trials",
            "psi_personal",
            "psi_intimate",
            "d_min",
            "per_interaction",
        } <= set(s)
        assert [p["interaction"] for p in s["per_interaction"]] == [
            "approach",
            "move_away 1",
            "move_away 2",
            "get_close 1",
            "get_close 2",
            "get_close 3",
        ]
        assert set(s["per_interaction"][0]) == {"interaction", "psi_personal", "psi_intimate", "distance"}
    assert by[False]["psi_intimate"]["mean"] > by[True]["psi_intimate"]["mean"]
    for name in ("trials.csv", "summary.json", "summary.md", "psi_per_interaction.png", "trajectories.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_approach_plots_are_written(tmp_path):
    from plansys.apps.socialnav.settings import StudySettings

    fast = StudySettings(dwb_grid="12x24")
    rows = [
        ex.run_task(t)
        for t in ex.make_tasks("approach", [{"mission": "bt", "controller": "dwb"}], 1, 5, fast)
    ]
    from plansys.apps.socialnav import plots

    paths = plots.approach_plots(rows, tmp_path, [(2.5, -3.0)])
    assert {p.name for p in paths} == {"social_cost.png", "trajectories.png", "reaction_times.png"}
    assert all(p.stat().st_size > 1000 for p in paths)
    assert rows[0]["series"]["social_cost_acc"] == sorted(rows[0]["series"]["social_cost_acc"])  # accumulated
    assert not math.isnan(rows[0]["tau"])


def test_bad_trial_count_is_a_user_error(capsys):
    assert main(["experiment", "approach", "--trials", "0"]) == 2
    assert "--trials must be >= 1" in capsys.readouterr().err
