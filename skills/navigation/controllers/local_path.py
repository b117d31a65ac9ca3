"""The part of the global plan a local controller looks at.

Why: both Nav2 controllers work on the global plan pruned to the neighbourhood of the
robot (DWB: the plan inside the local costmap, whose last point is the "local goal";
TEB: ``max_global_plan_lookahead_dist``). Doing the pruning once, here, keeps the two
controllers consistent and lets them use a plan resampled at a fixed spacing, which makes
"distance to the plan" a cheap nearest-point query.
"""

from __future__ import annotations

import math

import numpy as np


def as_path(path, goal: tuple[float, float, float]) -> np.ndarray:
    """The global plan as a float (N, 2) array that ends at the goal.

    An empty plan becomes the single goal point; a plan whose last point is not the goal
    gets the goal appended, so "the local goal" is always meaningful.
    """
    arr = np.asarray(path, dtype=float)
    if arr.size == 0:
        return np.array([[goal[0], goal[1]]], dtype=float)
    arr = arr.reshape(-1, 2)
    if math.hypot(arr[-1, 0] - goal[0], arr[-1, 1] - goal[1]) > 1e-6:
        arr = np.vstack([arr, [[goal[0], goal[1]]]])
    return arr


def local_path(path: np.ndarray, x: float, y: float, lookahead: float, spacing: float) -> np.ndarray:
    """Plan from the point nearest to (x, y) forward by ``lookahead`` metres of arc length,
    resampled every ``spacing`` metres (first point: the nearest plan point; last point:
    the end of the lookahead, or the plan's end).

    The nearest point is searched over the whole plan: the plan is replanned from the
    robot every few hundred ms, so it is short and this is one vectorised pass.
    """
    d2 = (path[:, 0] - x) ** 2 + (path[:, 1] - y) ** 2
    start = int(np.argmin(d2))
    pts = path[start:]
    if len(pts) == 1:
        return pts.copy()
    seg = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    end_s = min(lookahead, float(cum[-1]))
    count = max(2, int(math.ceil(end_s / spacing)) + 1)
    s = np.linspace(0.0, end_s, count)
    return np.column_stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])])


def path_heading(pts: np.ndarray, index: int) -> float:
    """Direction of travel of a resampled plan at ``index`` (the last point looks back)."""
    if len(pts) < 2:
        return 0.0
    i = min(max(index, 0), len(pts) - 2)
    d = pts[i + 1] - pts[i]
    return math.atan2(float(d[1]), float(d[0]))


def _segment_dist2(qx, qy, ax, ay, bx, by):
    dx = bx - ax
    dy = by - ay
    den = dx * dx + dy * dy
    t = np.minimum(np.maximum(((qx - ax) * dx + (qy - ay) * dy) / np.where(den > 0.0, den, 1.0), 0.0), 1.0)
    ex = qx - ax - t * dx
    ey = qy - ay - t * dy
    return ex * ex + ey * ey


def distance_to_polyline(pts: np.ndarray, qx: np.ndarray, qy: np.ndarray) -> np.ndarray:
    """Distance of each query point to the polyline ``pts`` (M, 2).

    Nearest vertex first (one (Q, M) pass), then the exact distance to the two segments
    meeting there. With a uniformly resampled plan that is the polyline distance (the
    nearest segment always touches the nearest vertex unless the plan folds back on
    itself within one spacing); a point-only distance would be off by up to half the
    spacing, which at PathDist's weight (260 per cell) would dominate the other critics.
    """
    px = pts[:, 0]
    py = pts[:, 1]
    if len(pts) == 1:
        return np.hypot(qx - px[0], qy - py[0])
    d2 = (qx[:, None] - px) ** 2 + (qy[:, None] - py) ** 2
    i = np.argmin(d2, axis=1)
    last = len(pts) - 1
    a = np.maximum(i - 1, 0)
    b = np.minimum(i + 1, last)
    d_prev = _segment_dist2(qx, qy, px[a], py[a], px[i], py[i])
    d_next = _segment_dist2(qx, qy, px[i], py[i], px[b], py[b])
    return np.sqrt(np.minimum(d_prev, d_next))
