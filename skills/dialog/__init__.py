"""The dialog skill: a scripted person who asks the robot to "move away" or "get close".

Why scripted: the study's second scenario is a fixed dialogue (the person asks twice to
move away, then three times to get close) and the interesting part is how the decision
layer reacts. The skill emits each request as an event; the mission layer subscribes
(``subscribe(callback)``) and decides what to do (the adaptive robot changes the intimate
radius and re-positions, the ignoring robot does nothing).

Script entries fire *in order*; entry i is armed when entry i-1 has fired (entry 0 at
start). An armed entry fires either at an absolute sim time (``at``) or ``delay`` seconds
after the first occurrence, at or after arming, of an event (``after``):

* ``"start"``: the skill's creation;
* ``"request"``: the previous request (so "every 5 s" needs no navigation at all);
* ``"interaction_pose_reached"``: an approach navigation to this person succeeded; the
  skill detects it itself from the simulation's navigation handles;
* any other name the mission layer reports with :meth:`DialogSkill.notify`.

With a navigation ``Simulation`` as ``world`` the skill steps itself after every
simulation step; calling :meth:`step` too (the skills contract) is harmless.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from plansys.skills.navigation.requests import RADIUS_DELTA  # the study's +0.2 / -0.1 m

KINDS = ("move_away", "get_close")
REACHED = "interaction_pose_reached"


@dataclass(frozen=True, slots=True)
class DialogRequest:
    """One request of the person: ``kind`` "move_away" | "get_close", at sim time ``t``."""

    kind: str
    person_id: str
    t: float
    index: int  # position in the script (0-based; -1 for unscripted ``say``)

    @property
    def radius_delta(self) -> float:
        """The intimate-radius change the study's adaptive robot applies for this request."""
        return RADIUS_DELTA[self.kind]


@dataclass(frozen=True, slots=True)
class ScriptEntry:
    kind: str
    at: float | None = None  # absolute sim time
    after: str | None = None  # event name
    delay: float = 0.0

    def __post_init__(self) -> None:
        from plansys.errors import ConfigError, check_choice

        check_choice("dialog request", self.kind, KINDS)
        if (self.at is None) == (self.after is None):
            raise ConfigError(
                f"dialog request {self.kind!r} needs exactly one of 'at' (sim time) or 'after' (event)"
            )
        if self.delay < 0:
            raise ConfigError(f"dialog request {self.kind!r}: delay must be >= 0, got {self.delay}")


STUDY_FIRST_DELAY_S = 5.0
STUDY_SPACING_S = 15.0


def study_script(
    first_delay: float = STUDY_FIRST_DELAY_S, spacing: float = STUDY_SPACING_S
) -> list[ScriptEntry]:
    """Scenario 2: twice "move away", then three times "get close".

    The first request comes ``first_delay`` s after the robot reached the interaction pose,
    every next one ``spacing`` s after the previous request, so the adaptive and the
    ignoring robot hear the requests at the same times (the ignoring robot never reaches a
    pose again, so a script keyed on arrivals would stall for it). The study does not
    publish its timing; 15 s leaves the adaptive robot time to re-position (a 0.2 m step
    takes 3–8 s) and then stay, so each interaction window measures a settled pose.
    """
    kinds = ["move_away", "move_away", "get_close", "get_close", "get_close"]
    return [ScriptEntry(kinds[0], after=REACHED, delay=float(first_delay))] + [
        ScriptEntry(k, after="request", delay=float(spacing)) for k in kinds[1:]
    ]


def _entry(obj: Any) -> ScriptEntry:
    if isinstance(obj, ScriptEntry):
        return obj
    if isinstance(obj, dict):
        return ScriptEntry(**obj)
    return ScriptEntry(*obj)


class DialogSkill:
    """A scripted person; constructed as ``DialogSkill(world, person_id=..., script=[...])``."""

    name = "dialog"

    def __init__(
        self, world: Any = None, person_id: str = "person", script: Iterable[Any] = (), **config: Any
    ) -> None:
        self.world = world
        self.person_id = person_id
        self.script = [_entry(e) for e in script]
        self.config = dict(config)
        self.requests: list[DialogRequest] = []
        self.events: list[tuple[str, float]] = []
        self._subscribers: list[Callable[[DialogRequest], None]] = []
        self._next = 0
        self._armed_at = self._now()
        self._seen_handles: set[int] = set()
        self.notify("start", self._armed_at)
        hook = getattr(world, "add_step_hook", None)
        if hook is not None:
            hook(self.step)

    def _now(self) -> float:
        return float(getattr(self.world, "time", 0.0) or 0.0)

    # -- API -----------------------------------------------------------------------
    def subscribe(self, callback: Callable[[DialogRequest], None]) -> Callable[[], None]:
        """Call ``callback(request)`` for every request; returns an unsubscribe function."""
        self._subscribers.append(callback)

        def unsubscribe() -> None:
            if callback in self._subscribers:
                self._subscribers.remove(callback)

        return unsubscribe

    def notify(self, event: str, t: float | None = None) -> None:
        """Report that ``event`` happened at sim time ``t`` (default: now)."""
        self.events.append((event, self._now() if t is None else float(t)))

    def say(self, kind: str, t: float | None = None) -> DialogRequest:
        """Emit an unscripted request now (does not consume the script)."""
        from plansys.errors import check_choice

        check_choice("dialog request", kind, KINDS)
        return self._emit(kind, self._now() if t is None else float(t), -1)

    @property
    def finished(self) -> bool:
        return self._next >= len(self.script)

    def next_due(self) -> float | None:
        """Sim time at which the armed entry fires, when already determined."""
        if self.finished:
            return None
        e = self.script[self._next]
        if e.at is not None:
            return max(e.at, self._armed_at)
        for name, t in self.events:
            if name == e.after and t >= self._armed_at - 1e-9:
                return t + e.delay
        return None

    def step(self, now: float | None = None) -> None:
        """Detect navigation events, then fire every entry that is due at ``now``."""
        now = self._now() if now is None else float(now)
        self._watch_navigation()
        while not self.finished:
            due = self.next_due()
            if due is None or due > now + 1e-9:
                return
            self._next += 1
            self._armed_at = due
            self._emit(self.script[self._next - 1].kind, due, self._next - 1)

    def close(self) -> None:
        self._subscribers.clear()

    # -- internals -----------------------------------------------------------------------
    def _emit(self, kind: str, t: float, index: int) -> DialogRequest:
        req = DialogRequest(kind, self.person_id, t, index)
        self.requests.append(req)
        self.notify("request", t)
        for cb in list(self._subscribers):
            cb(req)
        return req

    def _watch_navigation(self) -> None:
        nav = getattr(self.world, "navigation", None)
        for h in getattr(nav, "history", ()):
            if id(h) in self._seen_handles or h.status == "active":
                continue
            self._seen_handles.add(id(h))
            if (
                h.kind == "person"
                and h.target == self.person_id
                and h.mode == "approach"
                and h.status == "succeeded"
            ):
                self.notify(REACHED, h.end_time if h.end_time is not None else self._now())
