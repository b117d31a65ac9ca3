"""A differential-drive base: velocity commands in, pose out, limits enforced.

Why limits live here and not only in the controllers: a controller may ask for anything;
the base, like a real motor driver, clamps the command to the velocity limits and ramps
towards it within the acceleration limits at the control rate. The base also records when
it first received a non-zero command (wall clock ``time.perf_counter()`` and sim time):
the mission layer measures its reaction time with it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

ROBOT_RADIUS = 0.22


@dataclass(slots=True)
class Limits:
    """Velocity and acceleration limits of the differential-drive base (SI units, symmetric
    in theta; defaults: the study's DWB configuration). The one definition: the base
    enforces them and both controllers plan within them (``ctrl.limits``)."""

    max_vel_x: float = 0.3
    min_vel_x: float = 0.0
    max_vel_theta: float = 1.5
    acc_lim_x: float = 3.0
    acc_lim_theta: float = 4.0


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


@dataclass(slots=True)
class DiffDriveRobot:
    """Unicycle kinematics integrated with the exact arc for one control period."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    radius: float = ROBOT_RADIUS
    limits: Limits = field(default_factory=Limits)
    v: float = 0.0
    w: float = 0.0
    cmd_v: float = 0.0
    cmd_w: float = 0.0
    first_cmd_wall: float | None = None  # time.perf_counter() of the first non-zero command
    first_cmd_sim: float | None = None

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.yaw)

    @property
    def velocity(self) -> tuple[float, float]:
        return (self.v, self.w)

    def command(self, v: float, w: float, sim_time: float | None = None) -> None:
        """Receive a velocity command (held until the next one)."""
        if self.first_cmd_wall is None and (v != 0.0 or w != 0.0):
            self.first_cmd_wall = time.perf_counter()
            self.first_cmd_sim = sim_time
        self.cmd_v, self.cmd_w = float(v), float(w)

    def reset_first_command(self) -> None:
        """Arm the first-command recorder again (one reaction-time measurement per mission)."""
        self.first_cmd_wall = None
        self.first_cmd_sim = None

    def step(self, dt: float) -> None:
        """Ramp the velocity towards the command within the limits, then move along the arc."""
        lim = self.limits
        target_v = _clamp(self.cmd_v, min(lim.min_vel_x, 0.0), lim.max_vel_x)
        target_w = _clamp(self.cmd_w, -lim.max_vel_theta, lim.max_vel_theta)
        dv = lim.acc_lim_x * dt
        dw = lim.acc_lim_theta * dt
        self.v = _clamp(target_v, self.v - dv, self.v + dv)
        self.w = _clamp(target_w, self.w - dw, self.w + dw)
        v, w = self.v, self.w
        if abs(w) < 1e-9:
            self.x += v * dt * math.cos(self.yaw)
            self.y += v * dt * math.sin(self.yaw)
        else:
            r = v / w
            new_yaw = self.yaw + w * dt
            self.x += r * (math.sin(new_yaw) - math.sin(self.yaw))
            self.y -= r * (math.cos(new_yaw) - math.cos(self.yaw))
            self.yaw = new_yaw
        self.yaw = math.atan2(math.sin(self.yaw), math.cos(self.yaw))
