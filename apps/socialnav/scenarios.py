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

from plansys.apps.socialnav.settings import StudySettings
from plansys.apps.socialnav.world_setup import PERSON, build_world
from plansys.skills.dialog import STUDY_FIRST_DELAY_S, STUDY_SPACING_S, study_script
from plansys.skills.navigation.proxemics import INTIMATE_RADIUS, PERSONAL_RADIUS
from plansys.skills.navigation.requests import adjusted_radius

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
    """Run one mission with the PDDL or the BT front-end; returns status and log bits.

    ``rate``: the behaviour tree's tick rate (the PDDL performers' rate is the world's
    ``performer_rate``); ``planner``: a planner name or object (PDDL).
    """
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
    """A trial's metric columns: :meth:`TrialMetrics.to_dict` with its Ψ variants flattened
    (``psi_<zone>_<geometry>_<shape>_<rate>[_s]``), its τ breakdown flattened to the
    kinematic floor (d_t / v_max) and the time lost above it per phase (``lost_<phase>``)."""
    d = metrics.to_dict()
    d.update(d.pop("psi_variants", None) or {})
    br = d.pop("tau_breakdown")
    if br:
        d["tau_floor"] = br["floor"]
        d.update({f"lost_{k}": v for k, v in br["lost"].items()})
    return d


_WARM = False


def skip_warm_up() -> None:
    """For resource measurements: a process should load only what its configuration needs."""
    global _WARM
    _WARM = True


def warm_up() -> None:
    """Pay this process's one-time costs (imports, the planner's first call, py_trees) before
    a trial, so a charged trial is not charged for the module loading of whichever trial a
    worker happens to run first."""
    global _WARM
    if _WARM:
        return
    import py_trees  # noqa: F401

    from plansys.apps.socialnav.pddl_mission import APPROACH_PROBLEM, PddlMission
    from plansys.execution import engine  # noqa: F401
    from plansys.execution.clock import SimClock

    world = build_world("teb", seed=0, person_yaw=math.pi, clock=SimClock())
    mission = PddlMission(world, APPROACH_PROBLEM)
    mission.pe.set_goal(mission.goal)
    mission.planner.solve(mission.de.domain, mission.pe.to_problem())
    mission.close()
    _WARM = True


def trial_world(
    controller: str,
    seed: int,
    settings: StudySettings,
    person_yaw: float | None = None,
    dialog_script: Any = None,
    scene: str = "house",
) -> Any:
    """The world of one trial, built with the run's settings on a deliberation clock."""
    from plansys.apps.socialnav.deliberation import DeliberationClock

    return build_world(
        controller,
        seed=seed,
        person_yaw=person_yaw,
        dialog_script=dialog_script,
        clock=DeliberationClock(settings.deliberation, costs=settings.deliberation_costs),
        nav_config=settings.nav_config(),
        controller_params=settings.controller_params(controller),
        sim_options=settings.sim_options(),
        performer_rate=settings.pddl_rate,
        interaction_end=settings.interaction_end,
        scene=scene,
    )


def approach_trial(
    mission: str = "pddl",
    controller: str = "dwb",
    seed: int = 0,
    person_yaw: float | None = None,
    settings: StudySettings | None = None,
    series: bool = True,
    details: bool = False,
    planner: Any = None,
    scene: str = "house",
) -> dict:
    """Scenario 1 (approach, return home) in ``scene``; the person's heading is drawn from ``seed``."""
    from plansys.skills.navigation.trial import measure_trial

    settings = settings or StudySettings()
    world = trial_world(controller, seed, settings, person_yaw, scene=scene)
    world.start()
    box: dict = {}

    def drive() -> bool:
        box["out"] = run_mission(
            world, mission, "approach", rate=settings.bt_rate, planner=planner or settings.planner
        )
        return box["out"]["status"] == "succeeded" and _approach_then_home(world)

    person = world.sim.world.person(world.person_id(PERSON))
    result = measure_trial(world.sim, drive, seed=seed, person_yaw=person.yaw)
    m, out = result.metrics, box["out"]
    rt = world.reaction_times()
    nav = world.sim.navigation
    row = {
        **metric_columns(m),
        "status": out["status"],
        "person_yaw": person.yaw,
        "recoveries": sum(1 for _t, what in nav.recovery_log if what == "recovery"),
        "recovery_retries": sum(1 for _t, what in nav.recovery_log if what == "retry"),
        "controller_failures": nav.controller_failures,
        "navigations": len(nav.history),
        "replans": out.get("replans", 0),
        "first_command_sim_s": world.sim.robot.first_cmd_sim,
        "charged_s": world.clock.charged_s,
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


def idle_trial(
    seed: int = 0, controller: str = "dwb", duration_s: float = 30.0, settings: StudySettings | None = None
) -> dict:
    """The resource baseline: the same world, stepped for ``duration_s`` with no mission."""
    settings = settings or StudySettings()
    world = trial_world(controller, seed, settings)
    world.start()
    world.clock.run_until(lambda: False, timeout=duration_s)
    world.stop()
    return {"success": True, "tau": world.now(), "mission": "idle", "charged_s": 0.0}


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
def preferred_radius(t: float, requests: list[tuple[float, str, str]]) -> float:
    """The person's preferred intimate radius at time t: 0.45 m changed by every request so far."""
    r = INTIMATE_RADIUS
    for tr, kind, _p in requests:
        if tr <= t + 1e-9:
            r = adjusted_radius(r, kind)
    return r


def dialog_trial(
    mission: str = "pddl",
    adaptive: bool = True,
    seed: int = 0,
    controller: str = "teb",
    first_delay: float = STUDY_FIRST_DELAY_S,
    spacing: float = STUDY_SPACING_S,
    person_yaw: float | None = None,
    settings: StudySettings | None = None,
    details: bool = False,
) -> dict:
    """Scenario 2. The person roughly faces the robot's home (heading π ± π/4, from the seed).

    With the study's 0.2 m goal tolerance a "get close" request (0.1 m closer) is within
    tolerance of the new pose at once, so the adaptive robot need not move for it (Nav2's
    behaviour); ``settings.goal_tolerance`` 0.1 makes it re-position for every request.
    """
    from plansys.skills.navigation.trial import draw_person_yaw, measure_trial

    settings = settings or StudySettings()
    if person_yaw is None:
        person_yaw = draw_person_yaw(seed, math.pi - math.pi / 4, math.pi + math.pi / 4)
    world = trial_world(
        controller, seed, settings, person_yaw, dialog_script=study_script(first_delay, spacing)
    )
    n_requests = len(world.dialog.script)

    def keep_alive() -> bool:
        if not world.dialog.finished:
            return True
        return world.now() < world.requests[-1][0] + spacing if world.requests else False

    world.start()
    box: dict = {}

    def drive() -> bool:
        box["out"] = run_mission(
            world,
            mission,
            "dialog",
            adaptive=adaptive,
            rate=settings.bt_rate,
            keep_alive=keep_alive,
            planner=settings.planner,
        )
        return box["out"]["status"] == "succeeded"

    result = measure_trial(world.sim, drive, seed=seed, person_yaw=person_yaw, window="recording")
    out, m, samples = box["out"], result.metrics, result.samples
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
        "charged_s": world.clock.charged_s,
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
