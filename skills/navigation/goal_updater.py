"""The interaction pose for a person: in front (approach), beside (escort) or behind (follow).

Why candidates: the robot should stop as close as is comfortable, i.e. just outside the
person's intimate zone plus its own radius, but only where the costmap says it is
comfortable; otherwise step back. Candidates at distance d along the mode's direction:
I + R, I + 2R, P (intimate radius, robot radius 0.22, personal radius 1.2), i.e. 0.67,
0.89, 1.20 m with the default radii; the first whose cost is < 20 wins.

Which costmap we check (the task's open question): the *full* costmap, including the
person's own social cost, as the authors do. That is what makes the first candidate
usable at all: navigating to a person switches their activity to the matching one
(approaching, escorting, following), whose cooperation wedge is cut out of the personal
zone exactly in the direction of the candidates, so 0.67 m in front is free (cost 0)
unless a wall's inflation or another person's zone is there. With the person's "default"
shape (no wedge) the same check would reject 0.67 m (cost 84) and 0.89 m (36) and pick
1.20 m, which is how the check keeps the robot out of zones that were *not* opened for it.
Checking a costmap without the person would make the wedge meaningless and put the robot
in the personal zone whatever the activity; we do not do that.

When no candidate is below the threshold we return the cheapest non-lethal one flagged
``comfortable=False`` (the skill still goes there: better an uncomfortable pose than no
interaction); if all are inscribed/lethal/off-map there is no pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from plansys.skills.navigation.grid import INSCRIBED, Costmap2D

MODES = ("approach", "escort", "follow")
ACTIVITY_OF_MODE = {"approach": "approaching", "escort": "escorting", "follow": "following"}
COMFORT_THRESHOLD = 20


@dataclass(frozen=True, slots=True)
class Candidate:
    pose: tuple[float, float, float]
    distance: float
    cost: int


@dataclass(frozen=True, slots=True)
class GoalChoice:
    pose: tuple[float, float, float]
    cost: int
    index: int  # which candidate won (0-based, in the order tried)
    comfortable: bool


def candidate_distances(
    intimate_radius: float, robot_radius: float = 0.22, personal_radius: float = 1.2
) -> tuple[float, ...]:
    """I + R, I + 2R, P: the distances tried, in order."""
    return (intimate_radius + robot_radius, intimate_radius + 2.0 * robot_radius, personal_radius)


def candidates(
    x: float,
    y: float,
    yaw: float,
    intimate_radius: float,
    mode: str = "approach",
    robot_radius: float = 0.22,
    personal_radius: float = 1.2,
) -> list[tuple[tuple[float, float, float], float]]:
    """Candidate poses (pose, distance) in the order tried.

    approach: in front, facing the person (yaw - pi); follow: behind, facing the same way
    as the person; escort: beside (left, then right at each distance), facing the same way.
    """
    from plansys.errors import check_choice

    check_choice("navigation mode", mode, MODES)
    out = []
    for d in candidate_distances(intimate_radius, robot_radius, personal_radius):
        if mode == "approach":
            dirs, facing = (yaw,), yaw - math.pi
        elif mode == "follow":
            dirs, facing = (yaw + math.pi,), yaw
        else:
            dirs, facing = (yaw + math.pi / 2, yaw - math.pi / 2), yaw
        facing = math.atan2(math.sin(facing), math.cos(facing))
        for a in dirs:
            out.append(((x + d * math.cos(a), y + d * math.sin(a), facing), d))
    return out


def choose_goal(
    costmap: Costmap2D,
    x: float,
    y: float,
    yaw: float,
    intimate_radius: float,
    mode: str = "approach",
    robot_radius: float = 0.22,
    personal_radius: float = 1.2,
    threshold: int = COMFORT_THRESHOLD,
) -> GoalChoice | None:
    """First candidate with cost < ``threshold``; else the cheapest passable; else None."""
    best: GoalChoice | None = None
    for i, (pose, _d) in enumerate(
        candidates(x, y, yaw, intimate_radius, mode, robot_radius, personal_radius)
    ):
        cost = int(costmap.cost_at(pose[0], pose[1]))
        if cost < threshold:
            return GoalChoice(pose, cost, i, True)
        if cost < INSCRIBED and (best is None or cost < best.cost):
            best = GoalChoice(pose, cost, i, False)
    return best


class GoalUpdater:
    """Re-chooses the goal at its own rate; keeps the previous goal when nothing changed."""

    def __init__(
        self,
        robot_radius: float = 0.22,
        personal_radius: float = 1.2,
        threshold: int = COMFORT_THRESHOLD,
        min_change: float = 0.02,
    ) -> None:
        self.robot_radius = robot_radius
        self.personal_radius = personal_radius
        self.threshold = threshold
        self.min_change = min_change  # m / rad; smaller changes keep the old goal (no replan churn)
        self.last: GoalChoice | None = None

    def reset(self) -> None:
        self.last = None

    def update(
        self, costmap: Costmap2D, x: float, y: float, yaw: float, intimate_radius: float, mode: str
    ) -> GoalChoice | None:
        choice = choose_goal(
            costmap, x, y, yaw, intimate_radius, mode, self.robot_radius, self.personal_radius, self.threshold
        )
        if choice is None:
            return self.last
        if self.last is not None:
            (ox, oy, oyaw), (nx, ny, nyaw) = self.last.pose, choice.pose
            dyaw = abs(math.atan2(math.sin(nyaw - oyaw), math.cos(nyaw - oyaw)))
            if math.hypot(nx - ox, ny - oy) < self.min_change and dyaw < self.min_change:
                return self.last
        self.last = choice
        return choice
