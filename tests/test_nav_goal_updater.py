"""The goal updater: interaction poses in front / beside / behind a person."""

import math

import numpy as np
import pytest

from plansys.skills.navigation.costmap import LayeredCostmap
from plansys.skills.navigation.goal_updater import GoalUpdater, candidate_distances, candidates, choose_goal
from plansys.skills.navigation.map_io import OccupancyMap
from plansys.skills.navigation.proxemics import PersonZone, zone_params


def open_room():
    grid = np.zeros((120, 120), dtype=np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 100
    return LayeredCostmap(OccupancyMap(grid, 0.05, 0.0, 0.0))


def test_candidate_distances_are_i_plus_r_i_plus_2r_and_p():
    assert candidate_distances(0.45) == (pytest.approx(0.67), pytest.approx(0.89), 1.2)
    assert candidate_distances(0.65)[0] == pytest.approx(0.87)  # after one "move away"


def test_approach_candidates_are_in_front_facing_the_person():
    (pose, d), *_ = candidates(1.0, 1.0, math.pi / 2, 0.45, "approach")
    assert pose[0] == pytest.approx(1.0) and pose[1] == pytest.approx(1.67)
    assert pose[2] == pytest.approx(-math.pi / 2)  # person yaw - pi


def test_follow_is_behind_and_escort_beside():
    (pose, _), *_ = candidates(0.0, 0.0, 0.0, 0.45, "follow")
    assert pose == (pytest.approx(-0.67), pytest.approx(0.0), pytest.approx(0.0))
    left, right = candidates(0.0, 0.0, 0.0, 0.45, "escort")[:2]
    assert left[0][:2] == (pytest.approx(0.0), pytest.approx(0.67))
    assert right[0][:2] == (pytest.approx(0.0), pytest.approx(-0.67))


def test_the_wedge_makes_the_first_candidate_usable():
    layers = open_room()
    layers.update([PersonZone(3.0, 3.0, 0.3, zone_params("approaching"))])
    choice = choose_goal(layers.costmap, 3.0, 3.0, 0.3, 0.45, "approach")
    assert choice.index == 0 and choice.cost == 0 and choice.comfortable


def test_without_a_wedge_the_robot_keeps_its_distance():
    layers = open_room()
    layers.update([PersonZone(3.0, 3.0, 0.3, zone_params("default"))])
    choice = choose_goal(layers.costmap, 3.0, 3.0, 0.3, 0.45, "approach")
    assert choice.index == 2  # 0.67 m costs 84, 0.89 m costs 36: only 1.2 m is below 20
    assert math.hypot(choice.pose[0] - 3.0, choice.pose[1] - 3.0) == pytest.approx(1.2)


def test_wall_inflation_makes_a_pose_uncomfortable_or_impossible():
    layers = open_room()  # east wall cells centred at x = 5.975 m

    def choose(x):
        layers.update([PersonZone(x, 3.0, 0.0, zone_params("approaching"))])  # facing the wall
        return choose_goal(layers.costmap, x, 3.0, 0.0, 0.45, "approach")

    free = choose(4.0)  # 0.67 m ahead is 1.3 m from the wall
    assert (free.index, free.cost, free.comfortable) == (0, 0, True)
    near = choose(4.9)  # 0.67 m ahead is 0.4 m from the wall (inflation), 0.89 m inscribed
    assert near.index == 0 and near.cost > 20 and not near.comfortable
    assert choose(5.5) is None  # every candidate is inscribed, in the wall or off the map


def test_updater_keeps_its_goal_until_the_person_really_moves():
    layers = open_room()
    layers.update([PersonZone(3.0, 3.0, 0.0, zone_params("approaching"))])
    up = GoalUpdater()
    first = up.update(layers.costmap, 3.0, 3.0, 0.0, 0.45, "approach")
    assert up.update(layers.costmap, 3.0, 3.0, 0.001, 0.45, "approach") is first
    layers.update([PersonZone(3.0, 3.0, 1.0, zone_params("approaching"))])
    turned = up.update(layers.costmap, 3.0, 3.0, 1.0, 0.45, "approach")
    assert turned.pose[2] == pytest.approx(1.0 - math.pi)
