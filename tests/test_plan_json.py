"""The plan's JSON boundary: ``plansys plan --json`` writes through a pydantic schema, and a JSON
plan read back (``run --plan``, ``validate``, the shell) is checked by the same schema, with the
field's path in the error and no traceback at the CLI; the text form never imports pydantic."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from plansys.cli.main import main
from plansys.errors import PlanFormatError
from plansys.planner.plan import Plan, PlanItem, PlanResult, parse_plan_text

DATA = Path(__file__).parent / "data" / "planner"
DOM, PROB = str(DATA / "simple_domain.pddl"), str(DATA / "simple_problem.pddl")


def test_written_json_reads_back_as_the_same_plan_to_the_last_digit():
    plan = Plan(items=[PlanItem(0.0, "move", ["r2d2", "a", "b"], 10 / 3), PlanItem(10 / 3, "wait", [], 0.1)])
    doc = PlanResult(status="solved", planner="auto", plan=plan).to_json_dict()
    assert doc["actions"][0]["duration"] == 10 / 3
    assert doc["makespan"] == 10 / 3 + 0.1 and doc["peak_concurrency"] == 1
    back = parse_plan_text(json.dumps(doc))
    assert [(i.start, i.name, i.args, i.duration) for i in back.items] == [
        (0.0, "move", ["r2d2", "a", "b"], 10 / 3),
        (10 / 3, "wait", [], 0.1),
    ]


def test_a_bare_list_of_actions_is_a_plan_too_and_names_are_lower_cased():
    plan = parse_plan_text('[{"start": 1, "name": "MOVE", "args": ["R2D2"], "duration": 2}]')
    assert plan.items == [PlanItem(1.0, "move", ["r2d2"], 2.0)]


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ('{"actions": [{"name": "move", "start": "soon"}]}', "actions.0.start"),
        ('{"actions": [{"start": 0}]}', "actions.0.name"),
        ('{"actions": [{"name": "move"}, {"name": "move", "duration": -1}]}', "actions.1.duration"),
        ('{"actions": [{"name": "move", "args": "r2d2"}]}', "actions.0.args"),
        ('{"status": "maybe", "actions": []}', "status"),
    ],
)
def test_a_schema_error_names_the_field_and_the_file(text, where):
    with pytest.raises(PlanFormatError) as err:
        parse_plan_text(text, file="plan.json")
    assert f"{where}:" in str(err.value) and "plan.json" in str(err.value)


def test_a_json_syntax_error_names_line_and_column():
    with pytest.raises(PlanFormatError) as err:
        parse_plan_text('{"actions": [\n  {"name": "move",, }\n]}', file="plan.json")
    assert err.value.location.line == 2 and err.value.location.column == 19


def test_the_cli_refuses_a_bad_json_plan_with_one_paragraph_and_no_traceback(tmp_path, capsys):
    bad = tmp_path / "plan.json"
    bad.write_text('{"actions": [{"name": "move", "args": ["r2d2", "bedroom", "living"], "start": "x"}]}')
    assert main(["validate", DOM, PROB, str(bad)]) == 2
    err = capsys.readouterr().err
    assert "actions.0.start" in err and str(bad) in err and "Traceback" not in err


def test_the_text_form_of_a_plan_never_imports_pydantic():
    code = (
        "import sys; from plansys.planner.plan import parse_plan_text, Plan, PlanResult;"
        "p = parse_plan_text('0.000: (move a b)  [1.000]');"
        "PlanResult(status='solved', planner='auto', plan=p).summary();"
        "print('pydantic' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
