"""Distance to the nearest lethal cell, for TEB's obstacle term.

Why a distance field: TEB (like the original teb_local_planner with costmap obstacles)
treats only lethal (254) cells as obstacles and needs, for every band pose, the distance
to the closest one and its gradient. A Euclidean distance transform of the lethal mask
gives both for the whole map in one call; bilinear interpolation between cell centres
makes the distance continuous, which the least-squares solver needs.

Caching: the transform costs a few ms on a house-sized map, so it is computed once per
costmap array and reused. Because the costmap layers may update ``costmap.data`` in place,
every lookup also compares the lethal mask inside the caller's window of interest with the
cached one (a few thousand cells) and recomputes when they differ, so a stale field can
never be used where the band is.
"""

from __future__ import annotations

import numpy as np

from ..grid import LETHAL

_FAR = 1.0e3  # metres: "no lethal cell anywhere"


class ObstacleField:
    """Cached distance (metres, cell centre to nearest lethal cell centre) and lookups."""

    __slots__ = ("_key", "_lethal", "_dist", "resolution", "origin_x", "origin_y", "recomputations")

    def __init__(self) -> None:
        self._key = None
        self._lethal: np.ndarray | None = None
        self._dist: np.ndarray | None = None
        self.resolution = 1.0
        self.origin_x = 0.0
        self.origin_y = 0.0
        self.recomputations = 0

    def _compute(self, costmap, key) -> None:
        from scipy.ndimage import distance_transform_edt

        lethal = costmap.data == LETHAL
        if lethal.any():
            dist = distance_transform_edt(~lethal) * costmap.resolution
        else:
            dist = np.full(lethal.shape, _FAR)
        self._key = key
        self._lethal = lethal
        self._dist = np.ascontiguousarray(dist, dtype=np.float64)
        self.resolution = float(costmap.resolution)
        self.origin_x = float(costmap.origin_x)
        self.origin_y = float(costmap.origin_y)
        self.recomputations += 1

    def update(self, costmap, xmin: float, ymin: float, xmax: float, ymax: float) -> None:
        """Make the field valid for ``costmap``, at least inside the given world box."""
        data = costmap.data
        key = (
            id(data),
            data.shape,
            float(costmap.resolution),
            float(costmap.origin_x),
            float(costmap.origin_y),
            getattr(costmap, "version", None),
        )
        if key != self._key:
            self._compute(costmap, key)
            return
        res = costmap.resolution
        rows, cols = data.shape
        c0 = max(0, int((xmin - costmap.origin_x) / res) - 1)
        c1 = min(cols, int((xmax - costmap.origin_x) / res) + 2)
        r0 = max(0, int((ymin - costmap.origin_y) / res) - 1)
        r1 = min(rows, int((ymax - costmap.origin_y) / res) + 2)
        if c1 > c0 and r1 > r0:
            if not np.array_equal(data[r0:r1, c0:c1] == LETHAL, self._lethal[r0:r1, c0:c1]):
                self._compute(costmap, key)

    def distance(self, x: np.ndarray, y: np.ndarray):
        """Bilinear distance and its gradient (d, dd/dx, dd/dy) at world points."""
        dist = self._dist
        rows, cols = dist.shape
        inv = 1.0 / self.resolution
        gx = (x - self.origin_x) * inv - 0.5
        gy = (y - self.origin_y) * inv - 0.5
        # (np.minimum/np.maximum: np.clip's Python-level overhead dominates at this size)
        j0 = np.minimum(np.maximum(np.floor(gx).astype(np.intp), 0), max(cols - 2, 0))
        i0 = np.minimum(np.maximum(np.floor(gy).astype(np.intp), 0), max(rows - 2, 0))
        j1 = np.minimum(j0 + 1, cols - 1)
        i1 = np.minimum(i0 + 1, rows - 1)
        fx = np.minimum(np.maximum(gx - j0, 0.0), 1.0)
        fy = np.minimum(np.maximum(gy - i0, 0.0), 1.0)
        # the four corners through flat indices (the same cells as dist[i, j], fewer
        # index passes), and 1 - f computed once (the same values as inline)
        flat = dist.reshape(-1)
        r0, r1 = i0 * cols, i1 * cols
        f00 = flat.take(r0 + j0)
        f01 = flat.take(r0 + j1)
        f10 = flat.take(r1 + j0)
        f11 = flat.take(r1 + j1)
        gx_, gy_ = 1.0 - fx, 1.0 - fy
        d = gy_ * (gx_ * f00 + fx * f01) + fy * (gx_ * f10 + fx * f11)
        ddx = (gy_ * (f01 - f00) + fy * (f11 - f10)) * inv
        ddy = (gx_ * (f10 - f00) + fx * (f11 - f01)) * inv
        return d, ddx, ddy
