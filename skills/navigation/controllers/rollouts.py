"""The rollouts of one DWB cycle: what every critic scores.

A rollout is one sampled command (v, w) held for ``sim_time`` seconds. Critics read
``commands`` (N × 2: v, w), ``poses`` (N × T × 3: x, y, yaw at ``times``) and ``last``
(N × 3, the final poses); ``take(which)`` is the subset a critic scores during pruning.
Why two representations: :class:`FanRollouts` (the default) keeps the poses factored
(pose = p0 + v · f(w, t)), so obstacle checks and final poses cost O(V + W) instead of
O(V · W · T), and materialises ``poses`` only when a critic asks; :class:`ArcRollouts` holds
every pose (the straightforward computation the factored one is tested against).
"""

from __future__ import annotations

import math

import numpy as np

from ..grid import INSCRIBED, UNKNOWN

__all__ = ["Rollouts", "FanRollouts", "ArcRollouts", "arc_poses"]


def arc_poses(pose, v: np.ndarray, w: np.ndarray, t: np.ndarray):
    """Poses of constant-(v, w) arcs from ``pose`` at times ``t``: three (N, T) arrays.

    Closed form x = x0 + v/w·(sin(θ0 + wt) − sin θ0), with |w| floored at 1e-6 so straight
    lines need no branch (errors below a micrometre and 3e-6 rad).
    """
    x0, y0, th0 = pose
    w_safe = np.where(np.abs(w) < 1e-6, 1e-6, w)
    th = th0 + w_safe[:, None] * t[None, :]
    k = (v / w_safe)[:, None]
    return (x0 + k * (np.sin(th) - math.sin(th0)), y0 - k * (np.cos(th) - math.cos(th0)), th)


def _lookup(data: np.ndarray, ox: float, oy: float, inv: float, x, y) -> np.ndarray:
    """Costs of the cells under world points; off the map counts as unknown."""
    rows, cols = data.shape
    col = np.floor((x - ox) * inv).astype(np.intp)
    row = np.floor((y - oy) * inv).astype(np.intp)
    inside = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
    np.maximum(row, 0, out=row)
    np.minimum(row, rows - 1, out=row)
    np.maximum(col, 0, out=col)
    np.minimum(col, cols - 1, out=col)
    row *= cols
    row += col
    cost = data.take(row)  # flat (row-major) positions: the same cells as data[row, col], faster
    if not inside.all():
        cost = np.where(inside, cost, UNKNOWN)
    return cost


class Rollouts:
    """A set of rollouts (or a subset, ``take``): the argument of ``Critic.score``.

    ``commands`` (N, 2) v, w; ``index`` (N,) their positions in the cycle's full set;
    ``times`` (T,) the pose times; ``last`` (N, 3) final poses; ``poses`` (N, T, 3);
    ``ahead(d)`` the points ``d`` ahead of the final poses.
    """

    __slots__ = ("_commands", "index", "times", "_last", "_parent", "_heading")

    def __init__(self, commands, index: np.ndarray, times: np.ndarray, last, parent=None):
        self._commands = commands  # (N, 2), or None: built on first use
        self.index = index
        self.times = times
        self._last = last  # (3, N): x, y, yaw rows
        self._parent = parent
        self._heading = None  # (cos, sin) of the final yaws, on the full set only

    @property
    def commands(self) -> np.ndarray:
        """(N, 2) the sampled v, w of each rollout."""
        if self._commands is None:
            root = self._parent or self
            if root._commands is None:
                root._commands = root._all_commands()
            self._commands = root._commands if self._parent is None else root._commands[self.index]
        return self._commands

    def __len__(self) -> int:
        return len(self.index)

    @property
    def v(self) -> np.ndarray:
        return self.commands[:, 0]

    @property
    def w(self) -> np.ndarray:
        return self.commands[:, 1]

    @property
    def last(self) -> np.ndarray:
        """(N, 3) final poses x, y, yaw (a view; ``last[:, k]`` are the same numbers every call)."""
        return self._last.T

    @property
    def poses(self) -> np.ndarray:
        """(N, T, 3) every pose x, y, yaw (materialised on demand)."""
        root = self._parent or self
        xs, ys, ths = root._pose_arrays()
        if self._parent is not None:
            xs, ys, ths = xs[self.index], ys[self.index], ths[self.index]
        return np.stack([xs, ys, ths], axis=-1)

    def heading(self) -> tuple[np.ndarray, np.ndarray]:
        """(cos, sin) of the final yaws (computed once per cycle)."""
        root = self._parent or self
        if root._heading is None:
            root._heading = root._headings()
        if self._parent is None:
            return root._heading
        c, s = root._heading
        return c[self.index], s[self.index]

    def ahead(self, distance: float) -> tuple[np.ndarray, np.ndarray]:
        """x and y of the points ``distance`` ahead of the final poses, along their heading."""
        c, s = self.heading()
        return self._last[0] + distance * c, self._last[1] + distance * s

    def take(self, which: np.ndarray) -> Rollouts:
        """The rollouts at positions ``which`` (an index array into this set, ascending)."""
        root = self._parent or self
        return Rollouts(None, self.index[which], self.times, self._last[:, which], root)

    def trajectory(self, position: int) -> np.ndarray:
        """(T, 3) poses of the rollout at ``position`` of this set."""
        root = self._parent or self
        return root._trajectory(int(self.index[position]))

    def cell_costs(self, costmap) -> np.ndarray:
        """(N, T) costmap cells under every pose (off the map: unknown)."""
        root = self._parent or self
        xs, ys, _ = root._pose_arrays()
        if self._parent is not None:
            xs, ys = xs[self.index], ys[self.index]
        return _lookup(costmap.data, costmap.origin_x, costmap.origin_y, 1.0 / costmap.resolution, xs, ys)

    def inscribed_and_last_cost(self, costmap) -> tuple[np.ndarray, np.ndarray]:
        """(touches an inscribed, lethal or unknown cell, cost under the last pose) per rollout."""
        cost = self.cell_costs(costmap)
        return (cost >= INSCRIBED).any(axis=1), cost[:, -1].astype(np.float64)

    # the full set implements these
    def _all_commands(self) -> np.ndarray:  # pragma: no cover - overridden
        raise NotImplementedError

    def _headings(self) -> tuple[np.ndarray, np.ndarray]:
        return np.cos(self._last[2]), np.sin(self._last[2])

    def _pose_arrays(self):  # pragma: no cover - overridden
        raise NotImplementedError

    def _trajectory(self, index: int) -> np.ndarray:  # pragma: no cover - overridden
        raise NotImplementedError


def _grid_commands(vs: np.ndarray, ws: np.ndarray) -> np.ndarray:
    """Every (v, w) pair, v-major: the sample order of DWB."""
    out = np.empty((len(vs), len(ws), 2))
    out[:, :, 0] = vs[:, None]
    out[:, :, 1] = ws[None, :]
    return out.reshape(-1, 2)


class ArcRollouts(Rollouts):
    """Every pose materialised (:func:`arc_poses`), samples in (v, w) grid order."""

    __slots__ = ("xs", "ys", "ths")

    def __init__(self, pose, vs: np.ndarray, ws: np.ndarray, t: np.ndarray) -> None:
        commands = _grid_commands(vs, ws)
        self.xs, self.ys, self.ths = arc_poses(pose, commands[:, 0], commands[:, 1], t)
        last = np.stack([self.xs[:, -1], self.ys[:, -1], self.ths[:, -1]])
        super().__init__(commands, np.arange(len(commands)), t, last)

    def _pose_arrays(self):
        return self.xs, self.ys, self.ths

    def _trajectory(self, index: int) -> np.ndarray:
        return np.column_stack([self.xs[index], self.ys[index], self.ths[index]])


class FanRollouts(Rollouts):
    """The rollouts kept factored: pose (i, j, k) = p0 + v_i · (A, B)[j, k].

    For a constant (v, w) arc the heading th = th0 + w t depends on w only and the position
    offset is v times a function of (w, t), so the (W, K) arrays A, B and th (one sin/cos per
    angular sample and time) describe all V × W × K poses. The obstacle check exploits it:
    the poses of one (w, t) lie on a segment as v varies, whose cell bounding box is tested
    against inscribed cells with a summed-area table; only segments that touch one are looked
    up pose by pose.
    """

    __slots__ = ("x0", "y0", "vs", "ws", "th", "a", "b")

    def __init__(self, pose, vs: np.ndarray, ws: np.ndarray, t: np.ndarray) -> None:
        x0, y0, th0 = pose
        w_safe = np.where(np.abs(ws) < 1e-6, 1e-6, ws)
        th = th0 + w_safe[:, None] * t[None, :]
        inv_w = (1.0 / w_safe)[:, None]
        self.a = (np.sin(th) - math.sin(th0)) * inv_w
        self.b = (math.cos(th0) - np.cos(th)) * inv_w
        self.x0, self.y0, self.vs, self.ws, self.th = x0, y0, vs, ws, th
        v = vs[:, None]
        n_v, n_w = len(vs), len(ws)
        last = np.empty((3, n_v * n_w))
        grid = last.reshape(3, n_v, n_w)  # views of the rows, v-major (the sample order)
        np.add(x0, v * self.a[:, -1], out=grid[0])
        np.add(y0, v * self.b[:, -1], out=grid[1])
        grid[2] = th[:, -1]  # the same yaws for every v
        super().__init__(None, np.arange(last.shape[1]), t, last)

    def _all_commands(self) -> np.ndarray:
        return _grid_commands(self.vs, self.ws)

    def _headings(self) -> tuple[np.ndarray, np.ndarray]:
        final = self.th[:, -1]  # the final yaw depends on w only
        out = np.empty((2, len(self.vs), len(self.ws)))
        out[0] = np.cos(final)
        out[1] = np.sin(final)
        return out[0].reshape(-1), out[1].reshape(-1)

    def _pose_arrays(self):
        v = self.vs[:, None, None]
        n = len(self.vs) * len(self.ws)
        xs = (self.x0 + v * self.a[None]).reshape(n, -1)
        ys = (self.y0 + v * self.b[None]).reshape(n, -1)
        return xs, ys, np.tile(self.th, (len(self.vs), 1))

    def _trajectory(self, index: int) -> np.ndarray:
        i, j = divmod(index, len(self.ws))
        v = self.vs[i]
        return np.column_stack([self.x0 + v * self.a[j], self.y0 + v * self.b[j], self.th[j]])

    def inscribed_and_last_cost(self, costmap) -> tuple[np.ndarray, np.ndarray]:
        vs = self.vs
        data = costmap.data
        rows, cols = data.shape
        inv = 1.0 / costmap.resolution
        ox, oy = costmap.origin_x, costmap.origin_y
        va, vb = vs[0], vs[-1]
        xa, xb = self.x0 + va * self.a, self.x0 + vb * self.a
        ya, yb = self.y0 + va * self.b, self.y0 + vb * self.b
        c_lo = np.floor((np.minimum(xa, xb) - ox) * inv).astype(np.intp)
        c_hi = np.floor((np.maximum(xa, xb) - ox) * inv).astype(np.intp)
        r_lo = np.floor((np.minimum(ya, yb) - oy) * inv).astype(np.intp)
        r_hi = np.floor((np.maximum(ya, yb) - oy) * inv).astype(np.intp)
        unclean = (c_lo < 0) | (r_lo < 0) | (c_hi >= cols) | (r_hi >= rows)
        c0, c1 = max(int(c_lo.min()), 0), min(int(c_hi.max()), cols - 1)
        r0, r1 = max(int(r_lo.min()), 0), min(int(r_hi.max()), rows - 1)
        if c0 <= c1 and r0 <= r1:
            mask = data[r0 : r1 + 1, c0 : c1 + 1] >= INSCRIBED
            if mask.any():
                h, w = mask.shape
                sat = np.zeros((h + 1, w + 1), dtype=np.int32)
                np.cumsum(np.cumsum(mask, axis=0, dtype=np.int32), axis=1, out=sat[1:, 1:])
                rl = np.minimum(np.maximum(r_lo - r0, 0), h - 1)
                rh = np.minimum(np.maximum(r_hi - r0, 0), h - 1) + 1
                cl = np.minimum(np.maximum(c_lo - c0, 0), w - 1)
                ch = np.minimum(np.maximum(c_hi - c0, 0), w - 1) + 1
                unclean |= (sat[rh, ch] - sat[rl, ch] - sat[rh, cl] + sat[rl, cl]) > 0
        n_v, n_w = len(vs), len(self.ws)
        illegal = np.zeros((n_v, n_w), dtype=bool)
        jj, kk = np.nonzero(unclean)
        if len(jj):
            v = vs[:, None]
            cost = _lookup(data, ox, oy, inv, self.x0 + v * self.a[jj, kk], self.y0 + v * self.b[jj, kk])
            bad = cost >= INSCRIBED
            starts = np.flatnonzero(np.concatenate(([True], jj[1:] != jj[:-1])))
            illegal[:, jj[starts]] = np.logical_or.reduceat(bad, starts, axis=1)
        last = _lookup(data, ox, oy, inv, self._last[0], self._last[1])
        return illegal.ravel(), last.astype(np.float64)
