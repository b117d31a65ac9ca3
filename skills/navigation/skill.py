"""The navigation skill: the small API a mission layer drives (goals, handles, radii).

Why a handle-based API: the mission layer (PDDL executor or behaviour tree) ticks on its
own clock and must never block; it starts a navigation, keeps the :class:`NavHandle`, and
polls ``status``/``progress`` or registers ``on_done``. All the work happens inside
``Simulation.step()``, which calls :meth:`NavigationSkill._control` once per control
period; the skill runs the goal updater (5 Hz), the global planner (2 Hz) and the local
controller (every period) at their own rates and judges the outcome with Nav2's goal
checker (xy 0.2 m latched, yaw 0.3 rad) and progress checker (0.5 m within 10 s), plus a stall watchdog that also covers the
rotate-to-goal phase (the robot must move 2 cm or turn 0.05 rad within the same 10 s).

Outcomes: ``succeeded`` (goal reached; escort/follow never end by themselves: they track
until cancelled, ``at_goal`` says whether the robot is in position), ``failed`` (no path
for ``planning_patience`` seconds, no progress, a stall, or the controller reported STUCK),
``cancelled`` (``cancel()`` or a newer goal preempted it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from plansys.skills.navigation.global_planner import PlanningError
from plansys.skills.navigation.goal_updater import ACTIVITY_OF_MODE, MODES, GoalUpdater
from plansys.skills.navigation.requests import MIN_INTIMATE_RADIUS

STATUSES = ("active", "succeeded", "failed", "cancelled")
STALL_DISTANCE = 0.02  # m: the stall watchdog's "moved" ...
STALL_ANGLE = 0.05  # rad: ... and "turned" thresholds (over movement_time_allowance)

# Nav2's recovery behaviours as the study ran them (bt_navigator's default tree
# navigate_w_replanning_and_recovery.xml and the study's recoveries_server parameters):
# a failed FollowPath is retried once (after clearing the local costmap); when it fails
# again the robot spins 1.57 rad, waits 5 s and backs up 0.15 m, and the navigation starts
# over, at most 6 times.
RECOVERY_RETRIES = 6
SPIN_ANGLE = 1.57  # rad (Spin's spin_dist)
SPIN_SPEED = 1.0  # rad/s (recoveries_server max_rotational_vel)
WAIT_S = 5.0
BACKUP_DISTANCE = 0.15  # m (BackUp's backup_dist)
BACKUP_SPEED = 0.025  # m/s (BackUp's backup_speed)


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class NavHandle:
    """One navigation request as the mission layer sees it."""

    def __init__(self, skill: NavigationSkill, kind: str, target: Any, mode: str | None, t: float) -> None:
        self._skill = skill
        self.kind = kind  # "pose" | "person"
        self.target = target  # (x, y, yaw) or a person id
        self.mode = mode
        self.status = "active"
        self.progress = 0.0
        self.message = ""
        self.goal: tuple[float, float, float] | None = target if kind == "pose" else None
        self.at_goal = False
        self.start_time = t
        self.end_time: float | None = None
        self._callbacks: list[Callable[[NavHandle], None]] = []

    @property
    def done(self) -> bool:
        return self.status != "active"

    def cancel(self) -> None:
        """Stop this navigation (no-op when it already ended)."""
        if not self.done:
            self._skill._finish(self, "cancelled", "cancelled by the caller")

    def on_done(self, fn: Callable[[NavHandle], None]) -> None:
        """Call ``fn(handle)`` once when the navigation ends (at once if it already has)."""
        if self.done:
            fn(self)
        else:
            self._callbacks.append(fn)

    def __repr__(self) -> str:
        return f"NavHandle({self.kind} {self.target!r}, {self.status}, progress={self.progress:.2f}, {self.message!r})"


class NavigationSkill:
    """Navigation for the embedded world; constructed as ``NavigationSkill(simulation)``.

    ``world`` is a :class:`~plansys.skills.navigation.simulation.Simulation` (typed ``Any``:
    the simulation builds its skill, so this module must not import it back).

    Constructing one attaches it to the simulation (``sim.navigation``), replacing the
    default instance the simulation creates for itself.
    """

    name = "navigation"

    def __init__(
        self,
        world: Any,
        xy_goal_tolerance: float = 0.2,
        yaw_goal_tolerance: float = 0.3,
        required_movement_radius: float = 0.5,
        movement_time_allowance: float = 10.0,
        planning_patience: float = 1.0,
        planner_rate: float | None = None,
        goal_rate: float | None = None,
        recoveries: bool = False,
    ) -> None:
        if world is None:
            from plansys.errors import ConfigError

            raise ConfigError("the navigation skill needs the embedded world (a navigation Simulation)")
        self.sim = world
        self.xy_goal_tolerance = xy_goal_tolerance
        self.yaw_goal_tolerance = yaw_goal_tolerance
        self.required_movement_radius = required_movement_radius
        self.movement_time_allowance = movement_time_allowance
        self.planning_patience = planning_patience
        self.recoveries = recoveries
        self.recovery_log: list[tuple[float, str]] = []  # (sim time, what) of every recovery step
        # times the controller made no progress: the only moment ``recoveries`` is read, so a
        # run with none here would be the same run with recoveries on
        self.controller_failures = 0
        self.planner_period = 1.0 / (planner_rate or world.planner_rate)
        self.goal_period = 1.0 / (goal_rate or world.goal_rate)
        self.goal_updater = GoalUpdater(robot_radius=world.world.robot.radius)
        self.handle: NavHandle | None = None
        self.path = None  # (N, 2) world xy of the current global plan
        self.history: list[NavHandle] = []
        self._reset_state()
        old = getattr(world, "navigation", None)
        if old is not None and old is not self and old.handle is not None:
            old.handle.cancel()
        world.navigation = self

    # -- mission-layer API ---------------------------------------------------------------
    def navigate_to_pose(self, x: float, y: float, yaw: float) -> NavHandle:
        """Drive to (x, y, yaw) in world metres/radians; preempts any active navigation."""
        return self._start(
            NavHandle(self, "pose", (float(x), float(y), _wrap(float(yaw))), None, self.sim.time)
        )

    def navigate_to_person(self, person_id: str, mode: str = "approach") -> NavHandle:
        """Go to the interaction pose of a person (in front / beside / behind them).

        Sets the person's activity to the mode's proxemic shape (approaching, escorting,
        following), which opens the cooperation wedge the goal updater aims into; the
        activity stays until changed (the robot remains in the interaction).
        """
        from plansys.errors import check_choice

        check_choice("navigation mode", mode, MODES)
        person = self.sim.world.person(person_id)
        person.activity = ACTIVITY_OF_MODE[mode]
        self.sim.refresh_costmap()
        return self._start(NavHandle(self, "person", person_id, mode, self.sim.time))

    def set_intimate_radius(self, person_id: str, radius: float) -> float:
        """Set a person's intimate radius; costmap and goal follow at once."""
        if not radius > 0:
            from plansys.errors import ConfigError

            raise ConfigError(f"intimate radius must be positive, got {radius}")
        self.sim.world.person(person_id).intimate_radius = float(radius)
        self.sim.refresh_costmap()
        self._next_goal = self.sim.time  # goal updater runs on the next control cycle
        return float(radius)

    def adjust_intimate_radius(self, person_id: str, delta: float) -> float:
        """Grow (+0.2 m on "move away") or shrink (-0.1 m on "get close") the radius; returns it."""
        person = self.sim.world.person(person_id)
        return self.set_intimate_radius(
            person_id, max(person.intimate_radius + float(delta), MIN_INTIMATE_RADIUS)
        )

    def intimate_radius(self, person_id: str) -> float:
        return self.sim.world.person(person_id).intimate_radius

    def cancel(self) -> None:
        """Cancel the active navigation, if any."""
        if self.handle is not None:
            self.handle.cancel()

    def abort(self, message: str) -> None:
        """End the active navigation as failed with ``message`` (e.g. the simulation saw a collision)."""
        if self.handle is not None:
            self._finish(self.handle, "failed", message)

    @property
    def active(self) -> bool:
        return self.handle is not None

    # plugin hooks (Simulation.step drives everything; nothing to do per mission tick)
    def step(self, now: float) -> None:
        """Nothing: the simulation's ``step()`` runs the skill at its control rate."""

    def close(self) -> None:
        self.cancel()

    # -- internals -----------------------------------------------------------------------
    def _reset_state(self) -> None:
        self.path = None
        self._path_len0: float | None = None
        self._next_plan = -math.inf
        self._next_goal = -math.inf
        self._plan_fail_since: float | None = None
        self._xy_latched = False
        self._anchor: tuple[float, float] | None = None
        self._anchor_t = 0.0
        self._still: tuple[float, float, float] | None = None  # stall watchdog anchor pose
        self._still_t = 0.0
        self._last_cmd = (0.0, 0.0)
        self._recovery: list[list] = []  # pending recovery steps: [kind, amount, progress, start]
        self._recovery_rounds = 0
        self._follow_retried = False
        self.goal_updater.reset()

    def _start(self, handle: NavHandle) -> NavHandle:
        if self.handle is not None:
            self._finish(self.handle, "cancelled", "preempted by a new navigation goal")
        self._reset_state()
        reset = getattr(self.sim.controller, "reset", None)
        if reset is not None:
            reset()
        self.handle = handle
        self.history.append(handle)
        return handle

    def _finish(self, handle: NavHandle, status: str, message: str) -> None:
        handle.status = status
        handle.message = message
        handle.end_time = self.sim.time
        if status == "succeeded":
            handle.progress = 1.0
        if handle is self.handle:
            self.handle = None
            self.path = None
            self.sim.send_command(0.0, 0.0)
        callbacks, handle._callbacks = handle._callbacks, []
        for fn in callbacks:
            fn(handle)

    def _set_goal(self, handle: NavHandle, goal: tuple[float, float, float]) -> None:
        old = handle.goal
        handle.goal = goal
        if (
            old is None
            or math.hypot(goal[0] - old[0], goal[1] - old[1]) > self.xy_goal_tolerance
            or abs(_wrap(goal[2] - old[2])) > self.yaw_goal_tolerance
        ):
            self._xy_latched = False
        if old is None:
            self._next_plan = self.sim.time  # first goal: plan now

    def _update_goal(self, handle: NavHandle, t: float) -> None:
        person = self.sim.world.person(handle.target)
        x, y, yaw = self.sim.observed_person(handle.target)  # where the stack sees them
        choice = self.goal_updater.update(self.sim.costmap, x, y, yaw, person.intimate_radius, handle.mode)
        if choice is not None:
            self._set_goal(handle, choice.pose)

    def _plan(self, handle: NavHandle, t: float) -> None:
        x, y, _yaw = self.sim.estimated_pose()
        try:
            planned = self.sim.planner.plan(
                self.sim.costmap, (x, y), handle.goal[:2], version=self.sim.layers.version
            )
        except PlanningError as err:
            # keep the previous path (if any) and retry at the planner rate; give up after
            # ``planning_patience`` seconds of consecutive failures
            if self._plan_fail_since is None:
                self._plan_fail_since = t
            if t - self._plan_fail_since >= self.planning_patience - 1e-9:
                self._finish(handle, "failed", f"global planner: {err}")
            else:
                handle.message = f"global planner: {err}"
            return
        self._plan_fail_since = None
        self.path = planned.points
        length = _path_length(planned.points)
        if self._path_len0 is None or self._path_len0 <= 0:
            self._path_len0 = max(length, 1e-9)
        handle.progress = max(0.0, min(1.0, 1.0 - length / self._path_len0))
        handle.message = ""

    def _control(self, t: float) -> tuple[float, float]:
        """One control period: checks, goal updater and planner when due, then the controller."""
        handle = self.handle
        if handle is None:
            return 0.0, 0.0
        eps = 1e-9
        if handle.kind == "person" and t + eps >= self._next_goal:
            self._next_goal = _advance(self._next_goal, self.goal_period, t)
            self._update_goal(handle, t)
        if handle.goal is None:
            if t - handle.start_time >= self.planning_patience:
                self._finish(
                    handle, "failed", f"no reachable interaction pose around person {handle.target!r}"
                )
            return 0.0, 0.0
        if self._recovery:
            return self._recover(t)
        pose = self.sim.estimated_pose()  # the stack's belief (the true pose unless localisation is noisy)
        rx, ry, ryaw = pose
        gx, gy, gyaw = handle.goal
        if not self._xy_latched and math.hypot(rx - gx, ry - gy) <= self.xy_goal_tolerance:
            self._xy_latched = True
        at_goal = self._xy_latched and abs(_wrap(ryaw - gyaw)) <= self.yaw_goal_tolerance
        handle.at_goal = at_goal
        if at_goal:
            if handle.kind == "pose" or handle.mode == "approach":
                self._finish(handle, "succeeded", "goal reached")
                return 0.0, 0.0
            self._anchor = None  # holding position beside/behind a person is not "no progress"
            self._still = None
            return 0.0, 0.0
        if t + eps >= self._next_plan:
            self._next_plan = _advance(self._next_plan, self.planner_period, t)
            self._plan(handle, t)
            if handle.done:
                return 0.0, 0.0
        if self.path is None:
            return 0.0, 0.0
        # progress checker (Nav2 SimpleProgressChecker), not while turning on the goal spot
        if (
            self._anchor is None
            or math.hypot(rx - self._anchor[0], ry - self._anchor[1]) > self.required_movement_radius
        ):
            self._anchor, self._anchor_t = (rx, ry), t
        elif not self._xy_latched and t - self._anchor_t > self.movement_time_allowance:
            return self._controller_failed(
                handle,
                f"no progress: moved less than {self.required_movement_radius} m in {self.movement_time_allowance} s",
            )
        # stall watchdog, in every phase (the progress checker above is off while rotating
        # to the goal yaw): a robot that neither moves nor turns, e.g. because the
        # controller keeps commanding (0, 0), must end the navigation, never hang it
        if (
            self._still is None
            or math.hypot(rx - self._still[0], ry - self._still[1]) > STALL_DISTANCE
            or abs(_wrap(ryaw - self._still[2])) > STALL_ANGLE
        ):
            self._still, self._still_t = pose, t
        elif t - self._still_t > self.movement_time_allowance:
            phase = "rotating to the goal yaw" if self._xy_latched else "driving to the goal"
            v0, w0 = self._last_cmd
            return self._controller_failed(
                handle,
                f"stalled while {phase}: the robot neither moved {STALL_DISTANCE} m nor turned {STALL_ANGLE} rad"
                f" in {self.movement_time_allowance} s (last command v={v0:.3f} m/s, w={w0:.3f} rad/s,"
                f" yaw error {abs(_wrap(ryaw - gyaw)):.2f} rad)",
            )
        ctrl = self.sim.controller
        v, w = ctrl.compute_velocity(
            pose=pose,
            velocity=self.sim.estimated_velocity(),
            path=self.path,
            goal=handle.goal,
            costmap=self.sim.costmap,
            dt=self.sim.dt,
        )
        status = getattr(getattr(ctrl, "last_status", None), "value", None)
        if status == "stuck":
            return self._controller_failed(handle, f"local controller {getattr(ctrl, 'name', '')} is stuck")
        self._last_cmd = (float(v), float(w))
        return float(v), float(w)

    # -- Nav2's recovery behaviours ---------------------------------------------------------
    def _controller_failed(self, handle: NavHandle, message: str) -> tuple[float, float]:
        """The controller made no progress: fail, or (``recoveries``) recover as Nav2 does."""
        self.controller_failures += 1
        if not self.recoveries or self._recovery_rounds >= RECOVERY_RETRIES:
            rounds = f" (after {self._recovery_rounds} recoveries)" if self.recoveries else ""
            self._finish(handle, "failed", message + rounds)
            return 0.0, 0.0
        t = self.sim.time
        if not self._follow_retried:  # FollowPath's own RecoveryNode: clear the local costmap, retry
            self._follow_retried = True
            self.recovery_log.append((t, "retry"))
        else:
            self._follow_retried = False
            self._recovery_rounds += 1
            self._recovery = [["spin", SPIN_ANGLE, 0.0, None], ["wait", WAIT_S, 0.0, None]]
            self._recovery.append(["backup", BACKUP_DISTANCE, 0.0, None])
            self.recovery_log.append((t, "recovery"))
        handle.message = f"recovering: {message}"
        self._restart_follow(t)
        return 0.0, 0.0

    def _restart_follow(self, t: float) -> None:
        """A new FollowPath: progress checker, goal checker latch and controller start afresh."""
        self._anchor = None
        self._still = None
        self._xy_latched = False
        self._next_plan = t
        reset = getattr(self.sim.controller, "reset", None)
        if reset is not None:
            reset()

    def _recover(self, t: float) -> tuple[float, float]:
        """One control period of the current recovery step (spin, wait, back up)."""
        step = self._recovery[0]
        kind, amount, done, start = step
        r = self.sim.world.robot
        x, y, yaw = self.sim.estimated_pose()
        if kind == "spin":
            if start is not None:
                done += abs(_wrap(yaw - start))
            step[3] = yaw
            cmd = (0.0, SPIN_SPEED)
        elif kind == "wait":
            if start is None:
                step[3] = t
            done = t - step[3]
            cmd = (0.0, 0.0)
        else:  # back up: the base takes a reverse command (Nav2's BackUp drives the base directly)
            if start is None:
                step[3] = (x, y, r.limits)
                r.limits = replace(r.limits, min_vel_x=min(r.limits.min_vel_x, -BACKUP_SPEED))
            done = math.hypot(x - step[3][0], y - step[3][1])
            cmd = (-BACKUP_SPEED, 0.0)
        step[2] = done
        if done + 1e-9 < amount:
            return cmd
        self._recovery.pop(0)
        if kind == "backup":
            r.limits = step[3][2]
        if not self._recovery:
            self._restart_follow(t)
        return 0.0, 0.0


def _advance(due: float, period: float, now: float) -> float:
    """Next due time of a periodic task that just ran at ``now`` (no bursts to catch up)."""
    due += period
    return due if due > now + 1e-9 else now + period


def _path_length(points) -> float:
    if points is None or len(points) < 2:
        return 0.0
    d = points[1:] - points[:-1]
    return float(((d**2).sum(axis=1) ** 0.5).sum())
