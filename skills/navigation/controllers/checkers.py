"""Goal and progress checkers shared by both local controllers.

Why they live beside the controllers rather than in the skill: Nav2 splits them into
plugins of the controller server, but here the controller itself must know when to stop
translating and start rotating in place (RotateToGoal for DWB, the final alignment for
TEB), and the skill's progress monitor only needs a status it can read
(``ctrl.last_status``). Both classes are tiny, stateful and allocation-free, because they
run every control cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


def angle_diff(a: float, b: float) -> float:
    """Signed smallest difference ``a - b`` wrapped to (-pi, pi]."""
    d = (a - b) % (2.0 * math.pi)
    if d > math.pi:
        d -= 2.0 * math.pi
    return d


@dataclass(slots=True)
class GoalChecker:
    """Nav2's SimpleGoalChecker idea: xy first, then yaw, with the xy part latched.

    Latching matters: while the robot turns in place at the goal its centre drifts a few
    millimetres; without the latch it would bounce between "rotate" and "drive" at the
    tolerance boundary.
    """

    xy_goal_tolerance: float = 0.2
    yaw_goal_tolerance: float = 0.3
    xy_reached: bool = False

    def reset(self) -> None:
        self.xy_reached = False

    def xy_ok(self, pose: tuple[float, float, float], goal: tuple[float, float, float]) -> bool:
        """True once the robot centre has come within the xy tolerance (then latched)."""
        if not self.xy_reached:
            if math.hypot(pose[0] - goal[0], pose[1] - goal[1]) <= self.xy_goal_tolerance:
                self.xy_reached = True
        return self.xy_reached

    def yaw_ok(self, pose: tuple[float, float, float], goal: tuple[float, float, float]) -> bool:
        return abs(angle_diff(pose[2], goal[2])) <= self.yaw_goal_tolerance

    def reached(self, pose: tuple[float, float, float], goal: tuple[float, float, float]) -> bool:
        """Both tolerances met (xy via the latch)."""
        return self.xy_ok(pose, goal) and self.yaw_ok(pose, goal)


@dataclass(slots=True)
class ProgressChecker:
    """Nav2's SimpleProgressChecker: the robot must leave a disc within a time allowance.

    Each time the robot is farther than ``required_movement_radius`` from the last
    checkpoint, the checkpoint moves to the robot; if ``movement_time_allowance`` seconds
    of controller time pass without that, the controller reports "stuck". Time is the sum
    of the ``dt`` values the caller passes, so simulated trials are judged in simulated
    time (deterministic, independent of wall-clock speed).
    """

    required_movement_radius: float = 0.5
    movement_time_allowance: float = 10.0
    _anchor: tuple[float, float] | None = field(default=None)
    _elapsed: float = 0.0

    def reset(self) -> None:
        self._anchor = None
        self._elapsed = 0.0

    def update(self, x: float, y: float, dt: float) -> bool:
        """Record one cycle; return True when the robot made no progress for too long."""
        if self._anchor is None:
            self._anchor = (x, y)
            self._elapsed = 0.0
            return False
        if math.hypot(x - self._anchor[0], y - self._anchor[1]) > self.required_movement_radius:
            self._anchor = (x, y)
            self._elapsed = 0.0
            return False
        self._elapsed += dt
        return self._elapsed > self.movement_time_allowance
