"""`plansys plan DOMAIN... PROBLEM`: text and JSON output, exit codes 0 / 1 / 2, exact numbers,
makespan and peak concurrency in the summary, --anytime, and a --timeout that bounds the command."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from plansys.cli.main import main
from tests.corpus import corpus_file
from tests.process_watch import descendants_until_exit

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data" / "planner"
DOM, PROB = str(DATA / "simple_domain.pddl"), str(DATA / "simple_problem.pddl")
SPEED = [str(DATA / "speed_domain.pddl"), str(DATA / "speed_problem.pddl")]


def test_text_output_one_line_per_action_and_status_on_stderr(capsys):
    assert main(["plan", DOM, PROB]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines() == [
        "0.000: (move r2d2 bedroom living)  [5.000]",
        "5.001: (move r2d2 living kitchen)  [5.000]",
    ]
    assert err.startswith("plansys: solved by kairos")
    assert "2 actions, makespan 10.001, peak concurrency 1" in err


def test_json_shape(capsys):
    assert main(["plan", DOM, PROB, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"status", "planner", "engine", "plan_time_s", "makespan", "peak_concurrency", "actions"} <= set(
        data
    )
    assert data["status"] == "solved" and data["makespan"] == pytest.approx(10.001, abs=1e-9)
    assert data["peak_concurrency"] == 1
    assert data["planner"] == "auto" and data["engine"] == "kairos"
    assert data["actions"][0] == {
        "start": 0.0,
        "name": "move",
        "args": ["r2d2", "bedroom", "living"],
        "duration": 5.0,
    }


def test_computed_durations_are_written_exactly_and_pass_ups_strict_validator(capsys, tmp_path):
    from plansys.pddl import read_domain, read_problem
    from plansys.planner.plan import parse_plan_text
    from plansys.planner.up_validate import validate_with_up

    assert main(["plan", *SPEED, "--json"]) == 0
    text = capsys.readouterr().out
    data = json.loads(text)
    assert data["actions"][0]["duration"] == 10 / 3  # the float itself, not 3.333333
    d = read_domain(SPEED[0])
    p = read_problem(SPEED[1], d)
    assert validate_with_up(d, p, parse_plan_text(text)) == (True, "")
    rounded = parse_plan_text(text.replace(repr(10 / 3), f"{10 / 3:.6f}"))
    assert rounded.items[0].duration == 3.333333
    ok, why = validate_with_up(d, p, rounded)
    assert not ok  # what rounding to 6 decimals used to cost
    # the text form keeps every digit where 3 decimals would not be exact
    assert main(["plan", *SPEED]) == 0
    assert capsys.readouterr().out.strip() == f"0.000: (move r1 home dock)  [{10 / 3!r}]"


def test_several_domain_files_are_merged(capsys, tmp_path):
    extra = tmp_path / "extra.pddl"
    extra.write_text(
        "(define (domain simple) (:requirements :strips :typing) (:types robot room - object)"
        " (:predicates (lights_on ?ro - room)))"
    )
    assert main(["plan", DOM, str(extra), PROB]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 2


def test_no_plan_exits_1_with_kairos_explanation(capsys):
    d = str(corpus_file("plansys2_planner__test__pddl__domain_simple.pddl"))
    p = str(corpus_file("plansys2_planner__test__pddl__problem_simple_2.pddl"))
    assert main(["plan", d, p, "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "unsolvable" and data["actions"] == [] and data["makespan"] is None
    assert "(robot_talk leia m1 jack) can never be reached" in data["message"]


def test_anytime_prints_each_better_plan_and_ends_with_the_best(capsys, tmp_path):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from factory_problems import factory_domain_text, factory_problem_text

    dom, prob = tmp_path / "factory.pddl", tmp_path / "p.pddl"
    dom.write_text(factory_domain_text())
    prob.write_text(factory_problem_text(3, 3))  # robots start at the recharge zone
    assert main(["plan", str(dom), str(prob), "--anytime", "--quality-budget", "4"]) == 0
    out, err = capsys.readouterr()
    headers = [line for line in out.splitlines() if line.startswith("; plan ")]
    spans = [float(h.split("makespan ")[1].split(",")[0]) for h in headers]
    assert len(spans) >= 2 and spans == sorted(spans, reverse=True) and len(set(spans)) == len(spans)
    assert f"makespan {spans[-1]:.3f}" in err and spans[-1] < 100  # three robots at work


def test_a_first_plan_after_the_quality_budget_is_still_returned(capsys, tmp_path):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from factory_problems import factory_domain_text, factory_problem_text

    dom, prob = tmp_path / "factory.pddl", tmp_path / "p.pddl"
    dom.write_text(factory_domain_text())
    prob.write_text(factory_problem_text(3, 3))  # the first plan takes ~15-40 ms warm, more cold
    argv = [
        "plan",
        str(dom),
        str(prob),
        "--anytime",
        "--quality-budget",
        "0.001",
        "--timeout",
        "20",
        "--json",
    ]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "solved" and data["actions"]


def test_bad_input_exits_2_with_one_paragraph(capsys):
    assert main(["plan", DOM, PROB, "--planner", "popf"]) == 2
    err = capsys.readouterr().err
    assert "unknown planner 'popf'" in err and "tamer" in err and "Traceback" not in err
    assert main(["plan", DOM, str(DATA / "missing.pddl")]) == 2
    assert main(["plan", DOM, PROB, "--timeout", "0"]) == 2
    assert main(["plan", DOM, PROB, "--anytime", "--quality-budget", "-1"]) == 2
    bad = str(corpus_file("plansys2_planner__test__pddl__problem_simple_3.pddl"))
    assert main(["plan", str(corpus_file("plansys2_planner__test__pddl__domain_simple.pddl")), bad]) == 2


def test_timeout_bounds_the_whole_command_and_leaves_no_process(tmp_path):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from factory_problems import factory_domain_text, factory_problem_text

    dom, prob = tmp_path / "factory.pddl", tmp_path / "big.pddl"
    dom.write_text(factory_domain_text())
    prob.write_text(factory_problem_text(40, 3))  # far too many ground actions for 1 s
    t0 = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-m", "plansys.cli.main", "plan", str(dom), str(prob), "--timeout", "1", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    seen = descendants_until_exit(proc, every=0.02)
    out, err = proc.communicate()
    elapsed = time.monotonic() - t0
    assert proc.returncode == 1, err
    assert json.loads(out)["status"] in ("timeout", "memout")
    assert elapsed <= 1.5 + 0.4  # T + 0.5, plus the interpreter's start (~0.3 s under load)
    assert [pid for pid in seen if psutil.pid_exists(pid) and psutil.Process(pid).status() != "zombie"] == []
