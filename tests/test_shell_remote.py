"""``plansys shell --connect EP``: ``run`` dispatches to remote performers over Zenoh.

A real ``plansys performer --dry-run`` process listens on a free loopback port (multicast
scouting off, explicit endpoints); the shell connects to it as a client. Every test is
bounded in time and leaves no process behind (psutil).
"""

from __future__ import annotations

import time

import pytest

pytest.importorskip("zenoh")

from tests.remote_support import endpoint, free_port, living_children, spawn_performer, stop  # noqa: E402
from tests.shell_fixtures import DOMAIN  # noqa: E402

PROBLEM = """(define (problem p) (:domain house)
(:objects r2d2 - robot hall - room cook - kitchen)
(:init (robot_at r2d2 hall) (connected hall cook) (connected cook hall) (charged r2d2) (= (battery r2d2) 50))
(:goal (and (robot_at r2d2 cook))))
"""


def performers_alive() -> list:
    """Living child processes of this test process that are ``plansys performer``s."""
    out = []
    for p in living_children():
        try:
            if "performer" in p.cmdline():
                out.append(p)
        except Exception:  # gone meanwhile
            pass
    return out


@pytest.fixture(scope="module")
def mover():
    port = free_port()
    proc = spawn_performer(
        port, "--dry-run", "--actions", "move", "--time-scale", "0.01", pid="mover", listen=True
    )
    yield endpoint(port)
    stop(proc)
    assert proc.poll() is not None and performers_alive() == []  # no performer is left


@pytest.fixture
def files(tmp_path):
    (tmp_path / "house.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    return str(tmp_path / "house.pddl"), str(tmp_path / "p.pddl")


def connected_session(files, ep, wait=5.0):
    import io

    from plansys.shell.remote_actors import connect
    from plansys.shell.session import Session, Settings

    out, err = io.StringIO(), io.StringIO()
    s = Session(
        [files[0]], files[1], settings=Settings(planner="native", wait_performers=wait), out=out, err=err
    )
    connect(s, ep)
    return s, out, err


def performer_info(ep: str, pid: str):
    from plansys.remote import SessionSettings, list_performers

    (info,) = [i for i in list_performers(SessionSettings(connect=[ep], mode="client")) if i.id == pid]
    return info


def test_run_dispatches_the_plans_actions_to_the_remote_performer(mover, files):
    from plansys.shell.commands import execute_line

    before = performer_info(mover, "mover").completed
    s, out, err = connected_session(files, mover)
    try:
        t0 = time.monotonic()
        assert execute_line(s, "run"), err.getvalue()
        took = time.monotonic() - t0
    finally:
        s.close()
    assert "(move r2d2 hall cook)" in out.getvalue() and "Successful finished" in out.getvalue()
    (rec,) = s.last_executor.records
    assert rec.state == "succeeded" and rec.executor.startswith("remote move")  # not local, not dry-run
    assert performer_info(mover, "mover").completed == before + 1  # the performer did it
    assert ("robot_at", "r2d2", "cook") in s.pe.facts()  # its effects are in the shell's knowledge
    assert took < 10.0


def test_plansys_shell_connect_runs_remotely_from_the_command_line(mover, files, capsys):
    from plansys.cli.main import main

    code = main(["shell", *files, "--connect", mover, "--planner", "native", "-c", "run", "--fail-fast"])
    out = capsys.readouterr()
    assert code == 0, out.err
    assert "Successful finished" in out.out and "Traceback" not in out.err


def test_run_without_a_performer_names_the_actions_nobody_offers(files):
    from plansys.shell.commands import execute_line

    port = free_port()
    quiet = spawn_performer(port, "--dry-run", "--actions", "dock", pid="docker", listen=True)  # not 'move'
    ep = endpoint(port)
    try:
        s, out, err = connected_session(files, ep, wait=0.3)
        try:
            t0 = time.monotonic()
            ok = execute_line(s, "run")
            took = time.monotonic() - t0
        finally:
            s.close()
    finally:
        stop(quiet)
    assert not ok and took < 10.0
    msg = err.getvalue()
    assert "no performer for (move r2d2 hall cook)" in msg and ep in msg and "Traceback" not in msg
    assert s.pe.facts() >= {("robot_at", "r2d2", "hall")}  # nothing ran
    assert [p for p in performers_alive() if "docker" in p.cmdline()] == []  # stopped, not orphaned


def test_a_performers_world_stays_in_step_with_the_shells_knowledge_base(monkeypatch):
    """The performer builds the study's world from the shell's knowledge base, and every
    action's effects reach the world's copy as in ``plansys run --remote``: both end in the
    same state (approached, and back home after ``return``)."""
    from plansys.remote import SessionSettings
    from plansys.shell.commands import execute_line
    from tests.remote_support import ROOT, social_nav_performer

    port = free_port()
    performer, built = social_nav_performer(SessionSettings(listen=[endpoint(port)]), monkeypatch)
    files = (str(ROOT / "domains/social_nav.pddl"), str(ROOT / "problems/approach.pddl"))
    try:
        s, out, err = connected_session(files, endpoint(port))
        try:
            assert execute_line(s, "run"), err.getvalue()
        finally:
            s.close()
        assert len(built) == 1, "the performer built no world for the shell's mission"
        copy = built[0].pe
        deadline = time.monotonic() + 2.0  # received; the world's own thread applies it
        while copy.state.facts != s.pe.state.facts and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        performer.close()
    assert "Successful finished" in out.getvalue()
    assert copy.state.facts == s.pe.state.facts  # the executor's effects reached the world's copy
    assert {("approached", "tiago", "person1"), ("robot_at", "tiago", "home")} <= copy.state.facts
