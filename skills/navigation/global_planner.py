"""Global planner: NavFn's cost model, solved with scipy's Dijkstra on a cropped window.

Why this design: a pure-Python Dijkstra over the ~77k-cell house map costs ~1 s, and the
simulation must replan at 2 Hz and still run a trial 100x faster than real time. Like
NavFn we propagate from the *goal* over the whole reachable window once, using
``scipy.sparse.csgraph.dijkstra`` (C code) on a window around start and goal (widened to
the full map when the window holds no path). The distance field is cached on
(costmap version, goal cell, window): while the costmap and goal are unchanged, a replan
only walks the predecessor chain from the robot's current cell (microseconds).

Cost model (NavFn): cell cost 50 + 0.8 * cost for cost < 253; inscribed (253), lethal
(254) and unknown (255) cells are impassable. The edge between neighbouring cells costs
the mean of their cell costs times the step length in cells (1 or sqrt 2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plansys.errors import PlansysError
from plansys.skills.navigation.grid import INSCRIBED, Costmap2D

NEUTRAL_COST = 50.0
ESCAPE_RADIUS = 0.25  # m: inscribed cells this close to a blocked start may be crossed
COST_FACTOR = 0.8


class PlanningError(PlansysError):
    """No path exists (start or goal blocked, or the goal is unreachable)."""


@dataclass(slots=True)
class PlannedPath:
    points: np.ndarray  # (N, 2) world xy, smoothed, from the start to the goal
    cost: float  # NavFn path cost (sum of traversal costs)
    cells: int  # number of grid cells in the raw path


def navfn_cell_costs(data: np.ndarray) -> np.ndarray:
    """Per-cell traversal cost (float), +inf where impassable."""
    cost = NEUTRAL_COST + COST_FACTOR * data.astype(np.float64)
    cost[data >= INSCRIBED] = np.inf
    return cost


_OFFSETS = ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2.0)), (1, -1, math.sqrt(2.0)))


def _window_graph(cell_cost: np.ndarray):
    """Sparse undirected 8-connected graph over a window of cell costs (inf = no node edges)."""
    from scipy.sparse import coo_matrix

    rows, cols = cell_cost.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc, length in _OFFSETS:
        r0, r1 = 0, rows - dr
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a = cell_cost[r0:r1, c0:c1]
        b = cell_cost[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        weight = 0.5 * (a + b) * length
        ok = np.isfinite(weight)
        src.append(idx[r0:r1, c0:c1][ok])
        dst.append(idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        w.append(weight[ok])
    n = rows * cols
    return coo_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)).tocsr()


def smooth_path(points: np.ndarray, window: int = 5, step: int = 2) -> np.ndarray:
    """Moving-average smoothing (removes the 8-connected staircase), then every ``step``-th point.

    The first and last points are kept exactly.
    """
    n = len(points)
    if n <= 2:
        return points.copy()
    k = min(window, n if n % 2 else n - 1)
    half = k // 2
    padded = np.concatenate([np.repeat(points[:1], half, axis=0), points, np.repeat(points[-1:], half, axis=0)])
    kernel = np.ones(k) / k
    sm = np.stack([np.convolve(padded[:, i], kernel, mode="valid") for i in range(2)], axis=1)
    sm[0], sm[-1] = points[0], points[-1]
    keep = list(range(0, n - 1, step)) + [n - 1]
    return sm[keep]


class GlobalPlanner:
    """Plans over a :class:`Costmap2D`; call :meth:`plan` as often as you like (it caches)."""

    def __init__(self, margin: float = 2.5, smoothing_window: int = 5, downsample: int = 2) -> None:
        self.margin = margin
        self.smoothing_window = smoothing_window
        self.downsample = downsample
        self._cache_key = None
        self._cache = None  # (window origin r0, c0, shape, dist, pred)
        self.solves = 0  # number of Dijkstra runs (for tests and benchmarks)

    def invalidate(self) -> None:
        self._cache_key = None
        self._cache = None

    def plan(self, costmap: Costmap2D, start: tuple[float, float], goal: tuple[float, float], version: int | None = None) -> PlannedPath:
        """Shortest NavFn-cost path from ``start`` to ``goal`` (world xy); raises PlanningError.

        ``version`` (the layered costmap's change counter) enables caching; None disables it.
        """
        sr, sc = (int(v) for v in costmap.world_to_map(start[0], start[1]))
        gr, gc = (int(v) for v in costmap.world_to_map(goal[0], goal[1]))
        if not costmap.in_bounds(gr, gc):
            raise PlanningError(f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is outside the map")
        if not costmap.in_bounds(sr, sc):
            raise PlanningError(f"start ({start[0]:.2f}, {start[1]:.2f}) is outside the map")
        if costmap.data[gr, gc] >= INSCRIBED:
            raise PlanningError(
                f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is in an obstacle or its inscribed radius (cost {int(costmap.data[gr, gc])})"
            )
        cells = None
        if version is not None and self._cache_key == (version, (gr, gc)):
            cells = self._walk(self._cache, (sr, sc))  # same field, robot still inside it
        if cells is None:
            m = int(math.ceil(self.margin / costmap.resolution))
            r0, r1 = max(min(sr, gr) - m, 0), min(max(sr, gr) + m + 1, costmap.rows)
            c0, c1 = max(min(sc, gc) - m, 0), min(max(sc, gc) + m + 1, costmap.cols)
            for window in ((r0, r1, c0, c1), (0, costmap.rows, 0, costmap.cols)):
                field = self._solve(costmap, window, (sr, sc), (gr, gc), version)
                cells = self._walk(field, (sr, sc))
                if cells is not None:
                    break
        if cells is None:
            raise PlanningError(f"no path from ({start[0]:.2f}, {start[1]:.2f}) to ({goal[0]:.2f}, {goal[1]:.2f})")
        rows, cols = cells[:, 0], cells[:, 1]
        xs, ys = costmap.map_to_world(rows, cols)
        raw = np.stack([xs, ys], axis=1)
        raw[0] = start
        raw[-1] = goal
        cost = float(navfn_cell_costs(costmap.data[rows, cols]).sum()) if len(cells) else 0.0
        return PlannedPath(smooth_path(raw, self.smoothing_window, self.downsample), cost, len(cells))

    def _solve(self, costmap, window, start, goal, version):
        """Dijkstra from the goal over ``window``: (window, dist, predecessors)."""
        from scipy.sparse.csgraph import dijkstra

        r0, r1, c0, c1 = window
        sub = costmap.data[r0:r1, c0:c1]
        cell_cost = navfn_cell_costs(sub)
        patched = False
        if r0 <= start[0] < r1 and c0 <= start[1] < c1:
            sr, sc = start[0] - r0, start[1] - c0
            # the robot may stand in an inscribed zone (after a close pass): let it leave
            # through the inscribed (never lethal) cells within one robot radius of it, at
            # the highest passable price
            if not np.isfinite(cell_cost[sr, sc]):
                k = int(math.ceil(ESCAPE_RADIUS / costmap.resolution))
                rs = slice(max(sr - k, 0), sr + k + 1)
                cs = slice(max(sc - k, 0), sc + k + 1)
                rr, cc = np.mgrid[rs, cs]
                near = (rr - sr) ** 2 + (cc - sc) ** 2 <= k * k
                escape = near & (sub[rs, cs] == INSCRIBED)
                escape[sr - rs.start, sc - cs.start] = True
                cell_cost[rs, cs][escape] = NEUTRAL_COST + COST_FACTOR * 252
                patched = True
        graph = _window_graph(cell_cost)
        g = (goal[0] - r0) * (c1 - c0) + (goal[1] - c0)
        dist, pred = dijkstra(graph, directed=False, indices=g, return_predecessors=True)
        self.solves += 1
        field = (window, dist, pred)
        if version is not None and not patched:  # a start-specific patch is not reusable
            self._cache_key, self._cache = (version, goal), field
        else:
            self.invalidate()
        return field

    @staticmethod
    def _walk(field, start):
        """Predecessor chain from ``start`` to the goal in cell indices, or None."""
        (r0, r1, c0, c1), dist, pred = field
        if not (r0 <= start[0] < r1 and c0 <= start[1] < c1):
            return None
        width = c1 - c0
        s = (start[0] - r0) * width + (start[1] - c0)
        if not np.isfinite(dist[s]):
            return None
        chain = [s]
        while len(chain) <= dist.size:
            nxt = int(pred[chain[-1]])
            if nxt < 0:
                break
            chain.append(nxt)
        arr = np.array(chain)
        return np.stack([arr // width + r0, arr % width + c0], axis=1)
