"""``plansys plan --memory MB`` and ``Planner(memory_limit_mb=...)`` take a positive whole
number of megabytes; anything else is bad input (exit 2, one paragraph, no traceback), not an
internal error from Kairos's option setter."""

from __future__ import annotations

from pathlib import Path

import pytest

from plansys.cli.main import main
from plansys.errors import PlannerError
from plansys.planner import Planner

DATA = Path(__file__).parent / "data" / "planner"
DOM, PROB = str(DATA / "simple_domain.pddl"), str(DATA / "simple_problem.pddl")


@pytest.mark.parametrize("value", ["-5", "0", str(2**70)])
def test_a_memory_limit_that_is_not_a_positive_size_is_bad_input(capsys, value):
    assert main(["plan", DOM, PROB, "--memory", value]) == 2
    err = capsys.readouterr().err
    assert "--memory" in err and value in err
    assert "Traceback" not in err and "internal error" not in err


def test_a_positive_memory_limit_plans(capsys):
    assert main(["plan", DOM, PROB, "--memory", "512"]) == 0
    assert "solved" in capsys.readouterr().err


@pytest.mark.parametrize("value", [-1, 0, 2**70])
def test_the_planner_refuses_a_memory_limit_that_is_not_a_positive_size(value):
    with pytest.raises(PlannerError, match="memory_limit_mb"):
        Planner(memory_limit_mb=value)


def test_a_limit_too_small_for_the_engines_worker_to_start_says_memory_ran_out(capsys):
    # the worker process cannot even start its threads under a 1 MB address space: the user
    # is told the limit is what stopped it, not that a worker exited with no reason
    assert main(["plan", DOM, PROB, "--memory", "1", "--planner", "tamer"]) != 0
    err = capsys.readouterr().err
    assert "ran out of memory" in err and "--memory" in err, err
    assert "Traceback" not in err
