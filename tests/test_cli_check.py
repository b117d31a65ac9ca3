"""`plansys check`: summaries, JSON shape, and one-paragraph errors with file:line:column."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from plansys.cli.main import main

REPO = Path(__file__).resolve().parent.parent
DOMAIN = REPO / "domains" / "simple.pddl"
PROBLEM = REPO / "problems" / "simple.pddl"

GOOD_DOMAIN = """(define (domain d)
  (:requirements :strips :typing)
  (:types robot room)
  (:predicates (at ?r - robot ?x - room) (free ?x - room))
  (:action go :parameters (?r - robot ?a ?b - room)
    :precondition (and (at ?r ?a) (free ?b))
    :effect (and (not (at ?r ?a)) (at ?r ?b))))
"""


def problem_text(objects="r1 - robot k b - room", init="(at r1 k) (free b)", goal="(at r1 b)", domain="d"):
    return f"(define (problem p) (:domain {domain}) (:objects {objects}) (:init {init}) (:goal (and {goal})))"


def test_check_prints_counts_of_domain_and_problem(capsys):
    assert main(["check", str(DOMAIN), str(PROBLEM)]) == 0
    out = capsys.readouterr().out
    assert "1 durative actions" in out
    assert "goal of 1 terms" in out


def test_check_json_has_ok_errors_and_counts(capsys):
    assert main(["check", "--json", str(DOMAIN), str(PROBLEM)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["ok"] is True and data["errors"] == []
    assert data["domain"]["durative_actions"] == 1
    assert data["problem"]["objects"] == 4


def _write(tmp_path: Path, name: str, content: str | bytes) -> str:
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return str(path)


BAD_INPUTS = {
    # kind: (domain text, problem text or None, expected line, words the message must contain)
    "unbalanced parentheses": (
        "(define (domain d)\n  (:requirements :strips)\n  (:predicates (p)\n",
        None,
        1,
        ["("],
    ),
    "unknown requirement": (
        "(define (domain d)\n  (:requirements :strips :teleport))",
        None,
        2,
        [":teleport"],
    ),
    "unknown type": (GOOD_DOMAIN.replace("(free ?x - room)", "(free ?x - garage)"), None, 4, ["garage"]),
    "undeclared predicate in an action": (GOOD_DOMAIN.replace("(free ?b))", "(open ?b))"), None, 6, ["open"]),
    "wrong arity": (GOOD_DOMAIN.replace("(free ?b))", "(free ?b ?a))"), None, 6, ["free"]),
    "object of the wrong type": (GOOD_DOMAIN, problem_text(init="(at k r1) (free b)"), 1, ["at"]),
    "duplicate object": (GOOD_DOMAIN, problem_text(objects="r1 - robot k b - room k - room"), 1, ["k"]),
    "goal over an unknown object": (GOOD_DOMAIN, problem_text(goal="(at r1 garage)"), 1, ["garage"]),
    "problem for another domain": (GOOD_DOMAIN, problem_text(domain="elsewhere"), 1, ["elsewhere"]),
    "empty file": ("", None, 1, ["empty"]),
}


@pytest.mark.parametrize("kind", sorted(BAD_INPUTS))
def test_bad_input_gives_a_located_error_with_its_source_line_a_caret_and_exit_2(kind, tmp_path, capsys):
    domain, problem, line, words = BAD_INPUTS[kind]
    files = [_write(tmp_path, "domain.pddl", domain)]
    if problem is not None:
        files.append(_write(tmp_path, "problem.pddl", problem))
    assert main(["check", *files]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    at = next(i for i, text in enumerate(lines) if ": error: " in text)  # (a note may come first)
    bad_file = files[-1] if problem is not None else files[0]
    m = re.match(re.escape(bad_file) + r":(\d+):(\d+): error: .* \[(syntax|semantic)\.[a-z_]+\]$", lines[at])
    assert m, f"no 'file:line:column: error: ... [code]' in {lines[at]!r}"
    assert int(m.group(1)) == line
    if kind != "empty file":  # the source line, then a caret under the column
        assert lines[at + 1].startswith(f" {line} | ")
        assert lines[at + 2].index("^") - lines[at + 2].index("|") - 2 == int(m.group(2)) - 1
    assert re.fullmatch(r"[12] errors?, 0 warnings", lines[-1]), lines[-1]  # (at k r1): both arguments
    for word in words:
        assert word.lower() in lines[at].lower()


def test_binary_junk_is_rejected_cleanly(tmp_path, capsys):
    path = _write(tmp_path, "junk.pddl", bytes(range(256)) * 40)
    assert main(["check", path]) == 2
    err = capsys.readouterr().err
    assert path in err and "Traceback" not in err


def test_deeply_nested_and_does_not_crash(tmp_path, capsys):
    body = "(and " * 10000 + "(free ?b)" + ")" * 10000
    domain = GOOD_DOMAIN.replace("(and (at ?r ?a) (free ?b))", body)
    path = _write(tmp_path, "deep.pddl", domain)
    code = main(["check", path])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    assert code in (0, 2)
    if code == 2:
        assert path in captured.err


def test_ten_megabyte_file_is_handled(tmp_path, capsys):
    comment = ("; " + "x" * 98 + "\n") * 100_000
    path = _write(tmp_path, "big.pddl", comment + GOOD_DOMAIN)
    assert main(["check", path]) == 0
    assert "domain d" in capsys.readouterr().out


def test_missing_file_names_it(capsys):
    assert main(["check", "/no/such/domain.pddl"]) == 2
    assert "/no/such/domain.pddl" in capsys.readouterr().err


def test_json_errors_carry_file_line_column(tmp_path, capsys):
    path = _write(tmp_path, "d.pddl", "(define (domain d)\n  (:requirements :strips :teleport))")
    assert main(["check", "--json", path]) == 2
    data = json.loads(capsys.readouterr().out)
    assert data["ok"] is False
    (error,) = data["errors"]
    assert error["file"] == path and error["line"] == 2 and error["column"] > 1
    assert ":teleport" in error["message"]


def test_console_script_prints_no_traceback(tmp_path):
    path = _write(tmp_path, "d.pddl", "(define (domain d) (:predicates (p ?x))")
    proc = subprocess.run(
        [sys.executable, "-m", "plansys.cli.main", "check", path], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and path in proc.stderr
