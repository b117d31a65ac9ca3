"""One approach-and-return trial of the study, with the skill driven directly (no mission layer).

Why here and not in the experiment runner: it is the smallest end-to-end check of the
whole navigation stack (world, costmap, planner, controller, goal updater, metrics) and
the unit the CLI's ``plansys sim approach`` and the benchmarks run.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

from plansys.skills.navigation.metrics import TrialMetrics
from plansys.skills.navigation.world import HOME_POSE


@dataclass(slots=True)
class TrialResult:
    controller: str
    seed: int
    person_yaw: float
    metrics: TrialMetrics
    sim_time: float  # simulated seconds the trial took
    wall_time_s: float  # wall-clock seconds it took to simulate
    legs: list = field(default_factory=list)  # the NavHandles (approach, return)
    goals: list = field(default_factory=list)  # interaction pose(s) and home
    simulation: Any = field(default=None, repr=False)

    @property
    def success(self) -> bool:
        return self.metrics.success

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.sim_time / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def summary(self) -> dict:
        m = self.metrics
        return {
            "success": m.success,
            "tau": m.tau,
            "d_t": m.d_t,
            "d_min": m.d_min,
            "psi_personal": m.psi_personal,
            "psi_intimate": m.psi_intimate,
            "psi_personal_costmap": m.psi_personal_costmap,
            "psi_intimate_costmap": m.psi_intimate_costmap,
            "accumulated_cost": m.accumulated_cost,
            "collisions": m.collisions,
            "tau_breakdown": m.tau_breakdown,
            "wall_time_s": self.wall_time_s,
        }


def draw_person_yaw(seed: int) -> float:
    """The study redraws the person's heading uniformly in [0, 2 pi) for each trial."""
    import numpy as np

    return float(np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi))


def run_trial(
    controller: str | Any = "dwb",
    person_yaw: float | None = None,
    seed: int = 0,
    plot: str | None = None,
    dt: float = 0.1,
    timeout: float = 300.0,
    controller_params: dict | None = None,
) -> TrialResult:
    """Approach the person's interaction pose, then return home; measure everything.

    ``person_yaw`` None draws it from ``seed``. ``timeout`` bounds each leg in simulated
    seconds (a leg still active then is cancelled and the trial fails).
    """
    from plansys.skills.navigation.simulation import Simulation, default_people

    yaw = draw_person_yaw(seed) if person_yaw is None else float(person_yaw)
    wall0 = time.perf_counter()
    sim = Simulation(
        controller, people=default_people(yaw), seed=seed, dt=dt, controller_params=controller_params
    )
    nav = sim.navigation
    t0 = sim.time
    sim.start_recording()
    legs = []
    goals = []
    approach = nav.navigate_to_person("person", "approach")
    legs.append(approach)
    sim.run_until(lambda: approach.done, timeout)
    if not approach.done:
        approach._skill._finish(approach, "failed", f"timeout after {timeout} s")
    if approach.goal is not None:
        goals.append(approach.goal)
    success = approach.status == "succeeded"
    if success:
        back = nav.navigate_to_pose(*HOME_POSE)
        legs.append(back)
        goals.append(HOME_POSE)
        sim.run_until(lambda: back.done, timeout)
        if not back.done:
            back._skill._finish(back, "failed", f"timeout after {timeout} s")
        success = back.status == "succeeded"
    sim.stop_recording()
    metrics = sim.metrics(success)
    wall = time.perf_counter() - wall0
    result = TrialResult(sim.controller_name, seed, yaw, metrics, sim.time - t0, wall, legs, goals, sim)
    if plot:
        from plansys.skills.navigation.plots import plot_trial

        plot_trial(result, plot)
    return result
