"""A performer's world and the executor's knowledge base stay in step: the world's writes
(the dialog's requests) reach the executor's KB, and the executor's writes (every action's
effects) reach the world's copy, so both end in the same state."""

from __future__ import annotations

import json

from plansys.cli.main import main
from plansys.remote import SessionSettings
from tests.remote_support import ROOT, endpoint, free_port, social_nav_performer


def test_the_worlds_copy_of_the_knowledge_base_ends_as_the_executors(capsys, monkeypatch):
    port = free_port()
    performer, built = social_nav_performer(SessionSettings(connect=[endpoint(port)]), monkeypatch)
    try:
        argv = ["run", str(ROOT / "domains/social_nav.pddl"), str(ROOT / "problems/dialog.pddl"), "--json"]
        argv += ["--seed", "3", "--remote", "--listen", endpoint(port), "--log", "/dev/null"]
        assert main(argv) == 0
        out = json.loads(capsys.readouterr().out)
    finally:
        performer.close()
    assert out["status"] == "succeeded"
    copy = built[0].pe
    answered = {f for f in copy.state.facts if f[0] == "answered"}
    assert answered == {("answered", f"req{i}") for i in range(1, 6)}  # at-end effects, from the executor
    assert ("attending", "tiago", "person1") in copy.state.facts
    assert ("robot_at", "tiago", "home") not in copy.state.facts  # approach's at-start effect
    assert not any(f[0].startswith("pending_") for f in copy.state.facts)
    assert "(answered req5)" in copy.goal_text()  # the world's own writes, kept
