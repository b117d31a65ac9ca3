"""The resources report's network column: DDS traffic of a configuration through ROS 2,
counted on a private namespace's loopback with shared memory off (our transport, labelled
so, beside the study's figure)."""

from __future__ import annotations

import math

import pytest

from tests.ros2_support import traffic_trial


def test_a_trials_dds_traffic_is_counted_on_the_loopback():
    row = traffic_trial("bt", "dwb", person_yaw=math.pi, real_time_factor=10.0, timeout=180.0)
    assert row["success"] and row["mission"] == "bt" and row["collisions"] == 0
    # the scan alone is 360 float32 ranges at 10 Hz of sim time: ~15 kB per sim second
    assert row["dds_bytes_per_sim_s"] > 15_000
    assert row["dds_bytes"] == pytest.approx(row["dds_bytes_per_sim_s"] * row["tau"])
    assert row["simulator"]["commands"] > 50 and row["ros2"]["sim_time"] is True


def test_the_report_labels_the_traffic_as_our_transport():
    from plansys.apps.socialnav.resources import CONFIGS, label, resources_md

    stats = {"mean": 1.0, "sd": 0.1}
    configurations = [
        {
            "configuration": label(c),
            "trials": 1,
            "cpu_user_pct": stats,
            "cpu_system_pct": stats,
            "peak_rss_mb": stats,
        }
        for c in CONFIGS
    ]
    without = resources_md({"configurations": configurations})
    assert "DDS kB/s (ours)" in without and "Not measured in this run: add `--ros2-traffic`" in without
    traffic = {"pddl_dwb": {"kb_per_sim_s": 12.34}}
    md = resources_md({"configurations": configurations, "ros2_traffic": traffic})
    row = next(line for line in md.splitlines() if line.startswith("| pddl_dwb "))
    assert row.rstrip().endswith("| 12.3 | 5.3–6.6 |")
    assert "our transport, not the study's" in md


def _resources() -> dict:
    from plansys.apps.socialnav.resources import CONFIGS, label

    stats = {"mean": 1.0, "sd": 0.1}
    return {
        "configurations": [
            {
                "configuration": label(c),
                "trials": 1,
                "cpu_user_pct": stats,
                "cpu_system_pct": stats,
                "peak_rss_mb": stats,
            }
            for c in CONFIGS
        ]
    }


def _network() -> dict:
    per = {"kb_per_sim_s": 48.0, "kb_per_sim_s_sd": 1.5, "trials": 3, "successes": 3, "tau_mean": 22.0}
    return {
        "seed": 0,
        "trials_per_configuration": 3,
        "real_time_factor": 10.0,
        "transport": "Fast DDS on the loopback",
        "load_average_start": [2.0, 2.0, 2.0],
        "load_average_end": [3.0, 3.0, 3.0],
        "configurations": {
            "pddl_dwb": per,
            "pddl_teb": per,
            "bt_dwb": per,
            "bt_teb": {**per, "successes": 2, "kb_per_sim_s": 50.04},
        },
    }


def test_a_network_measurement_beside_the_resources_fills_their_column(tmp_path):
    from plansys.apps.socialnav.network import with_network, write_network
    from plansys.apps.socialnav.resources import resources_md

    resources = _resources()
    assert with_network(resources, tmp_path) is resources  # nothing beside: unchanged
    write_network(_network(), tmp_path)
    md = resources_md(with_network(resources, tmp_path))
    rows = {line.split(" | ")[0][2:]: line for line in md.splitlines() if line.startswith("| ")}
    assert rows["pddl_dwb"].rstrip().endswith("| 48.0 (1.5) | 5.3–6.6 |")
    assert rows["bt_teb"].rstrip().endswith("| 50.0 (1.5), 2/3 succeeded | 8.0–8.4 |")
    assert rows["idle"].rstrip().endswith("| – | – |")
    assert (
        "Measured apart by `plansys experiment network` (network.json beside this report): 3 trial(s)" in md
    )
    assert "our transport, not the study's" in md
    # a run that measured its own traffic keeps it
    own = {**resources, "ros2_traffic": {"pddl_dwb": {"kb_per_sim_s": 12.34}}}
    assert with_network(own, tmp_path) is own


def test_the_network_file_says_whose_transport_and_the_load():
    from plansys.apps.socialnav.network import network_md

    md = network_md(_network())
    assert "| bt_teb | 50.0 (1.5) | 2/3 | 22.0 | 8.0–8.4 |" in md
    assert "Ours: Fast DDS on the loopback" in md and "Not the study's figure" in md
    assert "load average (1 min) 2.0 at the start, 3.0 at the end" in md


def test_the_network_experiment_refuses_bad_input_before_any_trial():
    import subprocess
    import sys

    for args in (["--trials", "0"], ["--real-time-factor", "0"]):
        r = subprocess.run(
            [sys.executable, "-m", "plansys.cli.main", "experiment", "network", *args],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert r.returncode == 2 and "must be" in r.stderr and "Traceback" not in r.stderr, r.stderr
