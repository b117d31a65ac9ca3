"""The reader's side of a served mission: the one client of ``shell --attach``,
``monitor --attach`` and the web view.

Why a mirror: reading the mission must cost the mission nothing per question. So a reader
asks once for a snapshot and then follows the change stream, keeping its own copy of the
knowledge base (a :class:`~plansys.problem_expert.ProblemExpert` over the mission's domain)
and of the action records; every read (``get problem predicates`` on 10,000 facts) is
answered from that copy in this process. The copy lags the mission by at most one sampling
period (50 ms); a command's answer says after which batch its change is in the stream, and
:meth:`MissionClient.command` returns only once the copy has it (read your writes).

API::

    from plansys.service.client import MissionClient, find_missions
    client = MissionClient.attach("tcp/127.0.0.1:7450")        # or settings=SessionSettings(...)
    with client.view():                                         # a consistent, up-to-date view
        client.pe.state.facts, client.records, client.plan_started
    client.subscribe(lambda batch: ...)                         # after each applied batch
    answer = client.command("set predicate (robot_at r2d2 kitchen)")  # Answer(ok, out, err)
    client.close()

``find_missions(settings)`` lists the served missions a session sees. A reader that nobody
subscribed to folds the batches only when it is read (:meth:`MissionClient.view`). One
attached with ``follow=False`` (``plansys shell --attach``) is not sampled for at all: it
calls :meth:`MissionClient.refresh` before it reads (one sample, taken when it asks), so a
shell at its prompt costs the mission nothing. Batches that cannot be
applied (a gap in their numbers, a malformed one) make the client ask for a new snapshot;
nothing the mission sends can crash the reader.
"""

from __future__ import annotations

import contextlib
import json
import re
import secrets
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from plansys.errors import ConfigError, PlansysError
from plansys.remote.session import SessionSettings, open_session, undeclare_all
from plansys.service.wire import PROTOCOL, dumps, packed_seq, unpack

__all__ = ["MissionClient", "Answer", "Record", "find_missions", "AttachError"]


_SEQ = re.compile(rb'\{"seq":(\d+)[,}]')  # how the mission writes a batch: its number first


class AttachError(PlansysError):
    """No mission to attach to, or it stopped answering (the message says which)."""


@dataclass(slots=True)
class Record:
    """One action of the mission as the reader sees it (the feed's record and its last row)."""

    index: int
    id: int
    name: str
    args: tuple[str, ...]
    planned_start: float
    duration: float
    revision: int
    state: str = "waiting"
    started: float | None = None
    finished: float | None = None
    completion: float = 0.0
    message: str = ""
    executor: str = ""

    @property
    def label(self) -> str:
        return " ".join((self.name, *self.args))


@dataclass(frozen=True, slots=True)
class Answer:
    """A command's answer: ``ok``, what it printed (``out``), and when it failed the error's
    words (``error``) and the column of the line they are about (``column``, None: the line)."""

    ok: bool
    out: str = ""
    error: str = ""
    column: int | None = None


@dataclass
class _Pending:
    batches: list = field(default_factory=list)


def find_missions(settings: SessionSettings, timeout: float = 3.0, session: Any = None) -> list[str]:
    """The ids of the missions served where ``settings`` reach (waits up to ``timeout``
    for the first one; a little longer for others to show up)."""
    own = session is None
    if own:
        session = open_session(settings)
    keys = settings.keys()
    try:
        t0 = time.monotonic()
        deadline = t0 + timeout
        found: list[str] = []
        while True:
            found = sorted(
                mid
                for r in session.liveliness().get(keys.mission_alive("*/*"), timeout=0.5)
                if r.ok is not None and (mid := keys.parse_mission_alive(str(r.ok.key_expr)))
            )
            now = time.monotonic()
            if found or now >= deadline:
                return found
            if now - t0 > 1.0 and not list(session.info.peers_zid()):
                return []  # nobody at all answers where we connect: no need to wait longer
            time.sleep(0.05)
    finally:
        if own:
            session.close()


class MissionClient:
    """A reader attached to one served mission (module docstring). Build it with
    :meth:`attach`; thread-safe: hold :attr:`lock` to read a consistent view."""

    def __init__(
        self,
        settings: SessionSettings,
        session: Any,
        mission: str,
        owns_session: bool,
        views: bool = False,
        follow: bool = True,
    ) -> None:
        self.settings = settings
        self.wants_views = views
        """Whether this reader asks for plan graphs and world frames (:meth:`attach`)."""
        self.follows = follow
        """Whether the mission samples its stream for this reader (:meth:`attach`)."""
        self.session = session
        self.keys = settings.keys()
        self.mission = mission
        self._owns = owns_session
        owner = settings.member or "local"
        self.reader_id = f"{owner}/{secrets.token_hex(6)}"
        self.lock = threading.RLock()
        self._applied = threading.Condition(self.lock)
        self.seq = -1
        """The last batch folded into the copy."""
        self.received = -1
        """The last batch received in order (folded or waiting in :attr:`_raw`)."""
        self._raw: list[bytes] = []
        self.de: Any = None
        self.pe: Any = None
        self.records: list[Record] = []
        self.plan_started: float | None = None
        self.now: float | None = None
        self.end: tuple | None = None
        self.writes = False
        self.fleet = False
        self.snapshot_data: dict = {}
        self.views: dict = _views({})  # what a viewer draws: graphs, scene, world (plansys.service.views)
        self.alive = True
        self.resyncs = 0
        self.refused = 0
        self._pending: list[dict] | None = []
        self._listeners: list[Callable[[dict], None]] = []
        self._lost = threading.Event()
        k = self.keys
        self._decls = [
            session.declare_subscriber(k.mission_changes(mission), self._on_batch),
            session.liveliness().declare_subscriber(k.mission_alive(mission), self._on_alive),
        ]
        self._token = session.liveliness().declare_token(k.reader_alive(mission, self.reader_id))

    # ------------------------------------------------------------------ attaching
    @classmethod
    def attach(
        cls,
        endpoint: str | None = None,
        *,
        settings: SessionSettings | None = None,
        mission: str | None = None,
        timeout: float = 5.0,
        session: Any = None,
        views: bool = False,
        follow: bool = True,
    ) -> MissionClient:
        """Attach to the mission served at ``endpoint`` (``settings`` say how to connect:
        a fleet member, ``--insecure``...; ``mission``: its id when several are served
        there; ``views``: a viewer, the batches carry plan graphs and world frames,
        :attr:`views`; ``follow=False``: the mission does not sample its stream for this
        reader, which calls :meth:`refresh` before it reads, as an attached shell does before
        each command). Raises :class:`AttachError` when none answers within ``timeout``."""
        if settings is None:
            settings = SessionSettings(connect=[endpoint] if endpoint else [])
        elif endpoint and endpoint not in settings.connect:
            settings.connect.append(endpoint)
        own = session is None
        if own:
            session = open_session(settings)
        try:
            if mission is None:
                found = find_missions(settings, timeout, session)
                where = endpoint or ", ".join(settings.connect) or "here"
                if not found:
                    raise AttachError(
                        f"no mission is served at {where} (start one with `plansys run ... --serve EP`)"
                    )
                if len(found) > 1:
                    raise AttachError(
                        f"{len(found)} missions are served at {where}: name one with --mission ({', '.join(found)})"
                    )
                mission = found[0]
            client = cls(settings, session, mission, own, views, follow)
        except BaseException:
            if own:
                session.close()
            raise
        try:
            client.resync(timeout)
        except BaseException:
            client.close()
            raise
        return client

    def resync(self, timeout: float = 5.0) -> None:
        """Ask for a snapshot and rebuild the copy from it (batches that arrive meanwhile
        are kept and applied after it)."""
        with self.lock:
            self._pending = []
        request = {"protocol": PROTOCOL, "kind": "snapshot", "mission": self.mission}
        if self.wants_views:
            request["views"] = True
        if not self.follows:
            request["follow"] = False
        payload = dumps(request)
        key = self.keys.mission_query(self.mission, "snapshot", self.reader_id)
        data = None
        why = "no answer"
        for reply in self.session.get(key, payload=payload, timeout=timeout):
            if reply.ok is not None:
                data = _json(reply.ok.payload.to_bytes())
                break
            why = reply.err.payload.to_string() if reply.err is not None else why
        if not isinstance(data, dict) or data.get("protocol") != PROTOCOL:
            raise AttachError(
                f"mission {self.mission} gave no snapshot ({why}; in a fleet this member may lack the 'attach' right)"
            )
        self._load(data)

    def _load(self, data: dict) -> None:
        """Rebuild the copy from a snapshot (the same knowledge base object on a resync)."""
        with self.lock:
            try:
                if self.pe is None:
                    from plansys.domain_expert import DomainExpert
                    from plansys.problem_expert import ProblemExpert

                    de = DomainExpert(data["domain"])
                    pe = ProblemExpert(de)
                    pe.load_problem(data["problem"])
                else:
                    de, pe = self.de, self.pe
                kb = data["kb"]
                _restore(pe, kb)
                records = self._records(data.get("records") or [], data.get("rows") or [])
            except (KeyError, TypeError, ValueError, PlansysError) as exc:
                raise AttachError(
                    f"mission {self.mission} sent a snapshot that does not read: {exc}"
                ) from None
            self.de, self.pe = de, pe
            self.records = records
            self.seq = self.received = int(data.get("seq", 0))
            self._raw = []
            self.plan_started = data.get("started")
            self.now = data.get("now")
            self.end = tuple(data["end"]) if data.get("end") else None
            self.writes = bool(data.get("writes"))
            self.fleet = bool(data.get("fleet"))
            self.snapshot_data = {
                k: v for k, v in data.items() if k not in ("kb", "records", "rows", "domain", "problem")
            }
            self.views = _views(data)
            self.metric = kb.get("metric", "")
            self.metric_value = kb.get("metric_value")
            pending, self._pending = self._pending or [], None
            for seq, raw in sorted(pending, key=lambda p: p[0]):
                if seq == self.received + 1:
                    self.received = seq
                    self._raw.append(raw)
            if self._listeners:
                self._drain()
            self._applied.notify_all()

    @staticmethod
    def _records(cols: list, rows: list) -> list[Record]:
        out: list[Record] = []
        if cols:
            for index, aid, name, args, start, duration, rev in zip(*cols):
                out.append(
                    Record(
                        int(index), int(aid), str(name), tuple(args), float(start), float(duration), int(rev)
                    )
                )
        by_index = {r.index: r for r in out}
        for row in rows:
            _row(by_index, row)
        return out

    # ------------------------------------------------------------------ the stream
    def refresh(self, timeout: float = 5.0) -> bool:
        """Make the copy current: a reader that does not follow the stream asks the mission
        for a sample now (a ``sync``) and waits for its batch; a follower's copy is kept
        current by the stream (nothing to do). False: the mission did not answer in time
        (the copy stays as it was: a mission that ended keeps its last state)."""
        if self.follows or not self.alive:
            return True
        payload = dumps({"protocol": PROTOCOL, "kind": "snapshot", "mission": self.mission, "sync": True})
        key = self.keys.mission_query(self.mission, "snapshot", self.reader_id)
        for reply in self.session.get(key, payload=payload, timeout=timeout):
            if reply.ok is not None:
                data = _json(reply.ok.payload.to_bytes())
                seq = data.get("seq") if isinstance(data, dict) else None
                return isinstance(seq, int) and self.wait_for(seq, timeout)
        return False

    def subscribe(self, fn: Callable[[dict], None]) -> Callable[[], None]:
        """Call ``fn(batch)`` after each batch is applied (on Zenoh's thread, lock held);
        with a subscriber every batch is folded as it arrives (a reader attached with
        ``follow=False`` then follows: it asks for a new snapshot that says so)."""
        if not self.follows:
            self.follows = True
            self.resync()
        with self.lock:
            self._drain()
            self._listeners.append(fn)
        return lambda: self._listeners.remove(fn) if fn in self._listeners else None

    def _on_alive(self, sample: Any) -> None:
        import zenoh

        if sample.kind == zenoh.SampleKind.DELETE:
            self.alive = False
            self._lost.set()
            with self.lock:
                self._applied.notify_all()

    def _on_batch(self, sample: Any) -> None:
        raw = sample.payload.to_bytes()
        seq = packed_seq(raw)
        if seq is None:
            m = _SEQ.match(raw)
            if m is None:
                self.refused += 1
                return
            seq = int(m.group(1))
        with self.lock:
            if self._pending is not None:  # a snapshot is on its way: keep it for after
                self._pending.append((seq, raw))
                return
            if seq <= self.received:
                return
            if seq != self.received + 1:  # a batch was lost (Zenoh drops under congestion)
                self._pending = [(seq, raw)]
                threading.Thread(target=self._resync_quietly, daemon=True).start()
                return
            self.received = seq
            self._raw.append(raw)
            if self._listeners:  # someone follows every batch: fold it now
                self._drain()
            self._applied.notify_all()

    def _drain(self) -> None:
        """Fold the batches received and not folded yet (lock held)."""
        raw, self._raw = self._raw, []
        for data in raw:
            batch = _json(data)
            if isinstance(batch, dict) and isinstance(batch.get("seq"), int):
                self._apply(batch)
            else:
                self.refused += 1
                self.seq += 1

    @contextlib.contextmanager
    def view(self) -> Iterator[MissionClient]:
        """Hold :attr:`lock` with every batch received so far folded into the copy: what a
        reader reads inside is consistent and as recent as this process knows."""
        with self.lock:
            self._drain()
            yield self

    def _resync_quietly(self) -> None:
        self.resyncs += 1
        try:
            self.resync()
        except Exception:
            self.alive = False

    def _apply(self, b: dict) -> None:
        """Fold one batch into the copy (lock held). A batch that does not fit is skipped
        whole and counted; the next gap resynchronises."""
        try:
            pe = self.pe
            kb = b.get("kb")
            if kb:
                if kb.get("objects") is not None:
                    objects = {n: t if isinstance(t, str) else tuple(t) for n, t in kb["objects"].items()}
                    pe.universe.set_objects(objects)
                st = pe.state
                for f in kb.get("-", ()):
                    st.remove_fact(tuple(f))
                for f in kb.get("+", ()):
                    st.add_fact(tuple(f))
                for k, v in kb.get("f", ()):
                    st.set_fluent(tuple(k), float(v))
                for k in kb.get("f-", ()):
                    st.set_fluent(tuple(k), None)
                st.touch()
                if kb.get("goal") is not None:
                    goal = kb["goal"]
                    if goal.strip() == "(and)":
                        pe.clear_goal()
                    else:
                        pe.set_goal(goal)
                if kb.get("metric") is not None:
                    self.metric_value = kb["metric"]
            if b.get("new"):
                first, ids, names, argss, starts, durations, revs = b["new"]
                for k, aid in enumerate(ids):
                    self.records.append(
                        Record(
                            first + k,
                            int(aid),
                            str(names[k]),
                            tuple(argss[k]),
                            float(starts[k]),
                            float(durations[k]),
                            int(revs[k]),
                        )
                    )
            if b.get("started") is not None:
                self.plan_started = b["started"]
            if b.get("rows"):
                by_index = {r.index: r for r in self.records}
                for row in b["rows"]:
                    _row(by_index, row)
            if b.get("end"):
                self.end = tuple(b["end"])
            if b.get("now") is not None:
                self.now = b["now"]
            _fold_views(self.views, b)
        except (KeyError, TypeError, ValueError, IndexError, PlansysError):
            self.refused += 1
        self.seq = b["seq"]
        for fn in list(self._listeners):
            try:
                fn(b)
            except Exception:
                pass

    def wait_for(self, seq: int, timeout: float = 5.0) -> bool:
        """Wait until the copy has batch ``seq`` (False: not within ``timeout``, or the
        mission is gone)."""
        deadline = time.monotonic() + timeout
        with self.lock:
            while self.received < seq and self.alive:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._applied.wait(left)
            return self.received >= seq

    # ------------------------------------------------------------------ commands
    def command(self, line: str, timeout: float = 15.0) -> Answer:
        """Send ``line`` (``set``/``remove ...``, ``cancel``, ``replan``) to the mission; its
        answer once the copy has the change. An operator's only way to write."""
        payload = dumps({"protocol": PROTOCOL, "kind": "command", "mission": self.mission, "line": line})
        key = self.keys.mission_query(self.mission, "command", self.reader_id)
        for reply in self.session.get(key, payload=payload, timeout=timeout):
            if reply.ok is not None:
                data = _json(reply.ok.payload.to_bytes())
                if not isinstance(data, dict):
                    break
                seq = data.get("seq")
                if isinstance(seq, int):
                    self.wait_for(seq, timeout=5.0)
                column = data.get("column")
                return Answer(
                    bool(data.get("ok")),
                    str(data.get("out") or ""),
                    str(data.get("error") or ""),
                    column if isinstance(column, int) else None,
                )
            if reply.err is not None:
                err = _json(reply.err.payload.to_bytes())
                msg = err.get("error") if isinstance(err, dict) else reply.err.payload.to_string()
                return Answer(False, "", str(msg))
        if not self.alive:
            return Answer(False, "", f"mission {self.mission} is gone")
        hint = (
            " (in a fleet: this member may lack the 'operate' right, and its commands never reach the mission)"
            if self.settings.fleet is not None
            else ""
        )
        return Answer(False, "", f"mission {self.mission} did not answer within {timeout:g} s{hint}")

    # ------------------------------------------------------------------ the plan
    def current_plan(self) -> list[Record]:
        """The actions of the mission's latest plan, in planned order (lock held or not)."""
        with self.view():
            if not self.records:
                return []
            rev = max(r.revision for r in self.records)
            return sorted(
                (r for r in self.records if r.revision == rev), key=lambda r: (r.planned_start, r.index)
            )

    def close(self) -> None:
        undeclare_all([self._token, *self._decls])
        if self._owns:
            try:
                self.session.close()
            except Exception:
                pass

    def __enter__(self) -> MissionClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _json(payload: bytes) -> Any:
    """The JSON of a (maybe packed) payload, or None when it is not."""
    try:
        return json.loads(unpack(payload))
    except (ValueError, UnicodeDecodeError):
        return None


def _views(data: dict) -> dict:
    """A snapshot's viewer parts: ``{"graphs": {revision: graph}, "scene", "world"}``."""
    views: dict = {"graphs": {}, "scene": None, "world": None}
    for graph in data.get("graphs") or ():
        _fold_views(views, {"graph": graph})
    _fold_views(views, {"scene": data.get("scene"), "world": data.get("world")})
    return views


def _fold_views(views: dict, b: dict) -> None:
    """A batch's viewer parts into ``views`` (a graph ``[revision, first id, edges, size]``,
    a frame or a scene that is not a dict is not one: left out)."""
    g = b.get("graph")
    if isinstance(g, list) and len(g) == 4 and all(isinstance(g[i], int) for i in (0, 1, 3)):
        if isinstance(g[2], dict):
            views["graphs"][g[0]] = g
    for key in ("scene", "world"):
        if isinstance(b.get(key), dict):
            views[key] = b[key]


def _restore(pe: Any, kb: dict) -> None:
    """Make ``pe`` the snapshot's knowledge (objects, facts, fluents, goal)."""
    from plansys.problem_expert import KnowledgeSnapshot

    objects = {n: t if isinstance(t, str) else tuple(t) for n, t in kb["objects"].items()}
    facts = frozenset(tuple(f) for f in kb["facts"])
    fluents = {tuple(k): float(v) for k, v in kb["fluents"]}
    pe.restore(
        KnowledgeSnapshot(pe.name, objects, facts, fluents, pe.goal, pe.snapshot().timed_literals, pe.metric)
    )
    goal = kb.get("goal") or "(and)"
    if goal.strip() == "(and)":
        pe.clear_goal()
    else:
        pe.set_goal(goal)


def _row(by_index: dict, row: list) -> None:
    i, state, started, finished, completion, message, executor, _held = row
    r = by_index.get(i)
    if r is None:
        return
    r.state, r.started, r.finished = str(state), started, finished
    r.completion, r.message, r.executor = float(completion or 0.0), str(message or ""), str(executor or "")


def check_endpoint(endpoint: str | None, settings: SessionSettings) -> None:
    """ConfigError unless there is somewhere to attach (an endpoint or a --config)."""
    if not endpoint and not settings.connect and not settings.config_file:
        raise ConfigError(
            "say where the mission is served: --attach tcp/127.0.0.1:PORT (its --serve endpoint)"
        )
