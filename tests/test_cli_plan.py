"""`plansys plan DOMAIN... PROBLEM`: text and JSON output, exit codes 0 / 1 / 2."""

from __future__ import annotations

import json
from pathlib import Path

from plansys.cli.main import main
from tests.corpus import corpus_file

DATA = Path(__file__).parent / "data" / "planner"
DOM, PROB = str(DATA / "simple_domain.pddl"), str(DATA / "simple_problem.pddl")


def test_text_output_one_line_per_action_and_status_on_stderr(capsys):
    assert main(["plan", DOM, PROB]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines() == [
        "0.000: (move r2d2 bedroom living)  [5.000]",
        "5.001: (move r2d2 living kitchen)  [5.000]",
    ]
    assert err.startswith("plansys: solved by native")


def test_json_shape(capsys):
    assert main(["plan", DOM, PROB, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"status", "planner", "plan_time_s", "makespan", "actions"} <= set(data)
    assert data["status"] == "solved" and data["makespan"] == 10.001
    assert data["actions"][0] == {
        "start": 0.0,
        "name": "move",
        "args": ["r2d2", "bedroom", "living"],
        "duration": 5.0,
    }


def test_several_domain_files_are_merged(capsys, tmp_path):
    extra = tmp_path / "extra.pddl"
    extra.write_text(
        "(define (domain simple) (:requirements :strips :typing) (:types robot room - object)"
        " (:predicates (lights_on ?ro - room)))"
    )
    assert main(["plan", DOM, str(extra), PROB]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 2


def test_no_plan_exits_1(capsys):
    d = str(corpus_file("plansys2_planner__test__pddl__domain_simple.pddl"))
    p = str(corpus_file("plansys2_planner__test__pddl__problem_simple_2.pddl"))
    assert main(["plan", d, p, "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "unsolvable" and data["actions"] == [] and data["makespan"] is None


def test_bad_input_exits_2_with_one_paragraph(capsys):
    assert main(["plan", DOM, PROB, "--planner", "popf"]) == 2
    err = capsys.readouterr().err
    assert "unknown planner 'popf'" in err and "tamer" in err and "Traceback" not in err
    assert main(["plan", DOM, str(DATA / "missing.pddl")]) == 2
    assert main(["plan", DOM, PROB, "--timeout", "0"]) == 2
    bad = str(corpus_file("plansys2_planner__test__pddl__problem_simple_3.pddl"))
    assert main(["plan", str(corpus_file("plansys2_planner__test__pddl__domain_simple.pddl")), bad]) == 2
