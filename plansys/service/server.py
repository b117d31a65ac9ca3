"""A mission served over Zenoh: ``plansys run ... --serve EP`` and the shell's ``serve EP``.

Why a service beside the mission and not in it: the mission must not slow down because
someone looks. The service reads the mission only through its sampled feed
(:class:`~plansys.service.feed.ServiceFeed`: at most 20 samples a second while a reader
follows the stream, one when an attached shell asks before a command (a ``sync``), nothing
otherwise) and answers readers from Zenoh's threads; the one thing it
asks of the mission's own thread is a command's run (a write must be made where the
knowledge base is owned, as the mission's own terminal would make it).

Sessions, identities and rights are the remote performers' (:mod:`plansys.remote.session`):
without a fleet the service listens on loopback only (``--insecure`` for more) and every
local process may read; commands are taken only when the mission owner says so
(``writes``: ``--serve-writes``), since on loopback nothing tells one local process from
another. In a fleet (``--fleet DIR/<id>``) every member's Zenoh enforces the fleet's rights
(:mod:`plansys.remote.rights`): ``attach`` to read, ``operate`` to command; a member
without them never reaches this process. Every request is untrusted input: validated
whole (:mod:`plansys.service.wire`), and what is refused is counted by kind, logged once
then summarised (:class:`~plansys.remote.refusals.Refusals`).
"""

from __future__ import annotations

import logging
import secrets
import threading
from typing import Any

from plansys.remote.refusals import Refusals
from plansys.remote.session import SessionSettings, answering, open_session, undeclare_all
from plansys.service.feed import ServiceFeed
from plansys.service.wire import (
    PROTOCOL,
    CommandRequest,
    Refused,
    SnapshotRequest,
    dumps,
    pack,
    parse_request,
)

__all__ = ["MissionService", "skeleton_problem"]

log = logging.getLogger("plansys.service")
COMMAND_WAIT = 10.0
"""Seconds a command waits for the mission's thread to take it."""


def skeleton_problem(pe: Any) -> str:
    """The problem as PDDL without its initial facts and fluents (a snapshot carries those):
    its objects, timed literals, goal and metric, cheap for a reader to read."""
    from dataclasses import replace

    from plansys.pddl.writer import write_problem

    return write_problem(replace(pe.to_problem(), init_facts=frozenset(), init_fluents={}), pe.de.domain)


class MissionService:
    """Serve one mission (its host: :class:`~plansys.service.host.RunHost` or the shell's).

    ``settings``: the Zenoh session (``listen`` is where readers connect); ``writes``: take
    commands without a fleet. :attr:`mission_id` is what readers name it by."""

    def __init__(self, host: Any, settings: SessionSettings, writes: bool = False) -> None:
        from plansys.pddl.writer import write_domain

        self.host = host
        self.settings = settings
        self.keys = settings.keys()
        self.session = open_session(settings)
        owner = settings.member or "local"
        self.mission_id = f"{owner}/{secrets.token_hex(6)}"
        self.fleet = settings.fleet is not None
        self.writes = bool(writes) or self.fleet
        self.refusals = Refusals(log, owner=f"mission {self.mission_id}")
        self.domain_text = write_domain(host.de.domain)
        self.problem_text = skeleton_problem(host.pe)
        self._readers: set[str] = set()
        self._lock = threading.Lock()
        self.commands = 0
        k, mid, s = self.keys, self.mission_id, self.session
        self._pub = s.declare_publisher(k.mission_changes(mid), congestion_control=_drop())
        self.feed = ServiceFeed(host.pe, self._publish, pack)
        from plansys.service.views import ViewSampler

        # what plansys view --attach draws, made only while such a viewer is attached
        self.feed.views = ViewSampler(getattr(host, "world", None), wanted=False)
        self._viewers: set[str] = set()
        self._followers: set[str] = set()  # readers that follow the stream: the feed samples for them
        if getattr(host, "clock", None) is not None:
            self.feed.follow_clock(host.clock)
        self._decls = [
            s.declare_queryable(k.mission_query(mid, "snapshot"), self._on_snapshot),
            s.declare_queryable(k.mission_query(mid, "command"), self._on_command),
            s.liveliness().declare_subscriber(k.reader_alive(mid, "*/*"), self._on_reader, history=True),
        ]
        self._token = s.liveliness().declare_token(k.mission_alive(mid))
        self.feed.start()
        self.closed = False

    # ------------------------------------------------------------------ the mission side
    def watch(self, executor: Any) -> None:
        """A new execution of the mission: follow it (its records join the stream)."""
        self.host.executor = executor
        self.feed.watch(executor)

    @property
    def readers(self) -> int:
        """How many readers are attached (their liveliness tokens)."""
        with self._lock:
            return len(self._readers)

    @property
    def followers(self) -> int:
        """How many of them follow the change stream (the feed samples while there are some)."""
        with self._lock:
            return len(self._followers & self._readers)

    def close(self) -> None:
        """Send the last changes, then leave (readers see the mission's token go)."""
        if self.closed:
            return
        self.closed = True
        try:
            self.feed.sample()
        except Exception:
            pass
        self.feed.close()
        undeclare_all([self._token, *self._decls, self._pub])
        self.refusals.flush()
        try:
            self.session.close()
        except Exception:
            pass

    # ------------------------------------------------------------------ Zenoh callbacks
    def _publish(self, data: bytes) -> None:
        try:
            self._pub.put(data)
        except Exception as exc:  # the session is closing
            log.debug("could not publish a batch: %s", exc)

    def _on_reader(self, sample: Any) -> None:
        import zenoh

        prefix = self.keys.reader_alive(self.mission_id, "")
        key = str(sample.key_expr)
        rid = key[len(prefix) :] if key.startswith(prefix) else key
        with self._lock:
            if sample.kind == zenoh.SampleKind.DELETE:
                self._readers.discard(rid)
                self._viewers.discard(rid)
                self._followers.discard(rid)
                self.feed.views.wanted = bool(self._viewers)
            else:
                self._readers.add(rid)
            n = len(self._followers & self._readers)
        self.feed.set_readers(n)

    def _request(self, query: Any, model: type, kind: str) -> Any:
        rid = self.keys.sender_reader(str(query.key_expr))
        payload = query.payload.to_bytes() if query.payload is not None else None
        try:
            req = parse_request(payload, model)
        except Refused as why:
            self.refusals.refuse(f"malformed {kind} requests", str(why), rid)
            query.reply_err(dumps({"protocol": PROTOCOL, "error": f"refused: {why}"}))
            return None
        if req.mission != self.mission_id:
            self.refusals.refuse(f"{kind} requests for another mission", f"mission {req.mission!r}", rid)
            query.reply_err(dumps({"protocol": PROTOCOL, "error": f"this is mission {self.mission_id}"}))
            return None
        return req

    @answering
    def _on_snapshot(self, query: Any) -> None:
        req = self._request(query, SnapshotRequest, "snapshot")
        if req is None:
            return
        rid = self.keys.sender_reader(str(query.key_expr))
        if req.sync:  # an attached shell before a command: a sample at most 50 ms old, its number
            seq = self.feed.sample_recent()
            self.feed.flush()  # the batch leaves before the answer that names it
            query.reply(query.key_expr, dumps({"protocol": PROTOCOL, "seq": seq}))
            return
        if req.views:  # a viewer: graphs and frames are made from now on (this snapshot has them)
            with self._lock:
                self._viewers.add(rid)
                self.feed.views.wanted = True
        if req.follow:  # sampled for from now on, while its liveliness token stays
            with self._lock:
                self._followers.add(rid)
                n = len(self._followers & self._readers)  # (its token may come after this)
            self.feed.set_readers(n)
        snap = self.feed.snapshot()
        self.feed.flush()  # the batches before it leave first
        answer = {
            "protocol": PROTOCOL,
            "mission": self.mission_id,
            "domain": self.domain_text,
            "problem": self.problem_text,
            "writes": self.writes,
            "fleet": self.fleet,
            "refused": self.refusals.counts(),
            **snap,
        }
        query.reply(query.key_expr, pack(answer))

    @answering
    def _on_command(self, query: Any) -> None:
        req = self._request(query, CommandRequest, "command")
        if req is None:
            return
        rid = self.keys.sender_reader(str(query.key_expr))
        answer = self._command(req.line, rid)
        query.reply(query.key_expr, dumps({"protocol": PROTOCOL, **answer}))

    def _command(self, line: str, rid: str) -> dict:
        from plansys.service.commands import allowed, run_command

        if not self.writes:
            self.refusals.refuse(
                "commands from readers without write rights", "the mission takes no commands", rid
            )
            return {
                "ok": False,
                "error": "this mission takes no commands (it was served read-only: start it with "
                "--serve-writes, or serve it in a fleet and attach as a member with the 'operate' right)",
                "seq": self.feed.seq,
            }
        why = allowed(line)
        if why is not None:
            self.refusals.refuse("commands an attached shell may not send", why, rid)
            return {"ok": False, "error": why, "seq": self.feed.seq}
        host = self.host

        def run() -> dict:
            answer = run_command(host.de, host.pe, host.executor, line, rid)
            # the change is in the stream after this batch, sent before the answer is
            answer["seq"] = self.feed.sample()
            return answer

        try:
            answer = host.submit(run, COMMAND_WAIT)
            self.feed.flush()  # the batch with the change is sent before the answer is
        except TimeoutError:
            return {
                "ok": False,
                "error": f"the mission did not take the command within {COMMAND_WAIT:g} s (busy, or not running)",
                "seq": self.feed.seq,
            }
        self.commands += 1
        return answer


def _drop() -> Any:
    import zenoh

    return zenoh.CongestionControl.DROP
