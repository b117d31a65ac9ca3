"""`plansys validate`: valid plans exit 0; invalid ones exit 1 and say which action, condition and time."""

from __future__ import annotations

import json
from pathlib import Path

from plansys.cli.main import main

REPO = Path(__file__).resolve().parent.parent
FILES = [str(REPO / "domains" / "simple.pddl"), str(REPO / "problems" / "simple.pddl")]

GOOD = "0.000: (move r2d2 bedroom living)  [5.000]\n5.001: (move r2d2 living kitchen)  [5.000]\n"


def _plan(tmp_path: Path, text: str) -> str:
    path = tmp_path / "plan.txt"
    path.write_text(text)
    return str(path)


def test_valid_plan_exits_0(tmp_path, capsys):
    assert main(["validate", *FILES, _plan(tmp_path, GOOD)]) == 0
    assert capsys.readouterr().out.startswith("valid")


def test_invalid_plan_names_action_condition_and_time(tmp_path, capsys):
    assert main(["validate", *FILES, _plan(tmp_path, "0.000: (move r2d2 living kitchen)  [5.000]\n")]) == 1
    out = capsys.readouterr().out
    assert "move r2d2 living kitchen" in out
    assert "(robot_at r2d2 living)" in out
    assert "0.000" in out


def test_wrong_duration_is_invalid(tmp_path, capsys):
    plan = "0.000: (move r2d2 bedroom living)  [2.000]\n2.001: (move r2d2 living kitchen)  [5.000]\n"
    assert main(["validate", *FILES, _plan(tmp_path, plan)]) == 1
    assert "duration" in capsys.readouterr().out.lower()


def test_goal_not_reached_is_invalid(tmp_path, capsys):
    assert main(["validate", *FILES, _plan(tmp_path, "0.000: (move r2d2 bedroom living)  [5.000]\n")]) == 1
    assert "goal" in capsys.readouterr().out.lower()


def test_json_plan_form_and_agreement_with_unified_planning(tmp_path, capsys):
    plan = {
        "actions": [
            {"start": 0.0, "name": "move", "args": ["r2d2", "bedroom", "living"], "duration": 5.0},
            {"start": 5.001, "name": "move", "args": ["r2d2", "living", "kitchen"], "duration": 5.0},
        ]
    }
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan))
    assert main(["validate", "--up", "--json", *FILES, str(path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["valid"] is True and data["up_valid"] is True and data["agree"] is True


def test_unreadable_plan_line_is_bad_input(tmp_path, capsys):
    path = _plan(tmp_path, "0.000: move r2d2 bedroom living\n")
    assert main(["validate", *FILES, path]) == 2
    err = capsys.readouterr().err
    assert f"{path}:1:1" in err


def test_unknown_action_in_plan_is_invalid_not_a_crash(tmp_path, capsys):
    code = main(["validate", *FILES, _plan(tmp_path, "0.000: (fly r2d2 bedroom kitchen)  [1.000]\n")])
    captured = capsys.readouterr()
    assert code in (1, 2)
    assert "fly" in (captured.out + captured.err)
    assert "Traceback" not in captured.err
