"""`plansys experiment factorial`: layer x controller x DWB goal behaviour x recoveries, paired, deterministic."""

from __future__ import annotations

import csv
import gzip
import json

import pytest

from plansys.apps.socialnav import factorial
from plansys.cli.main import main

FAST = ["--dwb-grid", "12x24", "--deliberation", "zero-cost", "--quiet", "--no-plots"]


def test_every_cell_on_the_same_worlds_and_teb_goal_cells_run_once(tmp_path):
    # (same seed, same summary with 1 and 2 workers: tests/test_experiment_dose.py checks the shared runner)
    out = tmp_path / "j1"
    assert main(["experiment", "factorial", "--trials", "1", "--jobs", "2", "--out", str(out), *FAST]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["cells"]) == 16 and summary["settings"]["dwb_grid"] == "12x24"
    assert {(c["goal"], c["behaviours"]) for c in summary["cells"]} == {
        (g, b) for g in ("ours", "nav2") for b in ("off", "on")
    }
    rows = list(csv.DictReader(gzip.open(tmp_path / "j1" / "trials.csv.gz", "rt")))
    teb = [r for r in rows if r["controller"] == "teb"]
    by = {(r["mission"], r["goal"], r["behaviours"]): r["tau"] for r in teb}
    assert by[("pddl", "ours", "off")] == by[("pddl", "nav2", "off")]  # TEB has no DWB critics: same trials
    # a recoveries-on trial whose off twin's controller never failed is the twin's row, not run
    # again; one whose twin failed runs (Nav2's goal behaviour stalls DWB: recoveries change it)
    cell = {(r["mission"], r["controller"], r["goal"], r["behaviours"]): r for r in rows}
    derived = ran = 0
    for (m, c, g, b), r in cell.items():
        if b != "on" or (c == "teb" and g == "nav2"):
            continue
        twin = cell[(m, c, g, "off")]
        if twin["controller_failures"] == "0":
            derived += 1
            assert r["reused"] == "True" and r["tau"] == twin["tau"] and r["d_t"] == twin["d_t"]
        else:
            ran += 1
            assert r["reused"] == "False" and int(r["recoveries"]) + int(r["recovery_retries"]) > 0
    assert derived == 4 and ran == 2  # DWB and TEB with our goal behaviour; DWB with Nav2's runs
    machine = json.loads((tmp_path / "j1" / "machine.json").read_text())
    assert machine["trials_reused"] == 4 + derived and machine["trials_run"] == 16 - 4 - derived
    md = (tmp_path / "j1" / "summary.md").read_text()
    assert "reaches study mean / sd" in md and "McNemar" in md


def test_failures_are_counted_at_the_time_limit_and_success_is_compared_per_pair():
    left = [
        {"trial": 0, "success": True, "tau": 40.0, "tau_notice": 41.0},
        {"trial": 1, "success": False, "tau": 120.0, "tau_notice": 250.0},  # replanned until it gave up
        {"trial": 2, "success": True, "tau": 50.0, "tau_notice": 51.0},
    ]
    right = [
        {"trial": 0, "success": True, "tau": 30.0, "tau_notice": 31.0},
        {"trial": 1, "success": True, "tau": 35.0, "tau_notice": 36.0},
        {"trial": 2, "success": False, "tau": 80.0, "tau_notice": 80.0},
    ]
    p = factorial._pair(left, right)
    assert (p["both_succeeded"], p["only_left_succeeded"], p["only_right_succeeded"]) == (1, 1, 1)
    assert p["tau_both_succeeded"]["mean"] == 10.0
    assert p["tau_failures_counted"]["mean"] == pytest.approx(((40 - 30) + (300 - 35) + (50 - 300)) / 3)
    assert p["tau_until_end"]["mean"] == pytest.approx(((40 - 30) + (250 - 35) + (50 - 80)) / 3)
    assert p["success_p"] == 1.0
