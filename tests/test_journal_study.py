"""The study's missions journaled: killed mid-mission, resumed from the journal.

``plansys run domains/social_nav.pddl problems/approach.pddl --journal J`` (and the dialog
mission) is SIGKILLed while the robot drives (the approach) or between the person's
requests (the dialog), then ``plansys resume J`` finishes it. The embedded world restarts
from its journaled robot and person state (a limitation of the simulator: what the world
did after its last record, at most a second of motion, is not replayed); the dialog goes on
with its next request, and no request is heard twice.
"""

from __future__ import annotations

import re
import signal
import sqlite3
import subprocess
import time
from pathlib import Path

import pytest

from tests.journal_support import plansys_command
from tests.kill_at import study_mission_killed_at

ROOT = Path(__file__).resolve().parents[1]


def _count(j: Path, where: str) -> int:
    try:
        con = sqlite3.connect(f"file:{j}?mode=ro", uri=True)
        try:
            return int(con.execute(f"select count(*) from records where {where}").fetchone()[0])
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def _kill_when(cmd: list[str], j: Path, where: str, n: int) -> None:
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.monotonic()
        while _count(j, where) < n and proc.poll() is None and time.monotonic() - t0 < 60:
            time.sleep(0.002)
        assert proc.poll() is None, "the mission ended before it could be killed"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()


def _resume_and_check(j: Path) -> tuple[str, str]:
    base = plansys_command()
    r = subprocess.run([*base, "resume", str(j)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    c = subprocess.run([*base, "journal", "check", str(j)], capture_output=True, text=True, timeout=60)
    assert c.returncode == 0 and "the mission ended: succeeded" in c.stdout, c.stdout + c.stderr
    return r.stderr, subprocess.run([*base, "journal", "show", str(j)], capture_output=True, text=True).stdout


@pytest.mark.parametrize(
    ("problem", "where", "n"),
    [("approach", "kind = 'world'", 8), ("dialog", "kind = 'kb' and info = 'world'", 2)],
)
def test_a_killed_study_mission_resumes_from_its_journal(tmp_path, problem, where, n):
    from plansys.journal.history import data_of, load

    j = tmp_path / f"{problem}.journal"
    cmd = [
        *plansys_command(),
        "run",
        str(ROOT / "domains/social_nav.pddl"),
        str(ROOT / f"problems/{problem}.pddl"),
    ]
    _kill_when([*cmd, "--journal", str(j), "--seed", "3"], j, where, n)
    before = load(str(j))
    last_pose = before.world["robot"]
    err, shown = _resume_and_check(j)
    assert "the embedded world restarts from its journaled robot and people" in err
    h = load(str(j))
    session2 = [data_of(r) for r in h.records if r.kind == "world" and r.session == 2]
    assert any(w["robot"] == last_pose for w in session2)  # restored where the journal saw it
    if problem == "dialog":
        # every one of the script's five requests is heard once, across both processes
        assert shown.count("world update: +(pending_") == 5
        goal = h.records[-1]
        assert goal.kind == "end" and goal.info == "succeeded"


def test_a_dialog_mission_killed_while_answering_a_request_resumes_to_its_goal(tmp_path):
    """Killed at clock time 38 (``tests/kill_at.py``: the same instant on every run), while
    the robot answers the second request (move_away, 31.2 to 41.5): resume cancels it and
    it runs again. The person asked once, so the radius changes once per request (done
    twice, the robot had 0.2 m more to go and the third request came while it went, which
    failed the mission); every request gets its own object and is heard once."""
    from plansys.journal.history import data_of, load
    from plansys.skills.navigation.requests import RADIUS_DELTA

    j = tmp_path / "dialog.journal"
    study_mission_killed_at(38, "dialog", j)
    err, shown = _resume_and_check(j)
    assert "the rest of plan revision 1 (1 actions) still works" in err
    h = load(str(j))
    requests = re.findall(r"world update: \+\(pending_\w+ person1 (\w+)\)", shown)
    assert requests == ["req1", "req2", "req3", "req4", "req5"]  # each heard once, each its own
    radius = [list(data_of(r)["people"].values())[0][4] for r in h.records if r.kind == "world"]
    asked = 2 * RADIUS_DELTA["move_away"] + 3 * RADIUS_DELTA["get_close"]
    assert radius[-1] == pytest.approx(radius[0] + asked)  # each request changed it once
