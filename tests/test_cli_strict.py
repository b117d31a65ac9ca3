"""``--strict`` on every command that reads PDDL, and the quirk warnings without it.

The three quirks real files have (a 0-ary function used without parentheses, a type
declared under two parents, an object declared with two types) are read with a warning
by ``plan``, ``run``, ``validate``, ``shell`` and ``check``: compiler style on stderr,
``file:line:col: warning: ... [code]`` with the source line, each warning once. With
``--strict`` every one of these commands refuses them: the error names the file, line
and column of the quirk, exit code 2. The library has the same option
(``DomainExpert(..., strict=True)``, ``ProblemExpert.load_problem(..., strict=True)``).
"""

from __future__ import annotations

import io
import re
import sys
from pathlib import Path

import pytest

from plansys.cli.main import main
from plansys.domain_expert import DomainExpert
from plansys.errors import PDDLSemanticError
from plansys.problem_expert import ProblemExpert

Q = Path(__file__).parent / "data" / "quirks"

# quirk -> (domain, problem, a valid plan, where the quirk is, its code, how many warnings)
QUIRKS = {
    "bare function": (
        "zeno_domain.pddl",
        "zeno_problem.pddl",
        "0: (fly plane1 rome paris)\n",
        "zeno_domain.pddl:10:52",
        "dialect.bare_function",
        6,  # 4 in the domain, 2 in the problem (init and metric)
    ),
    "type under two parents": (
        "storage_domain.pddl",
        "storage_problem.pddl",
        "0: (lift h1 c1 a1)\n",
        "storage_domain.pddl:8:11",
        "semantic.type_with_several_parents",
        1,
    ),
    "object with two types": (
        "machine_shop_domain.pddl",
        "machine_shop_problem.pddl",
        "0.000: (bake kiln0 p1) [20.000]\n0.000: (warm kiln0) [8.000]\n",
        "machine_shop_problem.pddl:2:27",
        "semantic.object_with_several_types",
        1,
    ),
}
COMMANDS = ("plan", "run", "validate", "shell", "check")


def _argv(command: str, quirk: str, tmp_path: Path) -> list[str]:
    dom, prob, plan, *_ = QUIRKS[quirk]
    files = [str(Q / dom), str(Q / prob)]
    if command == "validate":
        plan_file = tmp_path / "plan.txt"
        plan_file.write_text(plan)
        files.append(str(plan_file))
    extra = {"run": ["--dry-run"], "shell": ["-c", "get problem instances"]}.get(command, [])
    return [command, *files, *extra]


@pytest.mark.parametrize("quirk", QUIRKS)
@pytest.mark.parametrize("command", COMMANDS)
def test_strict_refuses_the_quirk_at_its_location_with_exit_code_2(command, quirk, tmp_path, capsys):
    where, code = QUIRKS[quirk][3], QUIRKS[quirk][4]
    assert main([*_argv(command, quirk, tmp_path), "--strict"]) == 2
    err = capsys.readouterr().err
    assert where in err and "refused in strict mode" in err
    assert "Traceback" not in err
    if command == "check":
        assert f"[{code}]" in err


@pytest.mark.parametrize("quirk", QUIRKS)
@pytest.mark.parametrize("command", COMMANDS)
def test_without_strict_each_quirk_warning_is_printed_once(command, quirk, tmp_path, capsys):
    where, code, count = QUIRKS[quirk][3], QUIRKS[quirk][4], QUIRKS[quirk][5]
    assert main(_argv(command, quirk, tmp_path)) == 0
    err = capsys.readouterr().err
    heads = [ln for ln in err.splitlines() if re.search(r":\d+:\d+: warning: ", ln)]
    assert len(heads) == count and len(set(heads)) == count  # every warning, none twice
    assert all(h.endswith(f"[{code}]") for h in heads)
    assert any(h.startswith(str(Q / QUIRKS[quirk][0 if "domain" in where else 1]) + where[where.index(":") :])
               for h in heads)  # fmt: skip
    assert re.search(r"\n +\d+ \| .*\n +\| +\^~*", err)  # the source line and a caret


def test_a_file_without_quirks_prints_no_warning(capsys):
    data = Path(__file__).parent / "data" / "planner"
    assert main(["plan", str(data / "simple_domain.pddl"), str(data / "simple_problem.pddl")]) == 0
    assert "warning" not in capsys.readouterr().err


def test_the_library_has_the_same_option():
    storage = DomainExpert(str(Q / "storage_domain.pddl"))
    assert [w.code for w in storage.warnings] == ["semantic.type_with_several_parents"]
    with pytest.raises(PDDLSemanticError, match=r"storage_domain.pddl:8:11: .*refused in strict mode"):
        DomainExpert(str(Q / "storage_domain.pddl"), strict=True)
    with pytest.raises(PDDLSemanticError, match="refused in strict mode"):
        DomainExpert(storage.domain, strict=True)  # a model read leniently before
    shop = DomainExpert(str(Q / "machine_shop_domain.pddl"))
    pe = ProblemExpert(shop)
    pe.load_problem(str(Q / "machine_shop_problem.pddl"))
    assert [w.code for w in pe.warnings] == ["semantic.object_with_several_types"]
    before = pe.snapshot()
    with pytest.raises(PDDLSemanticError, match=r"machine_shop_problem.pddl:2:27: .*refused in strict mode"):
        pe.load_problem(str(Q / "machine_shop_problem.pddl"), strict=True)
    assert pe.snapshot() == before  # refused: the knowledge base is unchanged


def test_strict_is_in_every_reading_commands_help():
    for command in COMMANDS:
        out = io.StringIO()
        old, sys.stdout = sys.stdout, out
        try:
            with pytest.raises(SystemExit):
                main([command, "--help"])
        finally:
            sys.stdout = old
        assert "--strict" in out.getvalue(), command
