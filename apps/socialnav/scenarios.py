"""One trial of each of the study's scenarios, with either decision layer.

* :func:`approach_trial` — scenario 1: approach the person, return home; the person's
  heading is drawn uniformly in [0, 2π) from the trial seed.
* :func:`dialog_trial` — scenario 2: approach to talk; the person asks twice to move away
  and three times to get close; the robot adapts or ignores the requests.

A trial is a pure function of its arguments (the seed fixes the person and the world), so
the experiment runner can run it in any worker. Rows are flat dicts (plus short series
for plots) ready for ``trials.csv``.
"""

from __future__ import annotations

import math
from typing import Any

from plansys.apps.socialnav.world_setup import PERSON, build_world
from plansys.skills.dialog import RADIUS_DELTA, STUDY_FIRST_DELAY_S, STUDY_SPACING_S, study_script
from plansys.skills.navigation.proxemics import INTIMATE_RADIUS, PERSONAL_RADIUS

TIMEOUT_S = 300.0


def run_mission(
    world: Any,
    mission: str,
    scenario: str,
    adaptive: bool = True,
    rate: Any = 1.0,
    timeout_s: float = TIMEOUT_S,
    keep_alive: Any = None,
    planner: Any = "native",
) -> dict:
    """Run one mission with the PDDL or the BT front-end; returns status and log bits."""
    if mission == "pddl":
        from plansys.apps.socialnav.pddl_mission import APPROACH_PROBLEM, DIALOG_PROBLEM, PddlMission

        m = PddlMission(
            world, APPROACH_PROBLEM if scenario == "approach" else DIALOG_PROBLEM, planner=planner
        )
        bridge = None
        if scenario == "dialog":
            from plansys.apps.socialnav.dialog_bridge import DialogBridge

            bridge = DialogBridge(world, m.pe, adaptive=adaptive)
        try:
            res = m.run(timeout_s=timeout_s, keep_alive=keep_alive)
        finally:
            m.close()
        return {
            "status": res.status,
            "message": res.message,
            "executed": res.executed(),
            "log": res.log,
            "replans": sum(e.replans for e in res.executions),
            "executions": len(res.executions),
            "bridge": bridge,
        }
    if mission == "bt":
        import py_trees

        from plansys.apps.socialnav import bt_missions as missions

        py_trees.blackboard.Blackboard.clear()
        root = (
            missions.approach_and_return(world)
            if scenario == "approach"
            else missions.dialog(world, PERSON, adaptive)
        )
        world.start()
        run = missions.run_in_world(root, world, rate=rate, timeout_s=timeout_s)
        status = {"success": "succeeded", "failure": "failed"}.get(run.status, run.status)
        if status == "succeeded" and keep_alive is not None:
            world.clock.run_until(lambda: not keep_alive(), timeout=timeout_s)
        world.stop()
        return {
            "status": status,
            "message": run.status,
            "executed": [],
            "log": None,
            "ticks": run.ticks,
            "root": root,
        }
    from plansys.errors import ConfigError

    raise ConfigError(f"unknown mission front-end {mission!r}; use 'pddl' or 'bt'")


def metric_columns(metrics: Any) -> dict:
    """A trial's metric columns: :meth:`TrialMetrics.to_dict` without the nested breakdown."""
    d = metrics.to_dict()
    d.pop("tau_breakdown")
    return d


def approach_trial(
    mission: str = "pddl",
    controller: str = "dwb",
    seed: int = 0,
    person_yaw: float | None = None,
    rate: Any = 1.0,
    series: bool = True,
    details: bool = False,
) -> dict:
    from plansys.skills.navigation.trial import measure_trial

    world = build_world(controller, seed=seed, person_yaw=person_yaw)
    world.start()
    box: dict = {}

    def drive() -> bool:
        box["out"] = run_mission(world, mission, "approach", rate=rate)
        return box["out"]["status"] == "succeeded" and _approach_then_home(world)

    person = world.sim.world.person(world.person_id(PERSON))
    result = measure_trial(world.sim, drive, seed=seed, person_yaw=person.yaw)
    m, out = result.metrics, box["out"]
    rt = world.reaction_times()
    row = {
        **metric_columns(m),
        "status": out["status"],
        "person_yaw": person.yaw,
        "reaction_first_command_s": rt["first_command_s"],
        "reaction_goal_active_s": rt["goal_active_s"],
        "approach_end_s": next((a["t"] for a in world.arrivals if a["kind"] == "approach"), None),
    }
    if series:
        row["series"] = _downsample_series(m.cost_series)
        row["trajectory"] = [(round(s.x, 3), round(s.y, 3)) for s in result.samples[::10]]
    if details:
        row["_out"], row["_world"] = out, world
    return row


def _approach_then_home(world: Any) -> bool:
    kinds = [(a["kind"], a["status"]) for a in world.arrivals]
    return ("approach", "succeeded") in kinds and kinds[-1] == ("return", "succeeded")


def _downsample_series(series: list[tuple[float, float]], period: float = 1.0) -> dict:
    t_out, c_out, nxt = [], [], 0.0
    for t, c in series:
        if t + 1e-9 >= nxt:
            t_out.append(round(t, 3))
            c_out.append(round(c, 3))
            nxt += period
    if series and (not t_out or t_out[-1] != round(series[-1][0], 3)):
        t_out.append(round(series[-1][0], 3))
        c_out.append(round(series[-1][1], 3))
    return {"t": t_out, "social_cost_acc": c_out}


# ---------------------------------------------------------------------------
# Scenario 2
# ---------------------------------------------------------------------------
DIALOG_NAV = {"xy_goal_tolerance": 0.1}
"""Re-positioning steps are 0.2 m / 0.1 m; Nav2's default 0.2 m goal tolerance would call
the robot "arrived" before it moved, so the dialog scenario uses a finer tolerance (skill
and controller). Scenario 2 defaults to TEB, as the study's real-robot runs did (DWB also
works at this tolerance since its rotate-to-goal deadlock was fixed)."""


def preferred_radius(t: float, requests: list[tuple[float, str, str]]) -> float:
    """The person's preferred intimate radius at time t: 0.45 m changed by every request so far."""
    r = INTIMATE_RADIUS
    for tr, kind, _p in requests:
        if tr <= t + 1e-9:
            r += RADIUS_DELTA[kind]
    return max(r, 0.05)


def dialog_trial(
    mission: str = "pddl",
    adaptive: bool = True,
    seed: int = 0,
    controller: str = "teb",
    first_delay: float = STUDY_FIRST_DELAY_S,
    spacing: float = STUDY_SPACING_S,
    rate: Any = 1.0,
    person_yaw: float | None = None,
    details: bool = False,
) -> dict:
    """Scenario 2. The person roughly faces the robot's home (heading π ± π/4, from the seed)."""
    if person_yaw is None:
        from plansys.skills.navigation.trial import draw_person_yaw

        person_yaw = draw_person_yaw(seed, math.pi - math.pi / 4, math.pi + math.pi / 4)
    world = build_world(
        controller,
        seed=seed,
        person_yaw=person_yaw,
        dialog_script=study_script(first_delay, spacing),
        nav_config=DIALOG_NAV,
        controller_params=DIALOG_NAV,
    )
    n_requests = len(world.dialog.script)

    def keep_alive() -> bool:
        if not world.dialog.finished:
            return True
        return world.now() < world.requests[-1][0] + spacing if world.requests else False

    world.start()
    world.sim.start_recording()
    out = run_mission(world, mission, "dialog", adaptive=adaptive, rate=rate, keep_alive=keep_alive)
    samples = world.sim.stop_recording()
    m = world.sim.metrics(out["status"] == "succeeded")
    reqs = list(world.requests)
    t_reach = next(
        (a["t"] for a in world.arrivals if a["kind"] == "approach" and a["status"] == "succeeded"), None
    )
    bounds = (
        ([t_reach] if t_reach is not None else [])
        + [t for t, _, _ in reqs]
        + [samples[-1].t if samples else 0.0]
    )
    names = ["approach"] + [
        f"{k} {sum(1 for _, k2, _ in reqs[: i + 1] if k2 == k)}" for i, (_, k, _) in enumerate(reqs)
    ]
    per = []
    for i in range(len(bounds) - 1):
        win = [s for s in samples if bounds[i] - 1e-9 <= s.t < bounds[i + 1] - 1e-9]
        pp, pi, dist = _psi_against(win, reqs)
        per.append({"interaction": names[i], "psi_personal": pp, "psi_intimate": pi, "distance": dist})
    inter = [s for s in samples if t_reach is not None and s.t >= t_reach - 1e-9]
    pp, pi, _ = _psi_against(inter, reqs)
    row = {
        "success": out["status"] == "succeeded" and len(reqs) == n_requests,
        "status": out["status"],
        "psi_personal": pp,
        "psi_intimate": pi,
        "d_min": m.d_min,
        "tau": m.tau,
        "requests": len(reqs),
        "person_yaw": person_yaw,
        "executed": " | ".join(out["executed"]),
        "final_radius": world.navigation.intimate_radius(world.person_id(PERSON)),
        "per_interaction": per,
        "trajectory": [(round(s.x, 3), round(s.y, 3)) for s in samples[::10]],
    }
    if details:  # tests: the mission's log and the world (not picklable, not for CSV)
        row["_out"], row["_world"] = out, world
    return row


def _psi_against(samples: list, requests: list) -> tuple[float, float, float]:
    """(Ψ personal %, Ψ intimate %, mean distance) with the person's preferred radius."""
    if not samples:
        return 0.0, 0.0, float("nan")
    dts = [b.t - a.t for a, b in zip(samples, samples[1:])]
    w = dts + [sum(dts) / len(dts) if dts else 1.0]
    total = sum(w) or 1.0
    personal = intimate = dsum = 0.0
    for wi, s in zip(w, samples):
        d = s.person_distance
        r = preferred_radius(s.t, requests)
        if d < r:
            intimate += wi
        elif d < PERSONAL_RADIUS:
            personal += wi
        dsum += wi * d
    return 100.0 * personal / total, 100.0 * intimate / total, dsum / total
