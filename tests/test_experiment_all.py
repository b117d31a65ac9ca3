"""``plansys experiment all``: every table and figure, and report.md beside the study's numbers."""

from __future__ import annotations

import json

from plansys.cli.main import main


def test_the_small_room_is_smaller_and_holds_the_scene():
    from plansys.apps.socialnav.world_setup import build_world

    room = build_world("teb", seed=0, scene="small_room")
    house = build_world("teb", seed=0)
    free = lambda w: int((~w.sim.world.map.occupied).sum())  # noqa: E731
    assert free(room) < free(house) / 3
    person = room.sim.world.people[0]
    assert (person.x, person.y) == (2.0, -3.0) and room.waypoint_pose("home") == (-1.0, -3.0, 0.0)
    assert room.sim.world.clearance(person.x, person.y) > 1.8  # 2 m to the walls, 1.84 m to the plant pot


def test_experiment_all_writes_every_table_figure_and_the_report(tmp_path, capsys):
    out = tmp_path / "all"
    argv = ["experiment", "all", "--trials", "1", "--dwb-grid", "12x24", "--quiet", "--out", str(out)]
    argv += ["--knobs", "dispatch_delay", "--seeds", "1"]  # the suite's share of the sweeps
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert {"table1", "table1_measured", "table1_zero_cost", "tau_modes", "table2", "dialog"} <= set(summary)
    assert {"factorial", "dose", "robustness"} <= set(summary) and list(summary["dose"]) == ["dispatch_delay"]
    assert summary["table1"]["settings"]["stack"]["command_latency_s"] == 0.0  # the stack model is recorded
    assert summary["table1"]["settings"]["deliberation"] == "modelled"
    assert summary["table1"]["settings"]["deliberation_costs"]["plan_call_ms"] > 0  # the constants used
    assert summary["table1_measured"]["settings"]["deliberation"] == "measured"
    assert summary["table1_zero_cost"]["settings"]["deliberation"] == "zero-cost"
    assert {d["difference"] for d in summary["tau_modes"]} == {
        "modelled - measured",
        "modelled - zero-cost",
        "measured - zero-cost",
    }
    assert summary["table2"]["scene"] == "small_room"
    for name in (
        "table1/social_cost.png",
        "table2/summary.md",
        "dialog/psi_per_interaction.png",
        "dialog_tolerance_0.1/summary.json",
        "resources/fig15_cpu.png",
        "resources/fig16_memory.png",
        "deliberation/deliberation.json",
        "machine.json",
        "factorial/tau_per_cell.png",
        "dose/dispatch_delay/dose_dispatch_delay.png",
        "robustness/summary.json",
        "table3/table3.json",
    ):
        assert (out / name).stat().st_size > 0, name
    report = (out / "report.md").read_text()
    for heading in (
        "## Table 1",
        "## τ in every deliberation mode",
        "## Table 2",
        "## Fig. 14",
        "## Fig. 15/16",
        "## Differences to the study",
        "## Metrics as the study defines them",
        "## The factorial",
        "## Dose-response of the stack model",
        "## Table 3",
        "## Robustness",
        "## Table 4",
        "## Threats to validity",
    ):
        assert heading in report
    assert "p=0" not in report and "Gazebo physics" not in report  # no p printed as 0, no untested blame
    machine = json.loads((out / "machine.json").read_text())
    # Table 1's cells, TEB's goal twins, and the recoveries-on trials whose controller never failed
    assert machine["cpu_per_part"]["factorial"]["trials_reused"] == 12
    assert "89.28 (17.64)" in report and "65.59" in report  # the study's values beside ours
    assert "DWB 12x24 samples (fast grid, not the study's)" in report
    delib = json.loads((out / "deliberation" / "deliberation.json").read_text())
    assert delib["measured_minus_zero_cost"]["mean"] > 1.0  # the 1.5 s planner moved τ when measured
    assert delib["modelled_minus_zero_cost"]["mean"] > 1.0  # and the model told a call costs 1.5 s
