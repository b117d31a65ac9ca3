"""Build the embedded world and the skills of a social mission, on one simulated clock.

Why one object (:class:`SocialWorld`): the PDDL action executors (through
``context.skills``) and the behaviour-tree leaves both need the same things: the skills,
the mapping from PDDL names to world ids (``person1`` -> the simulation's ``person``,
``home`` -> a pose), the clock, the dialog requests heard so far and the reaction-time
probe. Both decision layers get the same instance, so they drive the same code path.

Stepping: ``clock.call_every(sim.dt, world.step)``; one step advances the navigation
simulation by one control period and then every other skill's ``step(now)``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from plansys.apps.socialnav.deliberation import DeliberationClock
from plansys.errors import ConfigError, check_choice

# The study's scene (robot home pose, where the person stands) is defined once, by the
# navigation world whose defaults it is.
from plansys.skills.navigation.world import HOME_POSE as HOME
from plansys.skills.navigation.world import PERSON_POSITION as PERSON_XY


@dataclass(frozen=True, slots=True)
class Scene:
    """Where a scenario happens: the map (None: the house), the robot's home, the person."""

    name: str
    home: tuple[float, float, float]
    person_xy: tuple[float, float]
    map_yaml: str | None = None  # file in plansys.apps.socialnav.maps
    walkers: tuple[tuple[tuple[float, float], ...], ...] = ()  # passers-by: each a loop of waypoints

    def occupancy(self) -> Any:
        if self.map_yaml is None:
            return None
        from importlib.resources import files

        from plansys.skills.navigation.map_io import load_map

        return load_map(Path(str(files("plansys.apps.socialnav.maps").joinpath(self.map_yaml))))


SCENES = {
    "house": Scene("house", HOME, PERSON_XY),
    # Table 2: the smaller room modelled on the study's real-robot scenario (see its generator)
    "small_room": Scene("small_room", (-1.0, -3.0, 0.0), (2.0, -3.0), "small_room.yaml"),
    # robustness: the house with a passer-by walking to and fro along the room at y = -1 m
    # (2 m from the standing person's row; PedSim's social force, speed ~N(1.34, 0.26) m/s drawn
    # from the world seed; a walker crossing the robot's way at that speed runs into it)
    "house_walking": Scene("house_walking", HOME, PERSON_XY, walkers=(((-2.5, -1.0), (4.5, -1.0)),)),
}


def scene_of(name: str) -> Scene:
    try:
        return SCENES[name]
    except KeyError:
        raise ConfigError(f"unknown scene {name!r}; choose one of: {', '.join(SCENES)}") from None


INTERACTION_ENDS = ("neutral", "keep")
"""What a person's activity does when the robot leaves them: back to "default" (neutral:
the cooperation wedge closes) or it keeps the interaction's shape (wedge stays open)."""
ROBOT = "tiago"
PERSON = "person1"  # PDDL name; the simulation calls it "person"
SIM_PERSON = "person"


@dataclass(slots=True)
class ReactionProbe:
    """Wall-clock marks of one mission start (``time.perf_counter()``), first value wins."""

    marks: dict[str, float] = field(default_factory=dict)

    def mark(self, name: str, t: float | None = None) -> None:
        if name not in self.marks:
            self.marks[name] = time.perf_counter() if t is None else t

    def reset(self) -> None:
        self.marks.clear()


_V = TypeVar("_V")


def _named(table: dict[str, _V], name: str, what: str, plural: str) -> _V:
    """``table[name]`` case-insensitively; a ConfigError listing the known names otherwise
    (mission text names people and waypoints, and a typo must say what exists)."""
    try:
        return table[name.lower()]
    except KeyError:
        raise ConfigError(
            f"no {what} {name!r} in this world ({plural}: {', '.join(table) or 'none'})"
        ) from None


class SocialWorld:
    """The skills and the embedded simulation of one mission (see module docstring)."""

    def __init__(
        self,
        sim: Any,
        clock: Any,
        people: dict[str, str],
        waypoints: dict[str, tuple[float, float, float]],
        robot: str = ROBOT,
        performer_rate: float | str = "event",
        interaction_end: str = "neutral",
    ) -> None:
        check_choice("interaction end", interaction_end, INTERACTION_ENDS)
        self.performer_rate = performer_rate
        self.interaction_end = interaction_end
        self.sim = sim
        self.clock = clock
        # the skill as the decision layer reaches it: itself, or over a link with the stack
        # model's dispatch and result delays
        self.navigation = sim.stack.decision_link(sim.navigation, clock)
        self.dialog: Any = None
        self.robot = robot
        self.people = dict(people)
        self.waypoints = dict(waypoints)
        self.skills: dict[str, Any] = {"navigation": self.navigation}
        self.reaction = ReactionProbe()
        self.requests: list[tuple[float, str, str]] = []  # (sim time, kind, PDDL person name)
        self.radius_log: list[tuple[float, str, float]] = []  # (sim time, person, delta) applied
        self.adjusted_requests: set[str] = set()  # PDDL requests whose radius change was made
        self.arrivals: list[dict] = []  # robot pose when each navigation ended
        self._request_listeners: list[Callable[[str, str], None]] = []
        self._tick_requester: Callable[[], None] = lambda: None
        self._timer = None

    # -- names -------------------------------------------------------------------------
    def person_id(self, name: str) -> str:
        return _named(self.people, name, "person", "people")

    def waypoint_pose(self, name: str) -> tuple[float, float, float]:
        return _named(self.waypoints, name, "waypoint", "waypoints")

    def skill(self, name: str) -> Any:
        try:
            return self.skills[name]
        except KeyError:
            raise ConfigError(
                f"no skill {name!r} in this mission (skills: {', '.join(self.skills)})"
            ) from None

    def end_interaction(self, person: str) -> None:
        """The robot leaves ``person``: their activity returns to neutral (unless ``keep``)."""
        if self.interaction_end == "neutral":
            self.sim.world.person(self.person_id(person)).activity = "default"
            self.sim.refresh_costmap()

    def trace(self, event: str, **info: Any) -> None:
        """Instrumentation hook of the social executors and BT leaves (see
        :class:`plansys.executors.social_nav.SocialNavSkills`). A skill request (a
        navigation goal issued, a radius changed) is one ``dispatch`` of the cost model."""
        if event in ("issue", "radius") and isinstance(self.clock, DeliberationClock):
            self.clock.note("dispatch")
        if event in ("issue", "goal_active"):
            self.reaction.mark(event, info.get("t"))
        elif event == "radius":
            self.radius_log.append((self.now(), info["person"], info["delta"]))
        elif event == "arrival":
            self.record_arrival(info["kind"], info["target"], info["status"])

    # -- time --------------------------------------------------------------------------
    def now(self) -> float:
        return self.clock.now()

    def start(self) -> None:
        """Start stepping the world on the clock (idempotent)."""
        if self._timer is None:
            self._timer = self.clock.call_every(self.sim.dt, self.step)
            if isinstance(self.clock, DeliberationClock):
                self.clock.set_world_timer(self._timer)

    def stop(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None

    def step(self) -> None:
        if isinstance(self.clock, DeliberationClock):
            self.clock.world_step(self._step)
        else:
            self._step()

    def _step(self) -> None:
        self.sim.step()
        now = self.clock.now()
        for name, s in self.skills.items():
            if name not in ("navigation", "dialog"):  # both are stepped by the simulation
                fn = getattr(s, "step", None)
                if fn is not None:
                    fn(now)

    # -- trial report (used by ``plansys run``) ------------------------------------------
    def start_report(self) -> None:
        """Start recording the trial's metrics samples (10 Hz) from now on."""
        self._report_wall0 = time.perf_counter()
        self.sim.start_recording()

    def report(self, success: bool) -> dict:
        """The trial's metrics (``TrialMetrics.to_dict``, as ``plansys sim approach --json``), plus reaction times."""
        self.sim.stop_recording()
        wall = time.perf_counter() - getattr(self, "_report_wall0", time.perf_counter())
        end = self.sim.last_navigation_end() if self.dialog is None else None  # τ: to the robot's arrival
        out = {**self.sim.metrics(success, end_time=end).to_dict(), "wall_time_s": wall}
        out.update({k: v for k, v in self.reaction_times().items() if k != "issue_s"})
        return out

    def plot(self, path: str, success: bool) -> str:
        """PNG of the trial (map, costmap with zones and wedges, trajectory, goal poses)."""
        from plansys.skills.navigation.plots import plot_trial
        from plansys.skills.navigation.trial import TrialResult

        person = self.sim.world.people[0] if self.sim.world.people else None
        result = TrialResult(
            controller=getattr(self.sim, "controller_name", "") or "",
            seed=0,
            person_yaw=person.yaw if person else 0.0,
            metrics=self.sim.metrics(success),
            sim_time=self.sim.time,
            wall_time_s=0.0,
            goals=[a["robot"] for a in self.arrivals],
            simulation=self.sim,
        )
        return str(plot_trial(result, path))

    # -- live view (plansys.web: the page's 2-D world) -----------------------------------
    def view_scene(self) -> dict:
        """The static world for a viewer (:func:`plansys.skills.navigation.view.scene`)."""
        from plansys.skills.navigation.view import scene

        return scene(self.sim)

    def view_frame(self, social: bool = False, metrics: bool = False) -> dict:
        """What moves now (:func:`plansys.skills.navigation.view.frame`); call it on the clock's thread."""
        from plansys.skills.navigation.view import frame

        return frame(self.sim, social=social, metrics=metrics)

    # -- journal (plansys run --journal, plansys resume) ----------------------------------
    def journal_state(self) -> dict:
        """What a resumed mission restarts this world from: the robot's pose, each person's
        pose, activity and intimate radius, how far the dialog's script went and the
        simulated time (the rest, costmaps, controllers, walkers' plans, is rebuilt)."""
        r = self.sim.robot
        return {
            "time": float(self.sim.time),
            "robot": [r.x, r.y, r.yaw],
            "people": {p.id: [p.x, p.y, p.yaw, p.activity, p.intimate_radius] for p in self.sim.world.people},
            "dialog": None
            if self.dialog is None
            else {
                "next": int(self.dialog._next),
                "armed_at": float(self.dialog._armed_at),
                "events": [[name, float(t)] for name, t in self.dialog.events],
            },
            "requests": [[t, kind, person] for t, kind, person in self.requests],
            "adjusted": sorted(self.adjusted_requests),
        }

    def restore_journal_state(self, state: dict) -> None:
        """Put the robot and the people back where :meth:`journal_state` saw them (standing
        still: the base stopped with the process) and skip the dialog requests already made
        (the script goes on from the next one, at the same offset from what it waits for:
        the journaled times are moved back by the journaled time, this world starting at 0)
        and keep the requests whose radius change the person's state already holds (an
        action answering one again only re-positions). The dialog bridge picks new request
        objects from the knowledge base, which holds the journaled ones."""
        x, y, yaw = (float(v) for v in state["robot"])
        r = self.sim.robot
        r.x, r.y, r.yaw, r.v, r.w, r.cmd_v, r.cmd_w = x, y, yaw, 0.0, 0.0, 0.0, 0.0
        for pid, (px, py, pyaw, activity, radius) in (state.get("people") or {}).items():
            try:
                p = self.sim.world.person(pid)
            except Exception:
                continue
            p.x, p.y, p.yaw, p.activity, p.intimate_radius = (
                float(px),
                float(py),
                float(pyaw),
                str(activity),
                float(radius),
            )
        shift = float(self.sim.time) - float(state.get("time", 0.0))
        dialog = state.get("dialog")
        if self.dialog is not None and isinstance(dialog, dict):
            d = self.dialog
            d._next = min(int(dialog["next"]), len(d.script))
            d._armed_at = float(dialog["armed_at"]) + shift
            d.events = [(str(name), float(t) + shift) for name, t in dialog.get("events", ())]
        self.requests = [(float(t) + shift, str(k), str(p)) for t, k, p in state.get("requests", ())]
        self.adjusted_requests = {str(q) for q in state.get("adjusted", ())}
        self.sim.refresh_costmap()

    # -- mission hooks -----------------------------------------------------------------
    def mission_started(self, t_wall: float | None = None) -> None:
        """Arm the reaction-time probe and the base's first-command recorder."""
        self.reaction.reset()
        self.sim.robot.reset_first_command()
        self.reaction.mark("start", t_wall)

    def set_tick_requester(self, fn: Callable[[], None]) -> None:
        self._tick_requester = fn

    def request_tick(self) -> None:
        self._tick_requester()

    def reaction_times(self) -> dict[str, float | None]:
        """Seconds from mission start to the goal becoming active / the first command."""
        m = self.reaction.marks
        t0 = m.get("start")
        first = self.sim.robot.first_cmd_wall
        return {
            "first_command_s": (first - t0) if (first is not None and t0 is not None) else None,
            "goal_active_s": (m["goal_active"] - m["issue"])
            if ("goal_active" in m and "issue" in m)
            else None,
            "issue_s": (m["issue"] - t0) if ("issue" in m and t0 is not None) else None,
        }

    # -- dialog ------------------------------------------------------------------------
    def hear(self, kind: str, person: str) -> None:
        """A request from the dialog skill (kind 'move_away' / 'get_close')."""
        kind = kind.lower().replace(" ", "_").replace("-", "_")
        if kind not in ("move_away", "get_close"):
            return
        person = self._pddl_person(person)
        self.requests.append((self.now(), kind, person))
        for fn in list(self._request_listeners):
            fn(kind, person)
        self.request_tick()

    def on_request(self, fn: Callable[[str, str], None]) -> Callable[[], None]:
        self._request_listeners.append(fn)
        return lambda: self._request_listeners.remove(fn) if fn in self._request_listeners else None

    def dialog_finished(self) -> bool:
        """True when no more requests will come (no dialog, or its script is over)."""
        return self.dialog is None or self.dialog.finished

    def _pddl_person(self, person: str) -> str:
        p = str(person).lower()
        for name, sid in self.people.items():
            if p in (name, sid.lower()):
                return name
        return p

    # -- poses -------------------------------------------------------------------------
    def record_arrival(self, kind: str, target: str, status: str) -> None:
        if kind == "approach" and status == "succeeded" and not self.sim.interaction_times:
            self.sim.mark_interaction()  # the interaction begins: d_min at the interaction pose
        r = self.sim.robot
        pid = self.people.get(target)
        person = self.sim.world.person(pid) if pid else None
        self.arrivals.append(
            {
                "t": self.now(),
                "kind": kind,
                "target": target,
                "status": status,
                "robot": (r.x, r.y, r.yaw),
                "person": (person.x, person.y, person.yaw) if person else None,
                "intimate_radius": person.intimate_radius if person else None,
            }
        )


def build_world(
    controller: str = "dwb",
    seed: int = 0,
    person_yaw: float | None = None,
    *,
    dialog_script: Iterable[Any] | None = None,
    skills: Iterable[str] = (),
    skill_config: dict[str, dict] | None = None,
    clock: Any = None,
    dt: float | None = None,
    registry: Any = None,
    nav_config: dict | None = None,
    controller_params: dict | None = None,
    sim_options: dict | None = None,
    performer_rate: float | str = "event",
    interaction_end: str = "neutral",
    scene: str = "house",
) -> SocialWorld:
    """The study's scene: robot at home (−1, −3, 0), one standing person at (2.5, −3).

    ``person_yaw``: the person's heading; None draws it uniformly in [0, 2π) from ``seed``
    (scenario 1 redraws it every trial). ``dialog_script``: (time after start, request)
    pairs for the dialog skill (scenario 2), None for no dialog. ``skills``: extra skill
    plugins (entry-point names) to create as ``cls(world, **skill_config[name])``.
    ``sim_options``: further :class:`Simulation` keyword options (``stop_on_collision``,
    ``person_radius``, ...); ``performer_rate`` and
    ``interaction_end``: see :class:`SocialWorld`.
    """
    from plansys.execution.clock import SimClock
    from plansys.skills.navigation.people import Person
    from plansys.skills.navigation.simulation import Simulation

    if person_yaw is None:
        from plansys.skills.navigation.trial import draw_person_yaw

        person_yaw = draw_person_yaw(seed)
    where = scene_of(scene)
    people = [Person(SIM_PERSON, where.person_xy[0], where.person_xy[1], float(person_yaw))]
    occupancy = where.occupancy()
    world_kw: dict[str, Any] = {}
    if occupancy is not None:
        from plansys.skills.navigation.world import World

        world_kw["world"] = World(occupancy, robot_pose=where.home, people=people, seed=int(seed) % (2**31))
    sim = Simulation(
        controller,
        people=people,
        robot_pose=where.home,
        **world_kw,
        dt=dt,
        seed=int(seed) % (2**31),
        controller_params=controller_params,
        **(sim_options or {}),
    )
    for i, waypoints in enumerate(where.walkers):
        sim.world.add_walker(f"walker{i + 1}", list(waypoints))
    if where.walkers:
        sim.refresh_costmap()
    if nav_config:
        from plansys.skills.navigation.skill import NavigationSkill

        NavigationSkill(sim, **nav_config)  # attaches itself as sim.navigation
    world = SocialWorld(
        sim,
        clock if clock is not None else SimClock(),
        {PERSON: SIM_PERSON},
        {"home": where.home},
        performer_rate=performer_rate,
        interaction_end=interaction_end,
    )
    if dialog_script is not None:
        _attach_dialog(world, list(dialog_script), registry)
    names = [n for n in skills if n not in ("navigation", "dialog")]
    if names:
        from plansys.skills_api import SkillRegistry

        reg = registry or SkillRegistry.discover()
        for n in names:
            world.skills[n] = reg.create(n, world, **(skill_config or {}).get(n, {}))
    return world


def _attach_dialog(world: SocialWorld, script: list[tuple[float, str]], registry: Any) -> None:
    """Create the dialog skill with the scripted requests and route them to ``world.hear``."""
    from plansys.apps.socialnav.dialog_bridge import make_dialog_skill

    world.dialog = make_dialog_skill(world, script, registry)
    world.skills["dialog"] = world.dialog
