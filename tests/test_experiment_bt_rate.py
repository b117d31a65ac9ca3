"""`plansys experiment --bt-rate`: the behavior tree's tick rate is a user option."""

from __future__ import annotations

import csv
import json

from plansys.apps.socialnav.experiments import approach_configs, make_tasks, with_bt_rate
from plansys.cli.main import main


def test_default_rate_leaves_configurations_and_seeds_unchanged():
    configs = approach_configs(["pddl", "bt"], ["dwb"])
    assert with_bt_rate(configs, 1.0) == configs
    before = make_tasks("approach", configs, 2, seed=0)
    assert make_tasks("approach", with_bt_rate(configs, 1.0), 2, seed=0) == before


def test_other_rates_only_touch_bt_configurations():
    configs = with_bt_rate(approach_configs(["pddl", "bt"], ["teb"]), "event")
    assert {c["mission"]: c.get("rate") for c in configs} == {"pddl": None, "bt": "event"}


def test_event_driven_tree_runs_and_is_recorded(tmp_path, capsys):
    out = tmp_path / "exp"
    assert (
        main(
            [
                "experiment",
                "approach",
                "--mission",
                "bt",
                "--controller",
                "teb",
                "--trials",
                "1",
                "--bt-rate",
                "event",
                "--out",
                str(out),
                "--quiet",
                "--no-plots",
            ]
        )
        == 0
    )
    (row,) = list(csv.DictReader(open(out / "trials.csv")))
    assert row["rate"] == "event" and row["success"] == "True"
    assert "BT ticked at event-driven" in (out / "summary.md").read_text()
    assert json.loads((out / "summary.json").read_text())[0]["success_rate"] == 1.0


def test_bad_rate_is_bad_input(capsys):
    assert main(["experiment", "approach", "--bt-rate", "fast", "--trials", "1"]) == 2
    assert "--bt-rate" in capsys.readouterr().err
