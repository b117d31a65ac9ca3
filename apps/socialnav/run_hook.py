"""``plansys run domains/social_nav.pddl problems/approach.pddl``: the embedded world provider.

Why a provider: ``plansys run`` (owned by the executor) binds actions to executor plugins
and asks registered *world providers* for the object executors receive as
``context.skills`` (see :mod:`plansys.cli.run_cmd`). This provider recognises the
social-navigation domain (``social_nav``: types robot, person, waypoint) and builds the
embedded world on the run's clock, already stepping, so the four social executors drive
the navigation skill; every other installed skill plugin is created too (a user's new
skill is then available to its executor). Any other domain is not its business (returns None).
A problem with ``request`` objects (problems/dialog.pddl) is scenario 2: the world gets the
study's dialog script, a :class:`~plansys.apps.socialnav.dialog_bridge.DialogBridge` writes
each request into ``pe`` (in a performer process: its copy, forwarded to the executor's
knowledge base), and ``world.keep_alive()`` keeps the run going while the dialog lasts.

Registration: entry point ``social_nav = "plansys.apps.socialnav.run_hook:social_world_provider"``
in group ``plansys.worlds``, or ``run_cmd.register_world_provider(social_world_provider)``.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

NEEDED_TYPES = {"robot", "person", "waypoint"}


def social_world_provider(de: Any, pe: Any, clock: Any, args: argparse.Namespace | None = None) -> Any:
    """The SocialWorld for a social_nav problem, or None for other domains."""
    if de.name != "social_nav" or not NEEDED_TYPES <= set(de.types()):
        return None
    from plansys.apps.socialnav.world_setup import HOME, SIM_PERSON, build_world

    controller = getattr(args, "controller", None) or "dwb"
    seed = int(getattr(args, "seed", None) or 0)
    yaw = getattr(args, "person_yaw", None)
    from plansys.skills_api import SkillRegistry

    registry = SkillRegistry.discover()  # every installed skill plugin, e.g. a user's "speaker"
    insts = pe.instances()
    dialog = "request" in insts.values()  # scenario 2 (problems/dialog.pddl): the person talks
    from plansys.skills.dialog import STUDY_SPACING_S, study_script

    world = build_world(
        controller,
        seed=seed,
        person_yaw=math.pi if yaw is None else float(yaw),
        clock=clock,
        skills=registry.names(),
        registry=registry,
        dialog_script=study_script() if dialog else None,
    )
    people = sorted(n for n, t in insts.items() if t == "person")
    if len(people) != 1:
        from plansys.errors import ConfigError

        raise ConfigError(
            f"the embedded social world has exactly one person; the problem declares {len(people)} "
            f"({', '.join(people) or 'none'})"
        )
    world.people = {people[0]: SIM_PERSON}
    robots = sorted(n for n, t in insts.items() if t == "robot")
    if robots:
        world.robot = robots[0]
    world.waypoints = {n: HOME for n, t in insts.items() if t == "waypoint" and n == "home"}
    if dialog:  # requests -> facts and goals in the knowledge base this provider was given
        from plansys.apps.socialnav.dialog_bridge import DialogBridge

        world.bridge = DialogBridge(world, pe)

        def keep_alive() -> bool:  # as scenarios.dialog_trial: the dialog, then one spacing
            if not world.dialog.finished:
                return True
            return bool(world.requests) and world.now() < world.requests[-1][0] + STUDY_SPACING_S

        world.keep_alive = keep_alive  # plansys run goes on while it holds (cli.run_mission)
    world.start()
    world.mission_started()
    return world


def register() -> None:
    """Register the provider with ``plansys run`` in this process."""
    from plansys.cli import run_cmd

    run_cmd.register_world_provider(social_world_provider)
