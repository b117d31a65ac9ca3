"""The report's findings: the network difference and the threats quote what the run measured."""

from __future__ import annotations

from plansys.apps.socialnav.report_findings import _network_difference, threats_md


def test_the_network_difference_says_whether_this_run_measured_dds_traffic():
    missing = _network_difference({"resources": {"configurations": []}})
    assert missing["ours"] == "not measured in this run" and "--ros2-traffic" in missing["experiment"]
    assert "PDDL 5.3–6.6 kB/s" in missing["study"] and "BT 8.0–8.4 kB/s" in missing["study"]
    measured = _network_difference(
        {"resources": {"ros2_traffic": {"pddl_dwb": {"kb_per_sim_s": 4.25}, "bt_teb": {"kb_per_sim_s": 3.5}}}}
    )
    assert measured["ours"] == "BT+TEB 3.5 kB/s, PDDL+DWB 4.2 kB/s"
    assert measured["verdict"].startswith("not comparable")


def test_the_statistics_threat_states_the_run_sizes_not_fixed_ones():
    results = {
        "table1": {"trials_per_configuration": 30},
        "factorial": {"trials_per_cell": 30},
        "dose": {"latency": {"trials_per_dose": 6}, "tick_period": {"trials_per_dose": 6}},
        "robustness": {"trials_per_configuration": 30, "seeds": [0, 1]},
    }
    text = threats_md(results)
    assert "30 paired trials per configuration for Table 1, 30 per factorial cell, 6 per dose" in text
    assert "30 per configuration and master seed over 2 master seeds" in text
    assert "100 paired" not in text and "every 15 s" in text  # the dialog script's spacing is still filled in
