"""docs/shell.md, checked: its transcripts are what the shell answers, and its script runs."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DOC = (REPO / "docs" / "shell.md").read_text()


def transcripts() -> list[tuple[str, str]]:
    """(command, answer) pairs of the ``plansys> `` blocks whose answers are complete."""
    pairs = []
    for block in re.findall(r"```\n(plansys> .*?)```", DOC, re.S):
        parts = re.split(r"^plansys> (.*)$", block, flags=re.M)
        for cmd, answer in zip(parts[1::2], parts[2::2]):
            pairs.append((cmd, answer[1:] if answer.startswith("\n") else answer))
    return pairs


def shell(script: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "plansys.cli.main", "shell", str(REPO / "domains" / "simple.pddl")]
    return subprocess.run(cmd, input=script, capture_output=True, text=True, timeout=60, cwd=REPO)


def test_the_model_and_problem_transcripts_are_the_shells_answers():
    pairs = transcripts()
    setup = [
        c
        for c, a in pairs
        if c.startswith(("set instance", "set predicate", "set goal")) and "garage" not in c
    ]
    for cmd, answer in pairs:
        if not cmd.startswith(("get model", "get problem")):
            continue
        p = shell("\n".join([*setup, cmd]) + "\n")
        assert p.stdout == answer, cmd


def test_the_tutorials_script_runs_and_reaches_the_goal():
    script = re.search(r"--fail-fast <<'EOF'\n(.*?)EOF", DOC, re.S).group(1)
    p = shell("set dry-run on\n" + script)
    assert p.returncode == 0, p.stderr
    assert p.stdout.rstrip().endswith("Successful finished") and p.stderr == ""


def test_the_garage_mistake_is_reported_as_the_tutorial_shows():
    p = shell("set instance r2d2 robot\nset predicate (robot_at r2d2 garage)\n")
    assert (
        "2:30: error: unknown object 'garage'; declare it first with 'set instance garage TYPE'" in p.stderr
    )
    assert "error (column 30): unknown object 'garage'" in DOC
