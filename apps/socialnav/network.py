"""The resources report's network column: each configuration's DDS traffic through ROS 2.

Why a measurement of its own: the study reported its whole system's outgoing traffic per
configuration (PDDL 5.3–6.6 kB/s, BT 8.0–8.4 kB/s). Ours is the traffic between the two
processes of a trial through ROS 2 (``plansys sim approach --ros2`` and the mission,
:func:`~plansys.apps.socialnav.ros2_trial.traffic_trial`), every byte on a private network
namespace's loopback with shared memory off: our transport, not the study's. It needs root
and ``plansys[ros2]``, so it runs apart from the CPU / memory trials and is written beside
them (``network.json``, ``network.md`` in the resources folder), where the resources report
picks it up (:func:`with_network`).

* :func:`measure_network` — ``trials`` trials per configuration, the person's heading of trial
  ``i`` the one of the in-process trial ``i`` of the same seed (paired), the load with each;
* :func:`write_network` / :func:`network_md` — the files;
* :func:`with_network` — a resources summary with the measured column (``ros2_traffic``).
"""

from __future__ import annotations

import json
import os
import statistics
from collections.abc import Callable
from pathlib import Path
from typing import Any

NETWORK_FILE = "network.json"
REAL_TIME_FACTOR = 10.0  # the simulator's real-time factor for the traffic trials
CONFIGURATIONS = (("pddl", "dwb"), ("pddl", "teb"), ("bt", "dwb"), ("bt", "teb"))
TRANSPORT = (
    "ROS 2 Kilted's Fast DDS between `plansys sim approach --ros2` and the trial's mission process, every "
    "byte on a private network namespace's loopback (shared memory off), from the mission's start to its "
    "end, per sim second (= bytes/s had the trial run in real time); discovery included"
)


def measure_network(
    trials: int = 3,
    seed: int = 0,
    real_time_factor: float = REAL_TIME_FACTOR,
    on_trial: Callable[[], None] | None = None,
) -> dict:
    """``trials`` ROS 2 trials per configuration (PDDL / BT × DWB / TEB); returns the
    summary written as ``network.json``: per configuration (key ``pddl_dwb``, ...) the mean
    and sd of kB per sim second, successes, τ and every trial (heading, kB/s, τ, success,
    load average at its start). ``on_trial`` is called after each trial (a progress bar).

    Raises :class:`plansys.ros2.netns.NetnsUnavailable` (not root) and
    :class:`plansys.errors.PlansysError` (a process failed) as ``traffic_trial`` does.
    """
    from plansys.apps.socialnav.experiments import world_seed
    from plansys.apps.socialnav.ros2_trial import traffic_trial
    from plansys.skills.navigation.trial import draw_person_yaw

    headings = [draw_person_yaw(world_seed(seed, i)) for i in range(trials)]
    load0 = list(os.getloadavg())
    configurations: dict[str, dict] = {}
    for i, yaw in enumerate(headings):  # interleaved: a load change hits every configuration alike
        for mission, controller in CONFIGURATIONS:
            load = os.getloadavg()[0]
            row = traffic_trial(mission, controller, person_yaw=yaw, real_time_factor=real_time_factor)
            entry = configurations.setdefault(f"{mission}_{controller}", {"per_trial": []})
            entry["per_trial"].append(
                {
                    "index": i,
                    "person_yaw": yaw,
                    "kb_per_sim_s": (row.get("dds_bytes_per_sim_s") or 0.0) / 1000.0,
                    "bytes": row.get("dds_bytes"),
                    "tau": row.get("tau"),
                    "success": bool(row.get("success")),
                    "status": row.get("status"),
                    "navigation_failure": row.get("navigation_failure"),
                    "load_average_1min": load,
                }
            )
            if on_trial is not None:
                on_trial()
    for entry in configurations.values():
        per = entry["per_trial"]
        kb = [t["kb_per_sim_s"] for t in per]
        entry.update(
            kb_per_sim_s=statistics.fmean(kb),
            kb_per_sim_s_sd=statistics.stdev(kb) if len(kb) > 1 else 0.0,
            trials=len(per),
            successes=sum(t["success"] for t in per),
            tau_mean=statistics.fmean(t["tau"] or 0.0 for t in per),
            real_time_factor=real_time_factor,
        )
    return {
        "seed": seed,
        "trials_per_configuration": trials,
        "real_time_factor": real_time_factor,
        "transport": TRANSPORT,
        "load_average_start": load0,
        "load_average_end": list(os.getloadavg()),
        "configurations": configurations,
    }


def network_md(network: dict) -> str:
    """The measurement as a Markdown table beside the study's figures."""
    from plansys.apps.socialnav.study_values import NETWORK_KBPS

    n = network["trials_per_configuration"]
    lo0, lo1 = network["load_average_start"][0], network["load_average_end"][0]
    lines = [
        f"# DDS traffic per configuration (the resources report's network column), {n} trial(s) each",
        "",
        f"Ours: {network['transport']}. Simulator at real-time factor {network['real_time_factor']:g}; "
        f"seed {network['seed']} (trial i has the person heading of the in-process trial i); the study's "
        f"settings; load average (1 min) {lo0:.1f} at the start, {lo1:.1f} at the end. Generated by "
        f"`plansys experiment network --trials {n} --seed {network['seed']} --real-time-factor "
        f"{network['real_time_factor']:g}` (as root).",
        "",
        "| configuration | DDS kB/s (ours), mean (sd) | trials succeeded | τ mean s | study network kB/s |",
        "|---|---|---|---|---|",
    ]
    for name, c in network["configurations"].items():
        lo_hi = NETWORK_KBPS.get(name.split("_")[0])
        study = "–" if lo_hi is None else f"{lo_hi[0]}–{lo_hi[1]}"
        sd = f" ({c['kb_per_sim_s_sd']:.1f})" if c["trials"] > 1 else ""
        lines.append(
            f"| {name} | {c['kb_per_sim_s']:.1f}{sd} | {c['successes']}/{c['trials']} | {c['tau_mean']:.1f} | {study} |"
        )
    lines += [
        "",
        "Not the study's figure: the study's is the outgoing traffic of its whole system (Gazebo, Nav2, the "
        "decision layer, between machines); ours is two processes and another set of topics (the 360-ray scan "
        "at 10 Hz alone is ~15 kB/s). Failed trials are counted all the same (their bytes per sim second); "
        "`network.json` has every trial, with why a failed one's navigation ended.",
    ]
    return "\n".join(lines) + "\n"


def write_network(network: dict, out_dir: Path) -> None:
    """``network.json`` and ``network.md`` in ``out_dir`` (created)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / NETWORK_FILE).write_text(json.dumps(network, indent=2) + "\n")
    (out_dir / "network.md").write_text(network_md(network))


def with_network(resources: dict, resources_dir: Path | None) -> dict:
    """``resources`` (a resources summary) with its network column: the traffic it measured
    itself (``ros2_traffic``), else the one of ``resources_dir/network.json`` when that file
    is there (marked ``ros2_traffic_source``), else unchanged."""
    if resources.get("ros2_traffic") or resources_dir is None:
        return resources
    path = Path(resources_dir) / NETWORK_FILE
    if not path.exists():
        return resources
    network: dict[str, Any] = json.loads(path.read_text())
    return {**resources, "ros2_traffic": network["configurations"], "ros2_traffic_source": NETWORK_FILE}
