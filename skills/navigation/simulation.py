"""The simulation: world + costmap + planner + controller + goal updater + metrics, one clock.

Why one object owns them: the mission layer needs a single thing to step on its clock
(``clock.call_every(sim.dt, sim.step)``) and a single notion of simulated time. ``step()``
advances exactly one control period and never sleeps; each periodic part runs at its own
rate inside it:

* people: 25 Hz fixed sub-steps (inside ``World.step``);
* costmap: every period, but it only redraws when a person moved or a radius changed;
* goal updater 5 Hz, global planner 2 Hz, local controller every period (the skill);
* metrics: 10 Hz samples while recording.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from plansys.skills.navigation.costmap import Body, LayeredCostmap
from plansys.skills.navigation.global_planner import GlobalPlanner
from plansys.skills.navigation.metrics import Sample, TrialMetrics, compute_metrics
from plansys.skills.navigation.people import Person
from plansys.skills.navigation.proxemics import PersonZone, zone_params
from plansys.skills.navigation.robot import Limits
from plansys.skills.navigation.skill import NavigationSkill
from plansys.skills.navigation.world import HOME_POSE, PERSON_POSITION, World


def default_people(person_yaw: float = math.pi) -> list[Person]:
    """The study's scenario: one standing person at (2.5, -3.0)."""
    return [Person("person", PERSON_POSITION[0], PERSON_POSITION[1], float(person_yaw))]


class Simulation:
    """The embedded 2-D world with the navigation stack running on it."""

    def __init__(
        self,
        controller: str | Any = "dwb",
        *,
        world: World | None = None,
        people: list[Person] | None = None,
        robot_pose: tuple[float, float, float] = HOME_POSE,
        dt: float = 0.1,
        seed: int = 0,
        controller_params: dict | None = None,
        planner_rate: float = 2.0,
        goal_rate: float = 5.0,
        metrics_rate: float = 10.0,
        people_filter: bool = True,
        social_layer: bool = True,
    ) -> None:
        """``controller``: "dwb" / "teb" (built with ``make_controller``) or any object with
        ``compute_velocity(pose, velocity, path, goal, costmap, dt)`` (and optionally
        ``reset()``, ``limits``, ``last_status``)."""
        if not dt > 0:
            from plansys.errors import ConfigError

            raise ConfigError(f"control period dt must be positive, got {dt}")
        self.dt = float(dt)
        self.seed = seed
        self.world = world or World(
            robot_pose=robot_pose, people=default_people() if people is None else people, seed=seed
        )
        if isinstance(controller, str):
            from plansys.skills.navigation.controllers import make_controller

            self.controller_name = controller.lower()
            self.controller = make_controller(controller, **(controller_params or {}))
        else:
            self.controller_name = getattr(controller, "name", type(controller).__name__)
            self.controller = controller
        limits = getattr(self.controller, "limits", None)  # optional for a custom controller
        if limits is None:
            limits = Limits()
        elif not isinstance(limits, Limits):
            from plansys.errors import ConfigError

            raise ConfigError(f"controller {self.controller_name!r}: limits must be a navigation Limits")
        self.world.robot.limits = limits
        self.layers = LayeredCostmap(
            self.world.map,
            inscribed_radius=self.world.robot.radius,
            people_filter=people_filter,
            social_layer=social_layer,
            distance=(self.world.obstacle_distance, self.world.nearest_obstacle),
        )
        self.costmap = self.layers.costmap
        self.planner = GlobalPlanner()
        self.planner_rate = planner_rate
        self.goal_rate = goal_rate
        self.metrics_period = 1.0 / metrics_rate
        self.samples: list[Sample] = []
        self.recording = False
        self._next_sample = 0.0
        self._step_hooks: list[Callable[[float], None]] = []
        self.steps = 0
        self.refresh_costmap()
        self.navigation = NavigationSkill(self)

    # -- state --------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.world.time

    @property
    def robot(self):
        return self.world.robot

    def zones(self) -> list[PersonZone]:
        out = []
        for p in self.world.people:
            speed = p.speed
            motion = math.atan2(p.vy, p.vx) if speed > 0 else None
            out.append(
                PersonZone(
                    p.x,
                    p.y,
                    p.yaw,
                    zone_params(p.activity),
                    p.intimate_radius,
                    speed=speed,
                    motion_yaw=motion,
                )
            )
        return out

    def bodies(self) -> list[Body]:
        return [Body(p.x, p.y, p.body_radius) for p in self.world.people]

    def refresh_costmap(self) -> bool:
        """Bring the costmap up to date with the people (cheap when nothing changed)."""
        return self.layers.update(self.zones(), self.bodies())

    def add_step_hook(self, fn: Callable[[float], None]) -> None:
        """Call ``fn(now)`` at the end of every step (e.g. a scripted dialog skill)."""
        self._step_hooks.append(fn)

    # -- stepping -----------------------------------------------------------------------
    def step(self) -> None:
        """Advance one control period ``dt`` of simulated time."""
        self.refresh_costmap()
        v, w = self.navigation._control(self.time)
        robot = self.world.robot
        if self.navigation.handle is not None or v or w:
            robot.command(v, w, self.time)
        self.world.step(self.dt)
        self.steps += 1
        if self.recording and self.time + 1e-9 >= self._next_sample:
            self._sample()
            self._next_sample += self.metrics_period
        for fn in list(self._step_hooks):
            fn(self.time)

    def run_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Step until ``done()`` or ``timeout`` simulated seconds passed; returns done()."""
        end = self.time + timeout
        while not done():
            if self.time >= end - 1e-9:
                return False
            self.step()
        return True

    # -- metrics ------------------------------------------------------------------------
    def start_recording(self) -> None:
        self.samples = []
        self.recording = True
        self._collisions0 = len(self.world.collisions)
        self._next_sample = self.time + self.metrics_period
        self._sample()

    def stop_recording(self) -> list[Sample]:
        if self.recording and (not self.samples or self.samples[-1].t < self.time - 1e-9):
            self._sample()
        self.recording = False
        return self.samples

    def _sample(self) -> None:
        r = self.world.robot
        nearest = min(self.world.people, key=lambda p: math.hypot(p.x - r.x, p.y - r.y), default=None)
        if nearest is None:
            s = Sample(self.time, r.x, r.y, r.yaw, social_cost=self.layers.social_cost_at(r.x, r.y))
        else:
            s = Sample(
                self.time,
                r.x,
                r.y,
                r.yaw,
                nearest.x,
                nearest.y,
                nearest.intimate_radius,
                self.layers.social_cost_at(r.x, r.y),
                nearest.id,
            )
        self.samples.append(s)

    def trial_collisions(self) -> int:
        return len(self.world.collisions) - getattr(self, "_collisions0", 0)

    def metrics(self, success: bool) -> TrialMetrics:
        return compute_metrics(
            self.samples, self.trial_collisions(), success, v_max=self.world.robot.limits.max_vel_x
        )
