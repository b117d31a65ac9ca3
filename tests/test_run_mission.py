"""A mission that goes on after its goal (``plansys run`` while the world keeps it alive).

A dialog's request can come while the plan's last action runs: that execution then ends
with every action done and the goal (changed by the world under it) not holding. The
mission goes on as if the request had come a moment later: a new execution plans for it,
and no replan is counted. A failed action still ends the mission.
"""

from __future__ import annotations

from plansys.cli.run_mission import run_mission
from plansys.execution import SimClock
from plansys.execution.states import ActionRecord, ActionState, ExecutionResult


class Goal:
    """The knowledge base's goal as the fake world moves it."""

    def __init__(self) -> None:
        self.holds = False

    def is_goal_satisfied(self) -> bool:
        return self.holds


def _result(status: str, state: ActionState, message: str = "") -> ExecutionResult:
    rec = ActionRecord(0, "move_away", ("tiago", "person1", "req2"), 0.0, 4.0, state=state)
    rec.started, rec.finished = 0.0, 4.0
    return ExecutionResult(status, 0, 4.0, [rec], message)


def test_a_goal_changed_while_the_last_action_ran_gets_a_new_execution():
    kb, clock, runs = Goal(), SimClock(), []
    missed = _result("failed", ActionState.SUCCEEDED, "all actions succeeded but the goal does not hold")

    def again():
        runs.append(clock.now())
        kb.holds = True
        return _result("succeeded", ActionState.SUCCEEDED, "goal reached")

    out = run_mission(missed, again, kb, clock, keep_alive=lambda: len(runs) < 1)
    assert len(runs) == 1
    assert out.status == "succeeded" and out.replans == 0 and len(out.actions) == 2


def test_a_failed_action_still_ends_the_mission():
    kb, clock, runs = Goal(), SimClock(), []
    failed = _result("failed", ActionState.FAILED, "navigation for move_away failed")
    out = run_mission(failed, lambda: runs.append(1), kb, clock, keep_alive=lambda: True)
    assert runs == [] and out is failed


def test_an_execution_without_actions_that_misses_the_goal_ends_the_mission():
    kb, clock, runs = Goal(), SimClock(), []
    empty = ExecutionResult("failed", 0, 0.0, [], "no plan")
    out = run_mission(empty, lambda: runs.append(1), kb, clock, keep_alive=lambda: True)
    assert runs == [] and out is empty


def test_plansys_run_answers_a_request_made_while_the_robot_answers_another(monkeypatch, capsys):
    """The dialog mission with the person's requests 8 s apart: the third comes while the
    robot still moves away for the second (24.2 to 34.5 s); it is answered next."""
    from pathlib import Path

    import plansys.skills.dialog as dialog
    from plansys.cli.main import main

    study = dialog.study_script
    monkeypatch.setattr(dialog, "study_script", lambda: study(spacing=8.0))
    root = Path(__file__).resolve().parents[1]
    code = main(
        ["run", str(root / "domains/social_nav.pddl"), str(root / "problems/dialog.pddl"), "--seed", "3"]
    )
    out = capsys.readouterr()
    assert code == 0, out.err
    assert "plansys: succeeded, 0 replan(s)" in out.out + out.err
