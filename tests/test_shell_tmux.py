"""The shell driven as a person drives it, in a real terminal (tmux send-keys / capture-pane):
tab completion, an error with its caret, Ctrl-C during a run, the monitor, history."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from tests.shell_fixtures import DOMAIN

pytestmark = pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed")

PROBLEM = """(define (problem p) (:domain house)
(:objects r2d2 - robot hall - room cook - kitchen)
(:init (robot_at r2d2 hall) (connected hall cook) (connected cook hall) (= (battery r2d2) 50))
(:goal (and (robot_at r2d2 cook))))
"""
REPO = Path(__file__).resolve().parent.parent


class Tmux:
    def __init__(self, tmp_path: Path, argv: str | None = None, ready: str = "plansys>") -> None:
        self.name = f"plansys-test-{uuid.uuid4().hex[:8]}"
        self.tmux = ["tmux", "-L", self.name]  # a private server: no other tmux user is touched
        (tmp_path / "house.pddl").write_text(DOMAIN)
        (tmp_path / "p.pddl").write_text(PROBLEM)
        self.history = tmp_path / "history"
        argv = argv or f"shell {tmp_path / 'house.pddl'} {tmp_path / 'p.pddl'} --planner native"
        cmd = f"cd {REPO} && PLANSYS_HISTORY={self.history} {sys.executable} -m plansys.cli.main {argv}; sleep 30"
        env = {**os.environ, "TERM": "xterm-256color"}
        subprocess.run(
            [*self.tmux, "new-session", "-d", "-s", self.name, "-x", "150", "-y", "45", cmd],
            check=True,
            env=env,
        )
        try:
            self.wait(ready)
        except AssertionError:
            self.close()
            raise

    def keys(self, *keys: str) -> None:
        subprocess.run([*self.tmux, "send-keys", "-t", self.name, *keys], check=True)

    def type(self, text: str) -> None:
        subprocess.run([*self.tmux, "send-keys", "-t", self.name, "-l", text], check=True)

    def screen(self) -> str:
        return subprocess.run(
            [*self.tmux, "capture-pane", "-p", "-t", self.name], capture_output=True, text=True, check=True
        ).stdout

    def wait(self, text: str, timeout: float = 10.0, count: int = 1) -> str:
        end = time.monotonic() + timeout
        while True:
            s = self.screen()
            if s.count(text) >= count:
                return s
            if time.monotonic() > end:
                raise AssertionError(f"{text!r} (x{count}) not on screen after {timeout} s:\n{s}")
            time.sleep(0.1)

    def last_line(self) -> str:
        lines = [ln for ln in self.screen().splitlines() if ln.strip()]
        return lines[-1] if lines else ""

    def close(self) -> None:
        subprocess.run([*self.tmux, "kill-server"], capture_output=True)
        sock = Path(os.environ.get("TMUX_TMPDIR", "/tmp")) / f"tmux-{os.getuid()}" / self.name
        sock.unlink(missing_ok=True)


@pytest.fixture
def term(tmp_path):
    t = Tmux(tmp_path)
    yield t
    t.close()


def test_tab_completes_commands_predicates_and_objects_of_the_right_type(term):
    term.type("set pre")
    term.keys("Tab")
    term.wait("plansys> set predicate")
    term.type(" (robot_a")
    term.keys("Tab")
    term.wait("plansys> set predicate (robot_at")
    term.type(" r")
    term.keys("Tab")  # only r2d2 is a robot
    term.wait("plansys> set predicate (robot_at r2d2")
    term.type(" c")
    term.keys("Tab")  # a room: cook is a kitchen, a subtype of room
    term.wait("plansys> set predicate (robot_at r2d2 cook")
    term.type(")")
    term.keys("Enter")
    term.type("get problem predicates")
    term.keys("Enter")
    term.wait("(robot_at r2d2 cook)")


def test_a_bad_line_shows_a_caret_at_the_column_and_the_shell_goes_on(term):
    term.type("set predicate (robot_at r2d2 kitchn)")
    term.keys("Enter")
    s = term.wait("error (column 30)")
    lines = s.splitlines()
    caret = next(i for i, ln in enumerate(lines) if ln.strip() == "^")
    assert lines[caret].index("^") == lines[caret - 1].index("kitchn")
    term.wait("plansys>", count=2)
    term.type("get problem instances")
    term.keys("Enter")
    term.wait("Instances: 3")


def test_ctrl_c_during_a_run_cancels_the_run_only(term):
    for line in ("set dry-run on", "set realtime on", "set predicate (charged r2d2)", "run"):
        term.type(line)
        term.keys("Enter")
    term.wait("running")  # the progress view: the 5 s move is on its way
    term.keys("C-c")
    s = term.wait("run interrupted: running actions cancelled")
    assert "cancelled" in s
    term.wait("Finished with error(s): cancelled")
    term.type("get problem goal")
    term.keys("Enter")
    term.wait("Goal: (and (robot_at r2d2 cook))")


def test_ctrl_c_at_the_prompt_clears_the_line_and_ctrl_d_quits_with_history_kept(term):
    term.type("set instance half_typed")
    term.keys("C-c")
    time.sleep(0.3)
    assert term.last_line().rstrip() == "plansys>"
    term.type("get model types")
    term.keys("Enter")
    term.wait("Types: 3")
    term.keys("C-d")
    deadline = time.monotonic() + 10
    while "get model types" not in (term.history.read_text() if term.history.exists() else ""):
        assert time.monotonic() < deadline, "history file not written"
        time.sleep(0.1)


def test_monitor_opens_on_run_and_q_returns_to_the_prompt(term):
    for line in ("set dry-run on", "set predicate (charged r2d2)", "monitor on", "run"):
        term.type(line)
        term.keys("Enter")
    s = term.wait("Performers", timeout=20)
    for title in ("Action execution", "Plan monitor", "Knowledge", "Events"):
        assert title in s
    s = term.wait("finished: succeeded", timeout=20)
    assert "move r2d2 hall cook" in s
    term.keys("q")
    term.wait("Successful finished", timeout=10)
    term.type("get problem predicates")
    term.keys("Enter")
    term.wait("(robot_at r2d2 cook)")


def test_plansys_run_monitor_shows_the_run_and_exits_with_its_status(tmp_path):
    problem = tmp_path / "p2.pddl"
    problem.write_text(PROBLEM.replace("(= (battery r2d2) 50)", "(= (battery r2d2) 50) (charged r2d2)"))
    argv = f"run --dry-run --monitor {tmp_path / 'house.pddl'} {problem}; echo EXIT=$?"
    t = Tmux(tmp_path, argv=argv, ready="Plan monitor")
    try:
        s = t.wait("finished: succeeded", timeout=20)
        assert "Action execution" in s and "move r2d2 hall cook" in s and "dry-run" in s
        t.keys("q")
        t.wait("EXIT=0", timeout=10)
    finally:
        t.close()


def test_monitor_command_shows_the_knowledge_and_the_last_run(term):
    for line in ("set dry-run on", "set predicate (charged r2d2)", "run"):
        term.type(line)
        term.keys("Enter")
    term.wait("Successful finished")
    term.type("monitor")
    term.keys("Enter")
    s = term.wait("Knowledge", timeout=20)
    s = term.wait("(robot_at r2d2 cook)", timeout=10)
    assert "Goal: (and (robot_at r2d2 cook))" in s and "move r2d2 hall cook" in s
    term.keys("q")
    term.wait("plansys>", count=5)


def test_ctrl_c_during_get_plan_stops_the_planner_and_keeps_the_shell(tmp_path):
    """Eight robots in ten rooms and a goal no plan reaches (one robot in two rooms): the
    search would run for its whole time limit."""
    rooms = [f"z{i}" for i in range(10)]
    robots = [f"b{i}" for i in range(8)]
    init = " ".join(f"(connected {a} {b}) (connected {b} {a})" for a, b in zip(rooms, rooms[1:]))
    init += " " + " ".join(f"(robot_at {r} z0) (charged {r})" for r in robots)
    (tmp_path / "hard.pddl").write_text(
        f"(define (problem hard) (:domain house) (:objects {' '.join(robots)} - robot {' '.join(rooms)} - room)"
        f" (:init {init}) (:goal (and (robot_at b0 z9) (robot_at b0 z8) (robot_at b1 z9))))"
    )
    t = Tmux(
        tmp_path,
        argv=f"shell {tmp_path / 'house.pddl'} {tmp_path / 'hard.pddl'} --planner native --timeout 60",
    )
    try:
        t.type("get plan")
        t.keys("Enter")
        time.sleep(1.5)
        t0 = time.monotonic()
        t.keys("C-c")
        t.wait("get: interrupted", timeout=10)
        assert time.monotonic() - t0 < 5
        t.type("get problem goal")
        t.keys("Enter")
        t.wait("Goal: (and (robot_at b0 z9) (robot_at b0 z8) (robot_at b1 z9))")
    finally:
        t.close()
