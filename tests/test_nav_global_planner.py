"""The global planner: NavFn's cost transform, paths around walls, clean failures, caching."""
import math

import numpy as np
import pytest

from plansys.skills.navigation.costmap import LayeredCostmap
from plansys.skills.navigation.global_planner import GlobalPlanner, PlanningError, navfn_cell_costs
from plansys.skills.navigation.grid import INSCRIBED, Costmap2D
from plansys.skills.navigation.map_io import OccupancyMap
from plansys.skills.navigation.proxemics import PersonZone, zone_params


def walled_room(gap=True):
    """A 6 x 4 m room split by a wall at x = 3 m with (or without) a 1 m gap at the top."""
    grid = np.zeros((80, 120), dtype=np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 100
    grid[:, 60] = 100
    if gap:
        grid[55:75, 60] = 0
    return LayeredCostmap(OccupancyMap(grid, 0.05, 0.0, 0.0))


def test_navfn_cost_transform():
    c = navfn_cell_costs(np.array([0, 100, 252, 253, 254, 255], dtype=np.uint8))
    assert list(c[:3]) == [50.0, 130.0, pytest.approx(251.6)]
    assert all(math.isinf(v) for v in c[3:])


def test_path_goes_around_the_wall_through_the_gap():
    layers = walled_room()
    planned = GlobalPlanner().plan(layers.costmap, (1.0, 1.0), (5.0, 1.0))
    pts = planned.points
    assert tuple(pts[0]) == (1.0, 1.0) and tuple(pts[-1]) == (5.0, 1.0)
    assert pts[:, 1].max() > 2.7  # up through the gap (y 2.75 .. 3.75)
    costs = layers.costmap.cost_at(pts[:, 0], pts[:, 1])
    assert costs.max() < INSCRIBED
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert steps.max() < 0.2  # downsampled, but still dense enough for a local planner


def test_unreachable_and_blocked_goals_fail_cleanly():
    layers = walled_room(gap=False)
    with pytest.raises(PlanningError, match="no path"):
        GlobalPlanner().plan(layers.costmap, (1.0, 1.0), (5.0, 1.0))
    with pytest.raises(PlanningError, match="obstacle"):
        GlobalPlanner().plan(layers.costmap, (1.0, 1.0), (3.0, 1.0))
    with pytest.raises(PlanningError, match="outside"):
        GlobalPlanner().plan(layers.costmap, (1.0, 1.0), (50.0, 1.0))


def test_path_avoids_social_cost_when_a_detour_is_cheap():
    layers = walled_room()
    layers.update([PersonZone(1.5, 1.0, 0.0, zone_params("default"))])
    pts = GlobalPlanner().plan(layers.costmap, (0.5, 1.0), (2.6, 1.0)).points
    straight = layers.social[layers.costmap.world_to_map(np.linspace(0.5, 2.6, 50), np.full(50, 1.0))]
    through = layers.social[layers.costmap.world_to_map(pts[:, 0], pts[:, 1])]
    assert straight.max() == 252 and through.max() < 252


def test_an_unchanged_costmap_and_goal_reuse_the_distance_field():
    layers = walled_room()
    planner = GlobalPlanner()
    planner.plan(layers.costmap, (1.0, 1.0), (5.0, 1.0), version=layers.version)
    planner.plan(layers.costmap, (1.2, 1.1), (5.0, 1.0), version=layers.version)
    assert planner.solves == 1
    layers.update([PersonZone(4.0, 3.0, 0.0, zone_params("default"))])
    planner.plan(layers.costmap, (1.2, 1.1), (5.0, 1.0), version=layers.version)
    assert planner.solves == 2


def test_a_robot_standing_in_an_inscribed_cell_can_still_leave():
    layers = walled_room()
    planned = GlobalPlanner().plan(layers.costmap, (2.9, 1.0), (1.0, 1.0))  # 0.1 m from the wall
    assert tuple(planned.points[-1]) == (1.0, 1.0)


def test_every_room_of_the_house_is_reachable_from_home():
    from plansys.skills.navigation.map_io import house_map

    layers = LayeredCostmap(house_map())
    planner = GlobalPlanner()
    rooms = {"kitchen": (7.5, -4.8), "bedroom 1": (-3.0, 1.5), "corridor": (1.2, 2.0), "bedroom 2": (5.0, 1.0), "bathroom": (8.0, 2.0)}
    for name, goal in rooms.items():
        planned = planner.plan(layers.costmap, (-1.0, -3.0), goal)
        assert planned.cells > 0, name
        assert layers.costmap.cost_at(planned.points[:, 0], planned.points[:, 1]).max() < INSCRIBED, name
