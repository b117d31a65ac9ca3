"""The layered costmap: static + inflation + people filter + social layer, merged by max.

Why this shape: every reader (global planner, DWB, TEB, goal updater, metrics) wants one
``Costmap2D`` with Nav2 conventions, but the simulation step must stay cheap. So:

* static + inflation is computed once (``scipy.ndimage.distance_transform_edt``) and kept
  as ``base``; Nav2's inflation: 254 on the obstacle, 253 within the inscribed radius,
  else ``252 * exp(-k (d - r_inscribed))`` up to the inflation radius;
* the obstacle layer sees people as obstacles (a perfect sensor marks their bodies); the
  people filter clears a 0.45 m disc around each tracked person, so by default the social
  layer alone represents people (switch the filter off to see what the study avoids);
* the social layer is redrawn only inside the windows of people whose zone changed (a
  standing person costs nothing per cycle), and the master grid is refreshed only there.

The master grid is updated *in place*, so holders of ``layered.costmap`` always see the
current costs; ``version`` increments whenever any cell changed (the planner caches on it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from plansys.skills.navigation.grid import INSCRIBED, LETHAL, MAX_NON_OBSTACLE, UNKNOWN, Costmap2D
from plansys.skills.navigation.map_io import OccupancyMap
from plansys.skills.navigation.proxemics import PersonZone, draw_zone

Window = tuple[slice, slice]


def inflation_cost(
    distance_m,
    inscribed_radius: float = 0.22,
    inflation_radius: float = 0.55,
    cost_scaling_factor: float = 3.0,
):
    """Nav2's inflation cost for a distance (metres) to the nearest obstacle cell (vectorised)."""
    d = np.asarray(distance_m, dtype=np.float64)
    decay = np.floor(MAX_NON_OBSTACLE * np.exp(-cost_scaling_factor * (d - inscribed_radius)))
    cost = np.where(d <= inflation_radius, decay, 0.0)
    cost = np.where(d <= inscribed_radius, float(INSCRIBED), cost)
    cost = np.where(d <= 0.0, float(LETHAL), cost)
    return cost.astype(np.uint8)


@dataclass(frozen=True, slots=True)
class Body:
    """A person's body as the obstacle layer would sense it, and where tracking puts them."""

    x: float
    y: float
    radius: float
    tracked_x: float | None = None
    tracked_y: float | None = None


class LayeredCostmap:
    """Static + inflation (once) and people-dependent layers (per update, windowed)."""

    def __init__(
        self,
        occupancy: OccupancyMap,
        inscribed_radius: float = 0.22,
        inflation_radius: float = 0.55,
        cost_scaling_factor: float = 3.0,
        people_filter: bool = True,
        filter_radius: float = 0.45,
        social_layer: bool = True,
        distance: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """``distance``: the world's (metres, nearest index) distance field, to avoid recomputing it."""

        self.resolution = occupancy.resolution
        self.origin_x, self.origin_y = occupancy.origin_x, occupancy.origin_y
        self.inscribed_radius = inscribed_radius
        self.inflation_radius = inflation_radius
        self.cost_scaling_factor = cost_scaling_factor
        self.people_filter = people_filter
        self.filter_radius = filter_radius
        self.social_layer = social_layer
        occ = occupancy.occupied
        # distance (m) from each cell centre to the nearest occupied cell centre: also used
        # for collision checks and by the pedestrians' obstacle force
        if distance is None:
            from scipy.ndimage import distance_transform_edt

            dist, idx = distance_transform_edt(~occ, return_indices=True)
            distance = (dist * self.resolution, idx)
        self.obstacle_distance, self.nearest_obstacle = distance  # metres; [2, rows, cols] indices
        base = inflation_cost(self.obstacle_distance, inscribed_radius, inflation_radius, cost_scaling_factor)
        base[occupancy.unknown] = UNKNOWN
        self.base = base
        self.social = np.zeros_like(base)
        self.obstacles = np.zeros_like(base)  # people marks surviving the filter, inflated
        self.costmap = Costmap2D(base.copy(), self.resolution, self.origin_x, self.origin_y)
        self.version = 0
        self._zones: tuple[PersonZone, ...] = ()
        self._bodies: tuple[Body, ...] = ()
        self._windows: list[Window] = []
        self._obstacle_windows: list[Window] = []

    # -- geometry helpers -------------------------------------------------------------
    def _window(self, x: float, y: float, reach: float) -> Window | None:
        res = self.resolution
        rows, cols = self.base.shape
        c0 = max(int(math.floor((x - reach - self.origin_x) / res)), 0)
        c1 = min(int(math.ceil((x + reach - self.origin_x) / res)) + 1, cols)
        r0 = max(int(math.floor((y - reach - self.origin_y) / res)), 0)
        r1 = min(int(math.ceil((y + reach - self.origin_y) / res)) + 1, rows)
        if c0 >= c1 or r0 >= r1:
            return None
        return (slice(r0, r1), slice(c0, c1))

    def _centres(self, window: Window) -> tuple[np.ndarray, np.ndarray]:
        rs, cs = window
        xs = self.origin_x + (np.arange(cs.start, cs.stop) + 0.5) * self.resolution
        ys = self.origin_y + (np.arange(rs.start, rs.stop) + 0.5) * self.resolution
        return xs[None, :], ys[:, None]

    def distance_to_obstacle(self, x: float, y: float) -> float:
        """Distance (m) from the cell containing (x, y) to the nearest static obstacle."""
        r, c = self.costmap.world_to_map(x, y)
        if not self.costmap.in_bounds(r, c):
            return 0.0
        return float(self.obstacle_distance[int(r), int(c)])

    # -- update -----------------------------------------------------------------------
    def update(self, zones: Sequence[PersonZone], bodies: Sequence[Body] = ()) -> bool:
        """Bring the people layers up to date; returns True when any master cell changed.

        Cheap when nothing moved: zones and bodies are compared with the previous call
        and nothing is drawn when they are equal.
        """
        zones = tuple(zones)
        bodies = tuple(bodies)
        if zones == self._zones and bodies == self._bodies:
            return False
        dirty: list[Window] = []
        if zones != self._zones:
            dirty += self._redraw_social(zones)
        if bodies != self._bodies:
            dirty += self._redraw_obstacles(bodies)
        self._zones, self._bodies = zones, bodies
        master = self.costmap.data
        for w in dirty:
            np.maximum(self.base[w], self.social[w], out=master[w])
            np.maximum(master[w], self.obstacles[w], out=master[w])
        self.version += 1
        return True

    def _redraw_social(self, zones: tuple[PersonZone, ...]) -> list[Window]:
        old = self._windows
        for w in old:
            self.social[w] = 0
        self._windows = []
        if self.social_layer:
            for z in zones:
                w = draw_zone(self.social, self.resolution, self.origin_x, self.origin_y, z)
                if w is not None:
                    self._windows.append(w)
        return old + self._windows

    def _redraw_obstacles(self, bodies: tuple[Body, ...]) -> list[Window]:
        """Obstacle layer = sensed bodies, minus the people filter's discs, inflated."""
        from scipy.ndimage import distance_transform_edt

        old = self._obstacle_windows
        for w in old:
            self.obstacles[w] = 0
        self._obstacle_windows = []
        for b in bodies:
            w = self._window(b.x, b.y, b.radius + self.inflation_radius + self.resolution)
            if w is None:
                continue
            xs, ys = self._centres(w)
            marks = np.hypot(xs - b.x, ys - b.y) <= b.radius
            if self.people_filter:
                tx = b.x if b.tracked_x is None else b.tracked_x
                ty = b.y if b.tracked_y is None else b.tracked_y
                marks &= np.hypot(xs - tx, ys - ty) > self.filter_radius
            if not marks.any():
                continue
            d = distance_transform_edt(~marks) * self.resolution
            cost = inflation_cost(d, self.inscribed_radius, self.inflation_radius, self.cost_scaling_factor)
            np.maximum(self.obstacles[w], cost, out=self.obstacles[w])
            self._obstacle_windows.append(w)
        return old + self._obstacle_windows

    # -- queries ----------------------------------------------------------------------
    def social_cost_at(self, x: float, y: float) -> int:
        """The social layer alone under a world point (the study's Psi uses it)."""
        r, c = self.costmap.world_to_map(x, y)
        if not self.costmap.in_bounds(r, c):
            return 0
        return int(self.social[int(r), int(c)])
