"""The study's embedded world driven from outside: velocity commands in, state out.

Why separate from the ROS 2 node: what the simulator *does* (obey commands within the
base's limits, stop the base when commands stop, cast the laser, accept activity changes
for its people, count whether it kept up) is plain Python and testable without DDS; the
node (:mod:`plansys.ros2.sim_node`) only turns it into messages and a real-time loop.

The world is a navigation :class:`~plansys.skills.navigation.simulation.Simulation` with no
navigation goal, so ``step()`` moves the people, the base (the last command, clamped and
ramped by ``DiffDriveRobot``) and stops the base at a contact, exactly as in-process.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

from plansys.errors import ConfigError

COMMAND_TIMEOUT = 0.5  # s of sim time without /cmd_vel before the base stops (like a motor driver)
# m/s the base reverses at most, whichever controller drives it: teb_local_planner's
# max_vel_x_backwards as the study ran it (a controller's own limits are its business, not the base's)
MAX_REVERSE = 0.2
MAX_INTIMATE_RADIUS = 5.0  # m: an activity request asking for more is refused


@dataclass(slots=True)
class KeepUp:
    """How well the loop kept its schedule and the controller its rate."""

    steps: int = 0
    late_steps: int = 0  # steps that started a whole period or more behind schedule
    max_lag_s: float = 0.0
    slipped_s: float = 0.0  # wall seconds the schedule slipped at those steps
    commands: int = 0  # /cmd_vel messages accepted
    rejected_commands: int = 0  # not finite: ignored
    clipped_commands: int = 0  # outside the base's velocity limits: obeyed up to the limit
    driven_steps: int = 0  # steps with a non-zero command in force
    stale_steps: int = 0  # ... of which no fresh command arrived during the step
    timeouts: int = 0  # times the command timeout stopped the base
    activity_requests: int = 0  # set_people_activity requests taken
    rejected_requests: int = 0  # ... and refused
    activity_log: list = field(default_factory=list)  # (sim time, person, activity, radius) taken
    first_command_monotonic: float | None = None  # time.monotonic() of the first non-zero command
    scan_cpu_s: float = 0.0  # thread CPU time of the scans (ray cast, message, publish)


class DrivenWorld:
    """One Simulation of the study's scene stepped under external velocity commands.

    ``controller`` picks the base's limits (the study's DWB or TEB configuration);
    ``person_yaw`` the person's heading; ``command_timeout`` (sim seconds) stops the base
    when commands stop; ``max_reverse`` (m/s, >= 0) the base's reverse speed limit, for
    every controller: the in-process trial's base takes TEB's reversing (the study's
    ``max_vel_x_backwards``) and Nav2's BackUp, so this one must too; ``laser``: a
    :class:`~plansys.skills.navigation.laser.LaserModel`.
    """

    def __init__(
        self,
        controller: str = "dwb",
        person_yaw: float = math.pi,
        seed: int = 0,
        dt: float = 0.1,
        command_timeout: float = COMMAND_TIMEOUT,
        laser: Any = None,
        max_reverse: float = MAX_REVERSE,
    ) -> None:
        from plansys.skills.navigation.laser import Laser
        from plansys.skills.navigation.simulation import Simulation, default_people

        if not (math.isfinite(command_timeout) and command_timeout > 0):
            raise ConfigError(f"command timeout must be a positive number of seconds, got {command_timeout}")
        if not (math.isfinite(max_reverse) and max_reverse >= 0):
            raise ConfigError(f"the base's reverse speed must be a number >= 0 m/s, got {max_reverse}")
        self.sim = Simulation(controller, people=default_people(person_yaw), seed=seed, dt=dt)
        self.sim.world.robot.limits = replace(self.sim.world.robot.limits, min_vel_x=-float(max_reverse))
        self.dt = self.sim.dt
        self.command_timeout = float(command_timeout)
        self.laser = Laser.of_world(self.sim.world, laser)
        self.keep_up = KeepUp()
        self._last_command_t: float | None = None
        self._fresh = False
        self.sim.start_recording()  # ground truth of the run (d_t, d_min, collisions)

    # -- state ------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.sim.time

    @property
    def robot(self) -> Any:
        return self.sim.world.robot

    @property
    def people(self) -> list:
        return self.sim.world.people

    # -- inputs (network input: checked, bad values refused) ---------------------------
    def command(self, v: float, w: float) -> bool:
        """A velocity command (m/s, rad/s) held until the next one or the timeout; False
        (and ignored) unless both are finite."""
        if not (isinstance(v, float) and isinstance(w, float) and math.isfinite(v) and math.isfinite(w)):
            self.keep_up.rejected_commands += 1
            return False
        k = self.keep_up
        k.commands += 1
        lim = self.robot.limits
        if not (lim.min_vel_x - 1e-9 <= v <= lim.max_vel_x + 1e-9 and abs(w) <= lim.max_vel_theta + 1e-9):
            k.clipped_commands += 1
        if k.first_command_monotonic is None and (v != 0.0 or w != 0.0):
            k.first_command_monotonic = time.monotonic()
        self.robot.command(v, w, self.time)
        self._last_command_t = self.time
        self._fresh = True
        return True

    def set_activity(self, person_id: str, activity: str | None, intimate_radius: float | None) -> str | None:
        """Change a person's activity and/or intimate radius; returns None, or why the
        request was refused (unknown person or activity, radius not in (0, 5] m)."""
        why = self._set_activity(person_id, activity, intimate_radius)
        if why is None:
            self.keep_up.activity_requests += 1
            if len(self.keep_up.activity_log) < 100:
                self.keep_up.activity_log.append((self.time, str(person_id), activity, intimate_radius))
        else:
            self.keep_up.rejected_requests += 1
        return why

    def _set_activity(
        self, person_id: str, activity: str | None, intimate_radius: float | None
    ) -> str | None:
        from plansys.skills.navigation.proxemics import ACTIVITIES

        try:
            person = self.sim.world.person(str(person_id))
        except ConfigError as exc:
            return exc.message
        if activity is not None and activity not in ACTIVITIES:
            return f"unknown activity {activity!r} (known: {', '.join(ACTIVITIES)})"
        if intimate_radius is not None and not (
            isinstance(intimate_radius, (int, float))
            and math.isfinite(intimate_radius)
            and 0 < intimate_radius <= MAX_INTIMATE_RADIUS
        ):
            return f"intimate radius must be in (0, {MAX_INTIMATE_RADIUS}] m, got {intimate_radius!r}"
        if activity is not None:
            person.activity = activity
        if intimate_radius is not None:
            person.intimate_radius = float(intimate_radius)
        self.sim.refresh_costmap()
        return None

    # -- stepping ---------------------------------------------------------------------
    def step(self) -> None:
        """One period: the command timeout, then the world (people, base, contacts)."""
        k = self.keep_up
        r = self.robot
        driven = r.cmd_v != 0.0 or r.cmd_w != 0.0
        if driven:
            k.driven_steps += 1
            if not self._fresh:
                k.stale_steps += 1
            if (
                self._last_command_t is not None
                and self.time - self._last_command_t >= self.command_timeout - 1e-9
            ):
                r.command(0.0, 0.0, self.time)
                k.timeouts += 1
        self._fresh = False
        self.sim.step()
        k.steps += 1

    def scan(self) -> Any:
        """The laser's ranges from the robot's pose now (people are discs of their body radius)."""
        return self.laser.cast(self.robot.pose, [(p.x, p.y, p.body_radius) for p in self.people])

    def ground_truth(self) -> dict:
        """What the world itself saw since the start (10 Hz samples): distance travelled,
        closest robot-person distance, collisions (the study's metric code)."""
        m = self.sim.metrics(False)
        return {"d_t": m.d_t, "d_min": m.d_min, "collisions": m.collisions}
