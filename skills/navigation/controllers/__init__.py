"""The two local controllers of the navigation skill, DWB and TEB, behind one interface.

Usage (the contract in the task and in docs/architecture.md)::

    from plansys.skills.navigation.controllers import make_controller
    ctrl = make_controller("dwb" | "teb", **overrides)
    ctrl.limits                     # Limits(max_vel_x, min_vel_x, max_vel_theta, acc_lim_x, acc_lim_theta)
    ctrl.reset()                    # on every new goal
    v, w = ctrl.compute_velocity(pose=(x, y, yaw), velocity=(v, w), path=(N, 2) array,
                                 goal=(x, y, yaw), costmap=Costmap2D, dt=period)
    ctrl.last_status                # ControllerStatus: following / rotating_to_goal /
                                    # succeeded / blocked / stuck

This module imports nothing heavy; numpy (and scipy for TEB) load with the controller.
"""

from __future__ import annotations

from .base import ControllerStatus, Limits

__all__ = ["make_controller", "ControllerStatus", "Limits", "CONTROLLERS"]

CONTROLLERS = ("dwb", "teb")


def make_controller(kind: str, **overrides):
    """A fresh controller of ``kind`` ("dwb" or "teb") with its study defaults.

    ``overrides`` set any field of :class:`~.dwb.DWBConfig` / :class:`~.teb.TEBConfig`
    (e.g. ``vx_samples=40``) or of :class:`Limits` given at top level
    (e.g. ``max_vel_x=0.25``). Unknown kinds or settings raise ``ConfigError``.
    """
    from plansys.errors import ConfigError

    from .base import apply_overrides

    key = str(kind).strip().lower()
    if key == "dwb":
        from .dwb import DWBConfig, DWBController

        cfg = DWBConfig()
        apply_overrides(cfg, overrides)
        return DWBController(cfg)
    if key == "teb":
        from .teb import TEBConfig, TEBController

        cfg = TEBConfig()
        apply_overrides(cfg, overrides)
        return TEBController(cfg)
    raise ConfigError(f"unknown local controller {kind!r}; choose one of: {', '.join(CONTROLLERS)}")
