"""DWB: the dynamic-window local planner (Nav2's dwb_core), its critics chosen by name.

Each cycle: sample (v, w) on a grid over the velocity window reachable within one control
period (plus v = 0 and w = 0 whenever reachable), roll every sample out for ``sim_time``
seconds at constant velocity (closed-form unicycle arcs, all at once in numpy:
:mod:`.rollouts`), score each rollout with Σ scale · critic (:mod:`.dwb_scoring`), and command
the cheapest legal one; with none legal, brake and report ``BLOCKED`` (Nav2 throws
NoLegalTrajectories). The critics are plugins of the entry-point group ``plansys.dwb_critics``
(:mod:`.critics`); :data:`STUDY_CRITICS` are the study's set and scales, the default.

Differences from Nav2 worth knowing: rollouts hold the sampled velocity from t = 0 (Nav2
ramps to it within the first step; a few centimetres) and are discretised by time
(``time_granularity``), not by distance; inside the xy goal tolerance only critics with
``scores_at_goal`` score by default (``goal_critics="rotate-only"``; Nav2 keeps every critic
in the sum, ``"nav2"``, and at the study's scales GoalAlign's pull on the nose then stops the
final rotation short of the yaw tolerance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import plugins
from ..plugins import PluginSpec
from .base import CommonConfig, ControllerStatus, Limits, LocalController, brake
from .critics import Cycle
from .dwb_scoring import choose
from .local_path import as_path, local_path
from .rollouts import ArcRollouts, FanRollouts

GOAL_CRITICS = ("nav2", "rotate-only")
SCORING_MODES = ("vectorised", "reference")
STUDY_GRID = {"vx_samples": 40, "vtheta_samples": 80}  # the study's DWB velocity samples
FAST_GRID = {"vx_samples": 12, "vtheta_samples": 24}  # the default, ~3x cheaper per cycle
_FORWARD = (("forward_point_distance", 0.1),)  # the study's forward points (Nav2: 0.325 m)
STUDY_CRITICS: tuple[PluginSpec, ...] = (
    PluginSpec("PathDist", 260.0),
    PluginSpec("PathAlign", 260.0, _FORWARD),
    PluginSpec("GoalDist", 20.0),
    PluginSpec("GoalAlign", 20.0, _FORWARD),
    PluginSpec("BaseObstacle", 1.0),
    PluginSpec("RotateToGoal", 32.0),
    PluginSpec("Oscillation", 1.0),
)


def _dwb_limits() -> Limits:
    return Limits(max_vel_x=0.3, min_vel_x=0.0, max_vel_theta=1.5, acc_lim_x=3.0, acc_lim_theta=4.0)


@dataclass(slots=True)
class DWBConfig(CommonConfig):
    """DWB settings. ``critics``: spec text (``plugins.resolve``: ``+NAME:SCALE`` edits the
    defaults) or a sequence of specs and critic factories (a class called with no argument,
    for critics that are not registered); ``goal_critics``: "rotate-only" (default) or "nav2"; ``scoring``:
    "vectorised" (default: factored rollouts, exact pruning) or "reference" (every pose and
    every critic computed, the check of the former). Sample counts: the study's 40 × 80
    (:data:`STUDY_GRID`) or the default, faster 12 × 24 (:data:`FAST_GRID`)."""

    limits: Limits = field(default_factory=_dwb_limits)
    vx_samples: int = 12
    vtheta_samples: int = 24
    sim_time: float = 2.9
    time_granularity: float = 0.2
    local_path_length: float = 1.5
    path_spacing: float = 0.05
    critics: tuple | str = STUDY_CRITICS
    goal_critics: str = "rotate-only"
    scoring: str = "vectorised"


def _window_samples(v0: float, lo: float, hi: float, acc: float, dt: float, count: int) -> np.ndarray:
    """``count`` evenly spaced values over [v0 - acc·dt, v0 + acc·dt] ∩ [lo, hi], plus 0
    when zero is reachable (so stopping and turning in place are always candidates)."""
    a = max(lo, v0 - acc * dt)
    b = min(hi, v0 + acc * dt)
    if b < a:  # current velocity outside the limits: the window collapses onto the limit
        a = b = min(max(v0, lo), hi)
    key = (a, b, count)
    vals = _WINDOWS.get(key)
    if vals is None:
        vals = _linspace(a, b, max(1, int(count))) if b > a else np.array([a])
        if a <= 0.0 <= b and not (vals == 0.0).any():
            at = int(np.searchsorted(vals, 0.0))  # vals ascend: 0 goes where sorting puts it
            vals = np.concatenate((vals[:at], _ZERO, vals[at:]))
        vals.flags.writeable = False  # shared by every cycle with this window
        if len(_WINDOWS) >= _WINDOW_CACHE:
            _WINDOWS.clear()
        _WINDOWS[key] = vals
    return vals


def _linspace(a: float, b: float, count: int) -> np.ndarray:
    """``np.linspace(a, b, count)`` for a < b, the same numbers: i · step + a, the last one b
    (numpy's steps, without its Python-level argument handling)."""
    if count < 2:
        return np.linspace(a, b, count)
    step = (b - a) / (count - 1)
    if step == 0.0:  # numpy's handling of denormal steps
        return np.linspace(a, b, count)
    out = _ramp(count) * step
    out += a
    out[-1] = b
    return out


def _ramp(count: int) -> np.ndarray:
    ramp = _RAMPS.get(count)
    if ramp is None:
        ramp = _RAMPS[count] = np.arange(count, dtype=np.float64)
        ramp.flags.writeable = False
    return ramp


_RAMPS: dict[int, np.ndarray] = {}
_ZERO = np.zeros(1)

# windows seen recently (at cruise speed, or standing still, the window repeats every cycle)
_WINDOWS: dict[tuple[float, float, int], np.ndarray] = {}
_WINDOW_CACHE = 256


class DWBController(LocalController):
    """Dynamic-window controller; see the module docstring.

    ``critics`` (the instances of the current goal), ``last_trajectory`` ((T, 3) rollout of
    the chosen command), ``last_scores`` (each active critic's raw score of it) and
    ``critic_events`` (what the critics counted since construction) are public.
    """

    name = "dwb"
    config_class = DWBConfig

    def __init__(self, config: DWBConfig | None = None, **overrides) -> None:
        super().__init__(config, **overrides)
        cfg = self.config
        from plansys.errors import check_choice

        check_choice("DWB goal-phase critics", cfg.goal_critics, GOAL_CRITICS)
        check_choice("DWB scoring", cfg.scoring, SCORING_MODES)
        if isinstance(cfg.critics, str):
            cfg.critics = plugins.resolve(plugins.CRITICS, cfg.critics, STUDY_CRITICS)
        steps = max(1, int(math.ceil(cfg.sim_time / cfg.time_granularity - 1e-9)))
        self._t = np.linspace(cfg.sim_time / steps, cfg.sim_time, steps)
        self._events: dict[str, int] = {}
        self.critics: list = []
        self._reset_state()

    @property
    def critic_events(self) -> dict[str, int]:
        """Event counts of every critic built so far (e.g. Oscillation's ``plan_reset``)."""
        out = dict(self._events)
        for c in self.critics:
            for k, n in getattr(c, "events", {}).items():
                out[k] = out.get(k, 0) + n
        return out

    def _reset_state(self) -> None:
        self._events = self.critic_events
        self.critics = [
            plugins.build(plugins.CRITICS, c) if isinstance(c, PluginSpec) else c()
            for c in self.config.critics
        ]
        self._debriefs = [c.debrief for c in self.critics if hasattr(c, "debrief")]
        self._plan = None
        self.last_trajectory: np.ndarray | None = None
        self.last_scores: dict[str, float] = {}

    def _command(self, pose, velocity, path, goal, costmap, dt, at_goal):
        cfg: DWBConfig = self.config
        lim = cfg.limits
        if path is not self._plan:  # a new global plan (Nav2: setPlan resets every critic)
            self._plan = path
            for c in self.critics:
                c.reset()
        vs = _window_samples(velocity[0], lim.min_vel_x, lim.max_vel_x, lim.acc_lim_x, dt, cfg.vx_samples)
        ws = _window_samples(
            velocity[1], -lim.max_vel_theta, lim.max_vel_theta, lim.acc_lim_theta, dt, cfg.vtheta_samples
        )
        prune = cfg.scoring == "vectorised"
        rollouts = (FanRollouts if prune else ArcRollouts)(pose, vs, ws, self._t)
        plan = local_path(as_path(path, goal), pose[0], pose[1], cfg.local_path_length, cfg.path_spacing)
        cycle = Cycle(
            pose, velocity, goal, plan, path, costmap, dt, at_goal, lim,
            cfg.xy_goal_tolerance, cfg.yaw_goal_tolerance, getattr(costmap, "people", ()),
        )  # fmt: skip
        active = self.critics
        if at_goal and cfg.goal_critics == "rotate-only":
            active = [c for c in self.critics if getattr(c, "scores_at_goal", False)]
        active = [c for c in active if c.prepare(cycle) is not False]
        best, scores = choose(active, rollouts, prune)
        if best is not None:
            command = rollouts.command(best)
            again = [c.reconsider(cycle, command) for c in active if hasattr(c, "reconsider")]
            if any(again):
                best, scores = choose(active, rollouts, prune)
        if best is None:
            self.last_trajectory = None
            self.last_scores = {}
            for debrief in self._debriefs:
                debrief(cycle, None)
            vb, wb = brake(velocity, lim, dt)
            return vb, wb, ControllerStatus.BLOCKED
        vb, wb = rollouts.command(best)
        self.last_trajectory = rollouts.trajectory(best)
        self.last_scores = scores
        for debrief in self._debriefs:
            debrief(cycle, (vb, wb))
        status = ControllerStatus.ROTATING_TO_GOAL if at_goal else ControllerStatus.FOLLOWING
        return vb, wb, status
