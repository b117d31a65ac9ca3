"""``plansys plan --explain`` says which technique produced the plan and how large the task
was for every planner, not only Kairos and the decomposition: the in-process search and a UP
engine get the same line (with the task's size), in the text on stderr and in ``--json``'s
``explain`` list alike."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from plansys.cli.main import main

DATA = Path(__file__).parent / "data" / "planner"
DOM, PROB = str(DATA / "simple_domain.pddl"), str(DATA / "simple_problem.pddl")


@pytest.mark.parametrize("planner", ["native", "auto"])
def test_explain_names_the_engine_and_the_tasks_size_in_text_and_json(capsys, planner):
    assert main(["plan", DOM, PROB, "--planner", planner, "--explain", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["explain"], doc
    first = doc["explain"][0]
    assert first.startswith(f"{doc['engine']}: the whole task (") and " objects, " in first
    assert main(["plan", DOM, PROB, "--planner", planner, "--explain"]) == 0
    err = capsys.readouterr().err
    assert f"; {first}" in err
