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
    start = int(d2.argmin())
    pts = path[start:]
    n = len(pts)
    if n == 1:
        return pts.copy()
    px, py = pts[:, 0], pts[:, 1]
    cum = np.empty(n)
    cum[0] = 0.0
    np.cumsum(np.hypot(px[1:] - px[:-1], py[1:] - py[:-1]), out=cum[1:])
    end_s = min(lookahead, float(cum[-1]))
    count = max(2, int(math.ceil(end_s / spacing)) + 1)
    s = _stations(end_s, count)
    out = np.empty((count, 2))
    out[:, 0] = np.interp(s, cum, px)
    out[:, 1] = np.interp(s, cum, py)
    return out


def _stations(end: float, count: int) -> np.ndarray:
    """``np.linspace(0.0, end, count)`` (read-only; memoised: end is the lookahead nearly always)."""
    key = (end, count)
    s = _STATIONS.get(key)
    if s is None:
        if len(_STATIONS) >= 64:
            _STATIONS.clear()
        s = _STATIONS[key] = np.linspace(0.0, end, count)
        s.flags.writeable = False
    return s


_STATIONS: dict[tuple[float, int], np.ndarray] = {}


def path_heading(pts: np.ndarray, index: int) -> float:
    """Direction of travel of a resampled plan at ``index`` (the last point looks back)."""
    if len(pts) < 2:
        return 0.0
    i = min(max(index, 0), len(pts) - 2)
    d = pts[i + 1] - pts[i]
    return math.atan2(float(d[1]), float(d[0]))


_D2_OFFSET = 1e-3  # m²: keeps the float32 squared distances positive despite rounding


def _ids(n: int) -> np.ndarray:
    """(n, 1) int32 vertex numbers 0 .. n-1 (read-only, shared by the plans of n vertices)."""
    ids = _IDS.get(n)
    if ids is None:
        ids = _IDS[n] = np.arange(n, dtype=np.int32)[:, None]
        ids.flags.writeable = False
    return ids


_IDS: dict[int, np.ndarray] = {}


class PlanDistance:
    """Distances of query points to one polyline (the local plan), for one control cycle.

    ``nearest(qx, qy) -> (vertex, d2)``: the vertex nearest to each query (ties: the lowest
    index) and its squared distance in float32 precision (about ±1e-6 m²; distances closer
    than 2^-18 relative count as ties); each query's result depends on that query alone.
    ``exact(vertex, qx, qy)``: the float64 distance to the two segments meeting at
    ``vertex``, which with a uniformly resampled plan is the polyline distance. ``half``:
    half the longest segment (d_vertex − half <= distance <= d_vertex). Coordinates are
    taken relative to (cx, cy), the robot, so all are within a few metres.

    How ``nearest`` works: one float32 matrix product |q − p|² = |q|² + |p|² − 2 q·p in
    (M, Q) layout, offset to stay positive; positive floats order like their int32 bits, so
    the vertex index goes into the lowest bits and one column-wise ``min`` yields both. Why:
    a row-wise ``argmin`` costs more than the rest of a DWB cycle, and the per-plan parts
    are built once per cycle here, not once per query batch.
    """

    __slots__ = ("pts", "cx", "cy", "half", "_g", "_low", "_ids", "_seg")

    def __init__(self, pts: np.ndarray, cx: float, cy: float) -> None:
        n = len(pts)
        self.pts, self.cx, self.cy = pts, cx, cy
        px = pts[:, 0] - cx
        py = pts[:, 1] - cy
        g = np.empty((n, 4), dtype=np.float32)
        g[:, 0] = -2.0 * px
        g[:, 1] = -2.0 * py
        g[:, 2] = px * px + py * py + _D2_OFFSET
        g[:, 3] = 1.0
        self._g = g
        self._low = (1 << max(1, (n - 1).bit_length())) - 1
        self._ids = _ids(n)
        self.half = (
            0.5 * float(np.hypot(pts[1:, 0] - pts[:-1, 0], pts[1:, 1] - pts[:-1, 1]).max()) if n > 1 else 0.0
        )
        self._seg = None
        if n > 1:
            rel = pts - (cx, cy)
            d = rel[1:] - rel[:-1]
            den = (d * d).sum(axis=1)
            seg = np.empty((5, n - 1))  # per segment: start x, y, direction x, y, 1 / length²
            seg[:2] = rel[:-1].T
            seg[2:4] = d.T
            seg[4] = np.where(den > 0.0, 1.0 / np.where(den > 0.0, den, 1.0), 0.0)
            self._seg = seg

    def nearest(self, qx: np.ndarray, qy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        single = len(qx) == 1  # numpy would take gemv, whose float32 rounding differs from gemm's
        if single:
            qx, qy = np.repeat(qx, 2), np.repeat(qy, 2)
        m = len(qx)
        u = np.empty((2, m))
        np.subtract(qx, self.cx, out=u[0])
        np.subtract(qy, self.cy, out=u[1])
        q = np.empty((4, m), dtype=np.float32)
        q[:2] = u
        q[2] = 1.0
        u *= u
        np.add(u[0], u[1], out=q[3])  # the float64 sum, rounded to float32 once
        keys = (self._g @ q).view(np.int32)
        low = self._low
        np.bitwise_and(keys, ~low, out=keys)
        np.bitwise_or(keys, self._ids, out=keys)
        best = keys.min(axis=0)
        index = best & low
        best &= ~low
        d2 = best.view(np.float32).astype(np.float64)
        d2 -= _D2_OFFSET
        if single:
            return index[:1], d2[:1]
        return index, d2

    def exact(self, i: np.ndarray, qx: np.ndarray, qy: np.ndarray) -> np.ndarray:
        cx, cy = self.cx, self.cy
        if self._seg is None:
            return np.hypot(qx - self.pts[0, 0], qy - self.pts[0, 1])
        n = len(self.pts)
        m = len(qx)
        which = np.empty(2 * m, dtype=np.intp)  # the segments ending and starting at vertex i
        np.maximum(i - 1, 0, out=which[:m])
        np.minimum(i, n - 2, out=which[m:])
        ax, ay, sx, sy, inv = self._seg[:, which]
        ex = np.empty(2 * m)
        ey = np.empty(2 * m)
        np.subtract(qx, cx, out=ex[:m])
        ex[m:] = ex[:m]
        np.subtract(qy, cy, out=ey[:m])
        ey[m:] = ey[:m]
        ex -= ax
        ey -= ay
        t = ex * sx
        t += ey * sy
        t *= inv
        np.clip(t, 0.0, 1.0, out=t)
        sx *= t
        sy *= t
        ex -= sx
        ey -= sy
        ex *= ex
        ey *= ey
        ex += ey
        return np.sqrt(np.minimum(ex[:m], ex[m:]))
