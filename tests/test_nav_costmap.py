"""The layered costmap: Nav2 inflation, people filter, social layer, caching."""

import math

import numpy as np

from plansys.skills.navigation.costmap import Body, LayeredCostmap, inflation_cost
from plansys.skills.navigation.grid import INSCRIBED, LETHAL, UNKNOWN
from plansys.skills.navigation.map_io import OccupancyMap
from plansys.skills.navigation.proxemics import PersonZone, zone_params


def room(rows=100, cols=120, wall_col=None):
    grid = np.zeros((rows, cols), dtype=np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 100
    if wall_col is not None:
        grid[:, wall_col] = 100
    return OccupancyMap(grid, 0.05, 0.0, 0.0)


def test_inflation_formula():
    assert inflation_cost(0.0) == LETHAL
    assert inflation_cost(0.1) == INSCRIBED
    assert inflation_cost(0.22) == INSCRIBED
    for d in (0.25, 0.3, 0.4, 0.55):
        assert int(inflation_cost(d)) == math.floor(252 * math.exp(-3.0 * (d - 0.22)))
    assert inflation_cost(0.56) == 0


def test_static_layer_is_inflated_from_the_distance_transform():
    occ = room()
    occ.grid[50, 60] = 100
    layers = LayeredCostmap(occ)
    data = layers.costmap.data
    assert data[50, 60] == LETHAL
    assert data[50, 62] == INSCRIBED  # 0.10 m
    assert data[50, 65] == int(inflation_cost(0.25))
    assert data[50, 72] == 0  # 0.60 m
    assert data[20, 60] == 0


def test_unknown_cells_stay_unknown():
    occ = room()
    occ.grid[30:33, 30:33] = -1
    assert LayeredCostmap(occ).costmap.data[31, 31] == UNKNOWN


def test_people_filter_clears_people_from_the_obstacle_layer():
    occ = room()
    zone = PersonZone(3.0, 2.5, 0.0, zone_params("default"))
    body = Body(3.0, 2.5, 0.2)
    filtered = LayeredCostmap(occ)
    filtered.update([zone], [body])
    raw = LayeredCostmap(occ, people_filter=False)
    raw.update([zone], [body])
    r, c = filtered.costmap.world_to_map(3.0, 2.5)
    assert filtered.costmap.data[r, c] == 252  # the social layer alone: never lethal
    assert filtered.obstacles.max() == 0
    assert raw.costmap.data[r, c] == LETHAL  # without the filter the body is an obstacle
    assert (filtered.costmap.data >= INSCRIBED).sum() < (raw.costmap.data >= INSCRIBED).sum()


def test_layers_merge_by_max_and_the_social_layer_is_cached():
    occ = room()
    layers = LayeredCostmap(occ)
    zone = PersonZone(0.5, 2.5, 0.0, zone_params("default"))  # near the west wall
    assert layers.update([zone]) is True
    v = layers.version
    assert layers.update([zone]) is False  # nothing moved: nothing redrawn
    assert layers.version == v
    expected = np.maximum(layers.base, layers.social)
    assert np.array_equal(layers.costmap.data, expected)
    assert layers.social_cost_at(0.5, 2.5) == 252


def test_a_moving_person_leaves_no_trail():
    occ = room()
    layers = LayeredCostmap(occ)
    layers.update([PersonZone(2.0, 2.5, 0.0, zone_params("default"))])
    layers.update([PersonZone(4.0, 2.5, 0.0, zone_params("default"))])
    assert layers.social_cost_at(2.0, 2.5) == 0
    assert layers.social_cost_at(4.0, 2.5) == 252
    fresh = LayeredCostmap(occ)
    fresh.update([PersonZone(4.0, 2.5, 0.0, zone_params("default"))])
    assert np.array_equal(fresh.costmap.data, layers.costmap.data)
    layers.update([])
    assert np.array_equal(layers.costmap.data, layers.base)
