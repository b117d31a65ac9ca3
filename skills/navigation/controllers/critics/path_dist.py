"""PathDist (Nav2's PathDistCritic): distance of the rollout's end to the local plan, in cells.

Nav2 reads it from a grid BFS (Manhattan steps) seeded with the plan cells; here it is the
Euclidean distance to the plan polyline. They agree in open space; next to obstacles between
the rollout end and the plan the BFS value is larger. Its bounds (nearest plan vertex, one
float32 matrix product) let DWB compute exact distances only for the few rollouts that can
still be the cheapest.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..local_path import PlanDistance
from . import Critic

BOUND_SLACK = 2e-3  # m: covers the float32 error of the nearest-vertex distances (~1e-6 m²)


@dataclass(eq=False)
class PathDist(Critic):
    """Distance (cells) of the last pose to the local plan polyline."""

    scale: float = 1.0
    _plan: PlanDistance = field(default=None, init=False, repr=False)
    _inv: float = field(default=1.0, init=False, repr=False)
    _seen: tuple = field(default=(), init=False, repr=False)  # (rollout index, nearest vertex)

    name = "PathDist"
    minimum = 0.0

    def prepare(self, cycle) -> None:
        plan, (x, y) = cycle.plan, cycle.pose[:2]
        self._plan = cycle.shared(PlanDistance, lambda: PlanDistance(plan, x, y))
        self._inv = 1.0 / cycle.resolution
        self._seen = ()

    def queries(self, rollouts) -> tuple[np.ndarray, np.ndarray]:
        """The points whose distance to the plan is scored: the last poses."""
        last = rollouts.last
        return last[:, 0], last[:, 1]

    def score(self, rollouts) -> np.ndarray:
        qx, qy = self.queries(rollouts)
        vertex = self._known_vertices(rollouts)
        if vertex is None:
            vertex, _ = self._plan.nearest(qx, qy)
        return self._scaled(self._plan.exact(vertex, qx, qy) * self._inv)

    def bounds(self, rollouts) -> tuple[np.ndarray, np.ndarray]:
        """d_vertex - h/2 <= distance <= d_vertex (h the longest plan segment), in cells."""
        qx, qy = self.queries(rollouts)
        vertex, d2 = self._plan.nearest(qx, qy)
        self._seen = (rollouts, vertex)
        dv = np.sqrt(np.maximum(d2, 0.0))
        upper = (dv + BOUND_SLACK) * self._inv
        lower = np.maximum(dv - (self._plan.half + BOUND_SLACK), 0.0) * self._inv
        return self._scaled(lower), self._scaled(upper)

    def _known_vertices(self, rollouts) -> np.ndarray | None:
        """The vertices ``bounds`` found this cycle for these rollouts (None: not all known)."""
        if not self._seen or not len(self._seen[0]):
            return None
        seen_set, vertex = self._seen
        if rollouts.source is not None and rollouts.source[0] is seen_set:  # taken from that set
            return vertex[rollouts.source[1]]
        seen, index = seen_set.index, rollouts.index
        at = np.minimum(np.searchsorted(seen, index), len(seen) - 1)
        return vertex[at] if np.array_equal(seen[at], index) else None

    def _scaled(self, cells: np.ndarray) -> np.ndarray:
        return cells
