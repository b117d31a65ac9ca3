"""A resumed session journals the world it restarts from, and nothing else, at its start.

The embedded world of a resumed mission is built fresh (the robot at home, no requests
heard) and then put back where the journal last saw it. The journal must not record the
fresh world: a reader of the history (``plansys journal show``) would see the robot jump
home and back at t=0, and a resume cut right there would restart from a state that was
never the mission's. Its first world record is the restored state, shown as such.
"""

from __future__ import annotations

import subprocess

from tests.journal_support import plansys_command
from tests.kill_at import study_mission_killed_at


def test_a_resumed_session_first_records_the_world_it_restarted_from(tmp_path):
    from plansys.journal.history import data_of, load

    j = tmp_path / "dialog.journal"
    study_mission_killed_at(38, "dialog", j)  # while the robot moves away for the 2nd request
    last_seen = [data_of(r) for r in load(str(j)).records if r.kind == "world"][-1]
    base = plansys_command()
    resumed = subprocess.run([*base, "resume", str(j)], capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr

    h = load(str(j))
    first = next(r for r in h.records if r.kind == "world" and r.session == 2)
    assert first.info == "restored"
    state = data_of(first)
    assert state["robot"] == last_seen["robot"] and state["people"] == last_seen["people"]
    shown = subprocess.run([*base, "journal", "show", str(j)], capture_output=True, text=True).stdout
    session2 = shown[shown.index("session 2: resumed") :].splitlines()
    assert sum("world state restored from the journal" in line for line in session2) == 1
    before_execution = session2[: next(i for i, s in enumerate(session2) if s.startswith("  execution"))]
    assert not any("world state recorded" in line for line in before_execution)
    check = subprocess.run([*base, "journal", "check", str(j)], capture_output=True, text=True, timeout=60)
    assert check.returncode == 0, check.stdout + check.stderr
