"""The mission as a service: ``plansys run --serve EP``, ``plansys shell --attach EP``.

A served mission announces itself over Zenoh; an attached reader takes a snapshot, then
follows the change stream in its own copy (reads cost the mission nothing), and sends
writes that the mission runs through its own checks. Every request is untrusted input.
"""

from __future__ import annotations

import contextlib
import io
import logging
import threading
import time
from pathlib import Path

import pytest

from tests.journal_support import write_mission
from tests.remote_support import endpoint, free_port


@contextlib.contextmanager
def served(
    tmp_path: Path,
    *,
    writes: bool = True,
    journal: bool = False,
    duration: float = 0.3,
    planner=None,
    settings=None,
):
    """The two-chains mission (40 actions of ``duration`` s, real time) served on a free
    port, run on a thread; yields ``(mission, executor, endpoint)``; cancelled at the end."""
    from plansys.domain_expert import DomainExpert
    from plansys.mission import MissionSpec, build_mission
    from plansys.planner.plan import parse_plan_text
    from plansys.problem_expert import ProblemExpert

    d, p, plan_file = write_mission(tmp_path, length=20, duration=duration)
    de = DomainExpert(str(d))
    pe = ProblemExpert(de)
    pe.load_problem(str(p))
    plan = parse_plan_text(plan_file.read_text())
    ep = (
        endpoint(free_port())
        if settings is None or settings.fleet is None
        else f"tls/127.0.0.1:{free_port()}"
    )
    spec = MissionSpec(
        dry_run=True,
        realtime=True,
        serve=ep,
        serve_writes=writes,
        journal=str(tmp_path / "m.journal") if journal else None,
        max_replans=3 if planner is not None else 0,
    )
    mission = build_mission(spec, de, pe, plan, session_settings=settings)
    ex = mission.executor(plan, planner)
    thread = threading.Thread(target=ex.run, name="mission", daemon=True)
    thread.start()
    try:
        yield mission, ex, ep
    finally:
        ex.cancel_threadsafe("the test is over")
        thread.join(10)
        mission.end(ex.result)


def _attach(ep: str, **kw):
    from plansys.service.client import MissionClient

    kw.setdefault("timeout", 10.0)
    return MissionClient.attach(ep, **kw)


def _shell(client):
    from plansys.shell.session import Session

    out, err = io.StringIO(), io.StringIO()
    return Session([], attached=client, out=out, err=err), out, err


def _line(session, out, err, text: str) -> tuple[bool, str, str]:
    from plansys.shell.commands import execute_line

    out.seek(0), out.truncate(), err.seek(0), err.truncate()
    ok = execute_line(session, text)
    return ok, out.getvalue(), err.getvalue()


def test_an_attached_shell_reads_its_copy_and_writes_through_the_missions_checks(tmp_path):
    with served(tmp_path, journal=True) as (mission, ex, ep), _attach(ep) as client:
        s, out, err = _shell(client)
        assert client.writes and client.mission.startswith("local/")
        ok, text, _ = _line(s, out, err, "get problem instances")
        assert ok and "Instances: 44" in text and "\ta7\ttask" in text
        ok, text, _ = _line(s, out, err, "set predicate (done a7)")
        assert ok
        assert ("done", "a7") in mission.pe.state.facts  # in the mission's own knowledge base
        ok, text, _ = _line(s, out, err, "get problem predicates")
        assert "(done a7)" in text  # and in the copy by the time the command returned
        ok, _, e = _line(s, out, err, "set predicate (done a7 a8)")
        assert (
            not ok
            and "predicate done takes 1 argument(s) (?t - task), got 2" in e
            and "error (column 24)" in e
        )
        ok, _, e = _line(s, out, err, "set predicate (donez a7)")
        assert not ok and "unknown predicate 'donez' (did you mean 'done'?)" in e and "(column 16)" in e
        ok, _, e = _line(s, out, err, "run")
        assert not ok and "the mission runs itself" in e
        ok, text, _ = _line(s, out, err, "get plan")
        assert ok and "plan of mission" in text and "(work a0 a1 ca)" in text
        assert any(w in text for w in ("running", "succeeded"))
        ok, text, _ = _line(s, out, err, "cancel")
        assert ok and "cancelled" in text
        for _ in range(100):
            if ex.done:
                break
            time.sleep(0.05)
        assert ex.result.status == "cancelled" and "cancelled by local/" in ex.result.message
    from plansys.journal.history import data_of, load

    h = load(str(tmp_path / "m.journal"))
    user = [data_of(r) for r in h.records if r.kind == "kb" and r.info == "user"]
    assert [u["+"] for u in user] == [[["done", "a7"]]]
    assert user[0]["by"]["line"] == "set predicate (done a7)" and user[0]["by"]["by"].startswith("local/")


def test_the_copy_follows_the_mission_to_its_end(tmp_path):
    with served(tmp_path, duration=0.02) as (mission, ex, ep), _attach(ep) as client:
        for _ in range(400):
            if ex.done:
                break
            time.sleep(0.02)
        assert ex.done and ex.result.succeeded
        for _ in range(100):
            with client.view():
                if client.end is not None:
                    break
            time.sleep(0.02)
        with client.view():
            assert client.end[0] == "succeeded"
            assert set(client.pe.state.facts) == set(mission.pe.state.facts)
            assert dict(client.pe.state.fluents) == dict(mission.pe.state.fluents)
            assert [r.state for r in client.records] == [r.state.value for r in ex.records]


def test_an_attached_shell_at_its_prompt_costs_the_mission_no_sample_and_reads_the_mission_now(tmp_path):
    def succeeded(records) -> int:
        return sum(r.state.value == "succeeded" for r in records)

    with served(tmp_path) as (mission, ex, ep), _attach(ep, follow=False) as client:
        service = mission.service
        assert service.readers == 1 and service.followers == 0 and not client.follows
        seq, before = service.feed.seq, succeeded(ex.records)
        for _ in range(200):  # the mission works while the shell sits at its prompt
            if succeeded(ex.records) > before:
                break
            time.sleep(0.02)
        assert succeeded(ex.records) > before and not ex.done
        assert service.feed.seq == seq  # nothing sampled, nothing sent for it
        s, out, err = _shell(client)
        ok, text, e = _line(s, out, err, "get plan")  # the command asks for a sample first
        assert ok, e
        assert service.feed.seq > seq
        with client.view():
            done = {r.index for r in client.records if r.state == "succeeded"}
        assert len(done) > before and done <= {
            i for i, r in enumerate(ex.records) if r.state.value == "succeeded"
        }
        assert text.count("succeeded") == len(done)
        with _attach(ep) as follower:  # a reader that follows (a monitor, a viewer) is sampled for
            for _ in range(100):
                if service.followers == 1:
                    break
                time.sleep(0.02)
            assert service.followers == 1 and follower.follows
        for _ in range(100):
            if service.followers == 0:
                break
            time.sleep(0.02)
        assert service.followers == 0 and service.readers == 1


def test_a_read_only_mission_refuses_commands_and_counts_them(tmp_path):
    with served(tmp_path, writes=False) as (mission, ex, ep), _attach(ep) as client:
        s, out, err = _shell(client)
        ok, _, e = _line(s, out, err, "set predicate (done a7)")
        assert not ok and "this mission takes no commands" in e and "--serve-writes" in e
        assert ("done", "a7") not in mission.pe.state.facts
        ok, _, e = _line(s, out, err, "cancel")
        assert not ok and not ex.done
        assert mission.service.refusals.counts() == {"commands from readers without write rights": 2}


def test_malformed_requests_are_refused_counted_and_logged_once(tmp_path, caplog):
    from plansys.remote.session import SessionSettings, open_session

    caplog.set_level(logging.WARNING, logger="plansys.service")
    with served(tmp_path) as (mission, ex, ep):
        keys = SessionSettings().keys()
        mid = mission.service.mission_id
        session = open_session(SessionSettings(connect=[ep]))
        try:
            time.sleep(0.3)
            bad = [
                b"\xff\xfe not json",
                b"[1, 2]",
                b'{"protocol": 99}',
                b'{"protocol": 1, "mission": "x", "kind": "command", "line": 7}',
            ]
            bad += [
                b'{"protocol": 1, "kind": "command", "mission": "%s", "line": "%s"}'
                % (mid.encode(), b"x" * 100_001)
            ]
            for k in range(60):
                payload = bad[k % len(bad)]
                for _ in session.get(
                    keys.mission_query(mid, "command", "evil/one"), payload=payload, timeout=2.0
                ):
                    pass
            rogue = (
                b'{"protocol": 1, "kind": "command", "mission": "%s", "line": "source /etc/passwd"}'
                % mid.encode()
            )
            answers = [
                r
                for r in session.get(
                    keys.mission_query(mid, "command", "evil/one"), payload=rogue, timeout=2.0
                )
            ]
        finally:
            session.close()
        counts = mission.service.refusals.counts()
        assert counts["malformed command requests"] == 60
        assert counts["commands an attached shell may not send"] == 1
        assert (
            answers
            and answers[0].ok is not None
            and b"not a command a mission takes" in answers[0].ok.payload.to_bytes()
        )
        assert not ex.done  # the mission goes on
    lines = [r for r in caplog.records if "refused" in r.getMessage()]
    assert 1 <= len(lines) <= 4, [r.getMessage() for r in lines]  # the first of each kind, then summaries


def test_a_goal_change_then_replan_gives_the_mission_a_new_plan(tmp_path):
    from plansys.planner import Planner

    with Planner(timeout=10.0) as planner:
        with served(tmp_path, duration=0.5, planner=planner) as (mission, ex, ep), _attach(ep) as client:
            s, out, err = _shell(client)
            ok, _, e = _line(s, out, err, "set goal (and (done a3))")
            assert ok, e
            ok, text, e = _line(s, out, err, "replan a shorter mission")
            assert ok and "replanning" in text, e
            for _ in range(200):
                if ex.done:
                    break
                time.sleep(0.05)
            assert ex.result.succeeded and ex.replans == 1
            assert ("done", "a3") in mission.pe.state.facts and ("done", "a20") not in mission.pe.state.facts
            for _ in range(50):
                if client.current_plan() and client.current_plan()[0].revision == 2:
                    break
                time.sleep(0.05)
            assert client.current_plan()[0].revision == 2


def test_a_shell_serves_its_session_and_an_attached_shell_changes_it(tmp_path):
    from plansys.shell.commands import execute_line
    from plansys.shell.session import Session

    d, p, _ = write_mission(tmp_path, length=3, duration=1.0)
    out, err = io.StringIO(), io.StringIO()
    host = Session([str(d)], str(p), out=out, err=err)
    ep = endpoint(free_port())
    try:
        assert execute_line(host, f"serve {ep} writes"), err.getvalue()
        assert "served as mission local/" in out.getvalue()
        with _attach(ep) as client:
            s, o, e = _shell(client)
            ok, _, msg = _line(s, o, e, "set instance a9 task")
            assert ok, msg
            assert host.pe.type_of("a9") == "task"
            assert execute_line(host, "set predicate (done a9)")
            assert client.wait_for(client.received + 1, timeout=3.0)
            ok, text, _ = _line(s, o, e, "get problem predicates")
            assert "(done a9)" in text
        assert execute_line(host, "serve off")
    finally:
        host.close()


def test_the_monitor_view_is_fed_from_an_attached_client(tmp_path):
    from plansys.monitor.attach import feed_inbox
    from plansys.monitor.inbox import Inbox
    from plansys.monitor.model import MonitorModel

    with served(tmp_path, duration=0.05) as (mission, ex, ep), _attach(ep) as client:
        inbox = Inbox()
        feed_inbox(client, inbox)
        model = MonitorModel()
        for _ in range(300):
            inbox.apply(model)
            if ex.done and inbox.pending() == 0 and model.finished:
                break
            time.sleep(0.02)
        assert model.finished
        assert model.counts().get("succeeded") == 40
        assert set(model.facts) == set(mission.pe.state.facts)


def test_attaching_where_nothing_is_served_says_so(tmp_path, capsys):
    from plansys.cli.main import main

    code = main(["shell", "--attach", endpoint(free_port()), "-c", "get problem"])
    err = capsys.readouterr().err
    assert code == 2 and "no mission is served at tcp/127.0.0.1:" in err and "--serve EP" in err


def test_in_a_fleet_a_reader_reads_and_only_an_operator_writes(tmp_path, test_fleet):
    from plansys.remote.session import SessionSettings

    lab = SessionSettings(fleet=str(test_fleet.member("lab")))
    with served(tmp_path, settings=lab, duration=0.5) as (mission, ex, ep):
        viewer = _attach(ep, settings=SessionSettings(connect=[ep], fleet=str(test_fleet.member("viewer"))))
        op = _attach(ep, settings=SessionSettings(connect=[ep], fleet=str(test_fleet.member("op"))))
        try:
            assert viewer.mission == mission.service.mission_id == op.mission
            assert viewer.mission.startswith("lab/")
            with viewer.view():
                assert len(viewer.pe.instances()) == 44
            answer = viewer.command("set predicate (done a7)", timeout=1.5)
            assert not answer.ok and "'operate' right" in answer.error
            assert ("done", "a7") not in mission.pe.state.facts
            answer = op.command("set predicate (done a7)")
            assert answer.ok, answer
            assert ("done", "a7") in mission.pe.state.facts
            assert viewer.wait_for(op.received, timeout=3.0)
            with viewer.view():
                assert ("done", "a7") in viewer.pe.state.facts
        finally:
            viewer.close()
            op.close()
    with pytest.raises(Exception, match="no mission is served|gave no snapshot"):  # performers cannot attach
        with served(tmp_path / "2", settings=lab) as (mission, ex, ep):
            _attach(
                ep, settings=SessionSettings(connect=[ep], fleet=str(test_fleet.member("tiago"))), timeout=2.0
            )


def test_long_batches_travel_packed_with_their_number_readable_and_bounded():
    from plansys.service.wire import PACK_ABOVE, pack, packed_seq, unpack

    small = {"seq": 3, "now": 1.0}
    assert pack(small) == b'{"seq":3,"now":1.0}' and packed_seq(pack(small)) is None
    big = {"seq": 41, "rows": [[k, "succeeded", 0.5, 1.0, ""] for k in range(200)]}
    raw = pack(big)
    assert len(raw) < PACK_ABOVE < len(unpack(raw)) and packed_seq(raw) == 41 and raw[:1] == b"\x00"
    import json

    assert json.loads(unpack(raw)) == big
    with pytest.raises(ValueError, match="does not unpack"):
        unpack(b"\x00" + (7).to_bytes(8, "big") + b"not zlib at all")


def test_a_reader_folds_what_it_receives_when_read_and_skips_what_does_not_unpack():
    from types import SimpleNamespace

    from plansys.service.client import MissionClient
    from plansys.service.wire import pack

    client = MissionClient.__new__(MissionClient)
    client.lock = threading.RLock()
    client._applied = threading.Condition(client.lock)
    client.seq = client.received = 0
    client._raw, client._pending, client._listeners = [], None, []
    client.refused, client.records, client.now, client.end = 0, [], None, None
    client.pe, client.plan_started = None, None
    client.views = {"graphs": {}, "scene": None, "world": None}

    def arrive(raw: bytes) -> None:
        client._on_batch(SimpleNamespace(payload=SimpleNamespace(to_bytes=lambda: raw)))

    arrive(pack({"seq": 1, "now": 0.5}))
    arrive(b"\x00" + (2).to_bytes(8, "big") + b"garbage")  # in order, but does not unpack
    arrive(pack({"seq": 3, "now": 2.0, "end": ["succeeded", ""]}))
    arrive(b"not json")  # no number at all: refused on arrival
    assert client.received == 3 and client.seq == 0 and client.now is None  # nothing folded yet
    with client.view():
        assert client.seq == 3 and client.now == 2.0 and client.end == ("succeeded", "")
    assert client.refused == 2


def test_the_mission_thread_only_samples_and_the_batches_leave_in_order():
    from plansys.domain_expert import DomainExpert
    from plansys.problem_expert import ProblemExpert
    from plansys.service.feed import ServiceFeed

    de = DomainExpert("(define (domain d) (:predicates (p ?x)))")
    pe = ProblemExpert(de)
    pe.load_problem("(define (problem q) (:domain d) (:objects a b c) (:goal (p a)))")
    sent: list[dict] = []
    feed = ServiceFeed(pe, sent.append, lambda batch: batch)  # no sender thread started
    seqs = []
    for obj in ("a", "b", "c"):
        pe.add_fact(("p", obj))
        seqs.append(feed.sample())
    assert seqs == [1, 2, 3] and sent == []  # sampled on this thread, not sent from it
    feed.flush()
    assert [b["seq"] for b in sent] == [1, 2, 3]
    assert [b["kb"]["+"] for b in sent] == [[["p", "a"]], [["p", "b"]], [["p", "c"]]]
    feed.flush()
    assert len(sent) == 3  # each batch once


def test_plan_graphs_are_made_only_while_a_viewer_is_attached_and_a_late_one_gets_them(tmp_path):
    """A shell draws no graph: none is made (half of a plan's first batch); a viewer that
    attaches later gets the running plan's graph in its snapshot; once it leaves, none is made."""
    with served(tmp_path, duration=0.05) as (mission, ex, ep), _attach(ep) as shell:
        feed = mission.service.feed
        assert shell.wait_for(feed.sample(), timeout=10) and shell.records  # the plan is in the copy
        with shell.view():
            assert shell.views["graphs"] == {}
        assert feed.views.graphs == {} and not feed.views.wanted
        with _attach(ep, views=True) as viewer:
            with viewer.view():
                (graph,) = viewer.views["graphs"].values()
            assert graph[3] == 40 and len(graph[2]["pred"]) == len(ex.graph.edges)
            assert feed.views.wanted
        for _ in range(200):  # the viewer's liveliness token goes
            if not feed.views.wanted:
                break
            time.sleep(0.02)
        assert not feed.views.wanted and shell.alive
