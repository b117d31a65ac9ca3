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
    ``source`` (set, positions) of a set made by ``take`` (None for the full set);
    ``times`` (T,) the pose times; ``last`` (N, 3) final poses; ``poses`` (N, T, 3);
    ``ahead(d)`` the points ``d`` ahead of the final poses.
    """

    __slots__ = ("_commands", "index", "times", "_last", "_parent", "_heading", "_ahead", "source")

    def __init__(self, commands, index: np.ndarray, times: np.ndarray, last, parent=None):
        self._commands = commands  # (N, 2), or None: built on first use
        self.index = index
        self.times = times
        self._last = last  # (3, N): x, y, yaw rows
        self._parent = parent
        self._heading = None  # (cos, sin) of the final yaws, on the full set only
        self._ahead: dict = {}  # distance -> (2, N) points ahead, on the full set only
        self.source: tuple | None = None  # (set, positions) this one was taken from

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
        """x and y of the points ``distance`` ahead of the final poses, along their heading.

        Computed once per cycle and distance on the full set (a subset reads its elements:
        the same numbers as computing them on the subset)."""
        root = self._parent or self
        xy = root._ahead.get(distance)
        if xy is None:
            c, s = root.heading()
            xy = np.empty((2, len(root.index)))
            np.multiply(c, distance, out=xy[0])
            np.multiply(s, distance, out=xy[1])
            xy += root._last[:2]
            root._ahead[distance] = xy
        if self._parent is not None:
            xy = xy[:, self.index]
        return xy[0], xy[1]

    def take(self, which: np.ndarray) -> Rollouts:
        """The rollouts at positions ``which`` (an index array into this set, ascending)."""
        root = self._parent or self
        out = Rollouts(None, self.index[which], self.times, self._last[:, which], root)
        out.source = (self, which)
        return out

    def command(self, position: int) -> tuple[float, float]:
        """(v, w) of the rollout at ``position`` of this set."""
        root = self._parent or self
        return root._command_at(int(self.index[position]))

    def _command_at(self, index: int) -> tuple[float, float]:
        v, w = self.commands[index]
        return float(v), float(w)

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


def _positions(n: int) -> np.ndarray:
    """0 .. n-1 (read-only, shared: the index of every full rollout set of that size)."""
    out = _POSITIONS.get(n)
    if out is None:
        out = _POSITIONS[n] = np.arange(n)
        out.flags.writeable = False
    return out


_POSITIONS: dict[int, np.ndarray] = {}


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
    angular sample and time) describe all V × W × K poses. Only their last column (the final
    poses) is computed up front; A and B (``ab``) on first use. The obstacle check exploits
    the factoring: a box around the robot that holds every pose (the sector the arcs can
    reach) free of inscribed cells and on the map clears every rollout at once; otherwise the
    poses of one (w, t) lie on a segment as v varies, whose cell bounding box is tested against
    inscribed cells with a summed-area table, and only segments that touch one are looked up
    pose by pose.
    """

    __slots__ = ("x0", "y0", "th0", "vs", "ws", "th", "_inv_w", "_trig_last", "_ab")

    def __init__(self, pose, vs: np.ndarray, ws: np.ndarray, t: np.ndarray) -> None:
        x0, y0, th0 = pose
        w_safe = np.where(np.abs(ws) < 1e-6, 1e-6, ws)
        th = th0 + w_safe[:, None] * t[None, :]
        inv_w = (1.0 / w_safe)[:, None]
        self.x0, self.y0, self.th0, self.vs, self.ws, self.th = x0, y0, th0, vs, ws, th
        self._inv_w = inv_w
        self._ab = None
        # the last column of A and B: the same operations as ``ab`` does on every column
        final = th[:, -1]
        trig = np.empty((2, len(ws)))
        np.cos(final, out=trig[0])
        np.sin(final, out=trig[1])
        self._trig_last = trig  # (cos, sin) of the final yaws
        ab_last = np.empty((2, len(ws)))
        np.subtract(trig[1], math.sin(th0), out=ab_last[0])
        np.subtract(math.cos(th0), trig[0], out=ab_last[1])
        ab_last *= inv_w[:, 0]
        n_v, n_w = len(vs), len(ws)
        last = np.empty((3, n_v * n_w))
        grid = last.reshape(3, n_v, n_w)  # views of the rows, v-major (the sample order)
        np.multiply(vs[:, None], ab_last[:, None, :], out=grid[:2])
        grid[0] += x0
        grid[1] += y0
        grid[2] = final  # the same yaws for every v
        super().__init__(None, _positions(n_v * n_w), t, last)

    @property
    def ab(self) -> np.ndarray:
        """(2, W, K): A = (sin th - sin th0) / w and B = (cos th0 - cos th) / w."""
        if self._ab is None:
            ab = np.empty((2, *self.th.shape))
            a, b = ab
            np.sin(self.th, out=a)
            a -= math.sin(self.th0)
            a *= self._inv_w
            np.cos(self.th, out=b)
            np.subtract(math.cos(self.th0), b, out=b)
            b *= self._inv_w
            self._ab = ab
        return self._ab

    @property
    def a(self) -> np.ndarray:
        return self.ab[0]

    @property
    def b(self) -> np.ndarray:
        return self.ab[1]

    def reach_box(self, margin: float = 1e-6) -> tuple[float, float, float, float] | None:
        """World (xmin, ymin, xmax, ymax) holding every pose of every rollout (None: not
        bounded cheaply: reversing samples or huge yaws).

        Why it holds: an arc of speed v >= 0 and turn rate w ends after time t on the chord at
        angle th0 + w t / 2 (while |w t| < 2π), at most v t long; so every pose lies in the
        sector of radius max(v) · max(t) between th0 + min(w, 0) · max(t) / 2 and
        th0 + max(w, 0) · max(t) / 2.
        ``margin`` (1 µm) covers the rounding of the computed poses (below 1e-8 m while
        |th| < 100 rad and |w| >= 1e-6, the floor the poses use).
        """
        vs, ws, t_max = self.vs, self.ws, float(self.times[-1])
        if not len(vs) or float(vs[0]) < 0.0 or abs(self.th0) > 100.0 or t_max > 100.0:
            return None
        w_lo = min(float(ws[0]), 0.0) - 1e-6  # (the poses use |w| >= 1e-6)
        w_hi = max(float(ws[-1]), 0.0) + 1e-6
        if max(-w_lo, w_hi) * t_max >= 2.0 * math.pi:  # a chord may point backwards: no sector
            return None
        reach = float(vs[-1]) * t_max + margin
        lo = self.th0 + w_lo * t_max / 2.0 - 1e-9
        hi = self.th0 + w_hi * t_max / 2.0 + 1e-9
        xs = [0.0, math.cos(lo), math.cos(hi)]
        ys = [0.0, math.sin(lo), math.sin(hi)]
        k = math.ceil(lo / (math.pi / 2.0))
        while k * (math.pi / 2.0) <= hi:  # the axis directions inside the sector
            xs.append((1.0, 0.0, -1.0, 0.0)[k % 4])
            ys.append((0.0, 1.0, 0.0, -1.0)[k % 4])
            k += 1
        cx, cy = (min(xs), max(xs)), (min(ys), max(ys))
        return (
            self.x0 + reach * cx[0] - margin,
            self.y0 + reach * cy[0] - margin,
            self.x0 + reach * cx[1] + margin,
            self.y0 + reach * cy[1] + margin,
        )

    def _all_commands(self) -> np.ndarray:
        return _grid_commands(self.vs, self.ws)

    def _headings(self) -> tuple[np.ndarray, np.ndarray]:
        out = np.empty((2, len(self.vs), len(self.ws)))
        out[:] = self._trig_last[:, None, :]  # the final yaw depends on w only
        return out[0].reshape(-1), out[1].reshape(-1)

    def _pose_arrays(self):
        v = self.vs[:, None, None]
        n = len(self.vs) * len(self.ws)
        xs = (self.x0 + v * self.a[None]).reshape(n, -1)
        ys = (self.y0 + v * self.b[None]).reshape(n, -1)
        return xs, ys, np.tile(self.th, (len(self.vs), 1))

    def _command_at(self, index: int) -> tuple[float, float]:
        i, j = divmod(index, len(self.ws))  # without building the (N, 2) grid
        return float(self.vs[i]), float(self.ws[j])

    def _trajectory(self, index: int) -> np.ndarray:
        i, j = divmod(index, len(self.ws))
        v = self.vs[i]
        th = self.th[j]
        if self._ab is not None:
            a, b = self._ab[:, j]
        else:  # row j of ``ab`` alone: the same operations on the same inputs
            a = np.sin(th)
            a -= math.sin(self.th0)
            a *= self._inv_w[j]
            b = np.cos(th)
            np.subtract(math.cos(self.th0), b, out=b)
            b *= self._inv_w[j]
        out = np.empty((len(self.times), 3))
        out[:, 0] = self.x0 + v * a
        out[:, 1] = self.y0 + v * b
        out[:, 2] = th
        return out

    def inscribed_and_last_cost(self, costmap) -> tuple[np.ndarray, np.ndarray]:
        data = costmap.data
        rows, cols = data.shape
        inv = 1.0 / costmap.resolution
        ox, oy = costmap.origin_x, costmap.origin_y
        box = self.reach_box()
        if box is not None:
            # cells are floor((x - origin) / resolution), monotonic in x: the box's corner
            # cells bound the cells of every pose
            c0, r0 = math.floor((box[0] - ox) * inv), math.floor((box[1] - oy) * inv)
            c1, r1 = math.floor((box[2] - ox) * inv), math.floor((box[3] - oy) * inv)
            if (
                c0 >= 0 and r0 >= 0 and c1 < cols and r1 < rows
                and not (data[r0 : r1 + 1, c0 : c1 + 1] >= INSCRIBED).any()
            ):  # fmt: skip
                return np.zeros(len(self.index), dtype=bool), self._last_cost(data, ox, oy, inv)
        return self._inscribed_and_last_cost(data, ox, oy, inv)

    def _last_cost(self, data: np.ndarray, ox: float, oy: float, inv: float) -> np.ndarray:
        """Costs under the last poses, all on the map (the same cells as ``_lookup``'s)."""
        at = self._last[:2] - np.array((ox, oy))[:, None]
        at *= inv
        np.floor(at, out=at)
        cell = at.astype(np.intp)
        flat = cell[1] * data.shape[1]
        flat += cell[0]
        return data.take(flat).astype(np.float64)

    def _inscribed_and_last_cost(self, data: np.ndarray, ox: float, oy: float, inv: float):
        """The segment-box check (see the class docstring)."""
        vs = self.vs
        rows, cols = data.shape
        p0 = np.array((self.x0, self.y0))[:, None, None]
        ends_a = vs[0] * self.ab
        ends_a += p0
        ends_b = vs[-1] * self.ab
        ends_b += p0
        # cell boxes of the segments over v of every (w, t): box[0] = (col, row) lows, box[1] highs
        box = np.empty((2, *self.ab.shape))
        np.minimum(ends_a, ends_b, out=box[0])
        np.maximum(ends_a, ends_b, out=box[1])
        box -= np.array((ox, oy))[:, None, None]
        box *= inv
        np.floor(box, out=box)
        cells = box.astype(np.intp)
        (c_lo, r_lo), (c_hi, r_hi) = cells
        c_min, r_min = cells[0].reshape(2, -1).min(axis=1).tolist()
        c_max, r_max = cells[1].reshape(2, -1).max(axis=1).tolist()
        # every pose lies in its segment's box (rounding is monotonic): inside the map when all are
        on_map = c_min >= 0 and r_min >= 0 and c_max < cols and r_max < rows
        unclean = None if on_map else (c_lo < 0) | (r_lo < 0) | (c_hi >= cols) | (r_hi >= rows)
        c0, c1 = max(c_min, 0), min(c_max, cols - 1)
        r0, r1 = max(r_min, 0), min(r_max, rows - 1)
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
                touched = (sat[rh, ch] - sat[rl, ch] - sat[rh, cl] + sat[rl, cl]) > 0
                unclean = touched if unclean is None else unclean | touched
        n_v, n_w = len(vs), len(self.ws)
        illegal = np.zeros((n_v, n_w), dtype=bool)
        if unclean is not None:
            jj, kk = np.nonzero(unclean)
            if len(jj):
                v = vs[:, None]
                cost = _lookup(data, ox, oy, inv, self.x0 + v * self.a[jj, kk], self.y0 + v * self.b[jj, kk])
                bad = cost >= INSCRIBED
                starts = np.flatnonzero(np.concatenate(([True], jj[1:] != jj[:-1])))
                illegal[:, jj[starts]] = np.logical_or.reduceat(bad, starts, axis=1)
        if on_map:  # the last poses too: no clipping to the map needed
            return illegal.ravel(), self._last_cost(data, ox, oy, inv)
        last = _lookup(data, ox, oy, inv, self._last[0], self._last[1])
        return illegal.ravel(), last.astype(np.float64)
