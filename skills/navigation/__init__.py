"""Human-aware navigation skill in an embedded 2-D world (proxemics, costmaps, DWB and TEB).

Public entry points (imported lazily, so ``import plansys.skills.navigation`` stays cheap):

* ``Simulation(controller="dwb", ...)``: world + costmap + planner + controller, ``step()``;
* ``NavigationSkill`` (``sim.navigation``): ``navigate_to_pose``, ``navigate_to_person``,
  ``set_intimate_radius``, ``adjust_intimate_radius``; returns ``NavHandle``;
* ``run_trial(controller, person_yaw, seed, plot)`` -> ``TrialResult``.
"""

from __future__ import annotations

_LAZY = {
    "Simulation": "simulation",
    "default_people": "simulation",
    "NavigationSkill": "skill",
    "NavHandle": "skill",
    "run_trial": "trial",
    "TrialResult": "trial",
    "World": "world",
    "Person": "people",
    "HOME_POSE": "world",
    "PERSON_POSITION": "world",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"{__name__}.{module}"), name)
