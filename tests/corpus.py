"""Locating the shared PlanSys2 corpus (../shared/corpus/plansys2 beside the checkout), and
the executor's dry-run cases over it."""

from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
CORPUS = REPO.parent / "shared" / "corpus" / "plansys2"


def corpus_dir() -> Path:
    """The corpus folder, or skip the calling test when this checkout has none beside it."""
    if not CORPUS.is_dir():
        pytest.skip("../shared/corpus/plansys2 is absent")
    return CORPUS


def corpus_file(name: str) -> Path:
    """One corpus file by its short name, e.g. 'plansys2_planner__test__pddl__domain_simple.pddl'."""
    return corpus_dir() / name


def corpus_pddl_files() -> list[Path]:
    return sorted(p for p in CORPUS.glob("*.pddl")) if CORPUS.is_dir() else []


# --- The executor's corpus dry-run cases (shared by the executor and the py_trees bridge) ---

PROBLEM = re.compile(r"\(\s*define\s*\(\s*problem", re.I)
DOMAIN = re.compile(r"\(\s*define\s*\(\s*domain\s+([^\s()]+)", re.I)
DOMAIN_OF_PROBLEM = re.compile(r"\(\s*:domain\s+([^\s()]+)", re.I)


def dry_run_cases() -> list[tuple[str, tuple[str, ...], str]]:
    """(case id, domain file names, problem file name or commands file name)."""
    if not CORPUS.is_dir():
        return []
    domains: dict[str, list[tuple[str, str]]] = defaultdict(list)
    problems: dict[str, list[tuple[str, str]]] = defaultdict(list)
    for f in sorted(CORPUS.glob("*.pddl")):
        text = f.read_text(errors="replace")
        folder = f.name.rsplit("__", 1)[0]
        if PROBLEM.search(text):
            m = DOMAIN_OF_PROBLEM.search(text)
            problems[folder].append((f.name, m.group(1).lower() if m else ""))
        elif not f.name.endswith("_processed.pddl"):
            m = DOMAIN.search(text)
            if m:
                domains[folder].append((f.name, m.group(1).lower()))
    cases = []
    for folder, probs in problems.items():
        for pname, dname in probs:
            for dfile, name in domains.get(folder, ()):
                if name == dname:
                    cases.append((f"{dfile}+{pname}", (dfile,), pname))
    for cmd in sorted(CORPUS.glob("*__launch__commands")):
        example = cmd.name.split("__launch__")[0]
        dfiles = tuple(sorted(f.name for f in CORPUS.glob(f"{example}__pddl*__*.pddl")))
        if dfiles:
            cases.append((cmd.name, dfiles, cmd.name))
    term = "plansys2_terminal__test__pddl__commands"
    if (CORPUS / term).exists():
        cases.append(
            (
                f"executor_domain_simple_2+{term}",
                ("plansys2_executor__test__pddl__domain_simple_2.pddl",),
                term,
            )
        )
    return cases


# Pairs the reader must reject, by case id -> a fragment of the expected error. Pairing is by
# domain *name*, and several files of one folder declare the same domain name, so some pairs
# join a problem with a sibling domain it was not written for; the rest are PlanSys2's
# intentionally broken files (corpus/README.md: domain_2_error, problem_simple_3's ':goa',
# problem_unexpected_syntax). Any other case that fails to read fails its tests.
_DE, _EX, _PE = (
    "plansys2_domain_expert__test__pddl__",
    "plansys2_executor__test__pddl__",
    ("plansys2_problem_expert__test__pddl__"),
)
_UNCLOSED = "'(:durative-action move' opened at line 26 is not closed"
_NO_PERSON = "unknown type 'person'"  # a problem of domain_simple paired with a sibling domain
_GOA = "unknown section keyword ':goa'"
EXPECTED_REJECTIONS: dict[str, str] = {
    f"{_DE}domain_2_error.pddl+{_DE}problem_0.pddl": _UNCLOSED,
    f"{_DE}domain_2_error.pddl+{_DE}problem_simple_1.pddl": _UNCLOSED,
    f"{_DE}domain_simple_ext.pddl+{_DE}problem_simple_1.pddl": _NO_PERSON,
    f"{_EX}domain_simple_2.pddl+{_EX}problem_simple_1.pddl": _NO_PERSON,
    f"{_EX}simple_example.pddl+{_EX}problem_simple_1.pddl": _NO_PERSON,
    f"{_EX}domain_simple_2.pddl+{_EX}problem_simple_2.pddl": _NO_PERSON,
    f"{_EX}simple_example.pddl+{_EX}problem_simple_2.pddl": _NO_PERSON,
    f"{_EX}domain_simple.pddl+{_EX}problem_simple_3.pddl": _GOA,
    f"{_EX}domain_simple_2.pddl+{_EX}problem_simple_3.pddl": _GOA,
    f"{_EX}simple_example.pddl+{_EX}problem_simple_3.pddl": _GOA,
    "plansys2_planner__test__pddl__domain_simple.pddl+plansys2_planner__test__pddl__problem_simple_3.pddl": _GOA,
    "plansys2_popf_plan_solver__test__pddl__domain_simple.pddl"
    "+plansys2_popf_plan_solver__test__pddl__problem_simple_3.pddl": _GOA,
    f"{_PE}domain_exists.pddl+{_PE}problem_simple_1.pddl": _NO_PERSON,
    f"{_PE}domain_exists.pddl+{_PE}problem_unexpected_syntax.pddl": _NO_PERSON,
    f"{_PE}domain_simple.pddl+{_PE}problem_unexpected_syntax.pddl": (
        "predicate 'is_teleporter_destination' takes 1 argument but 2 are given"
    ),
    f"{_PE}domain_simple_derived.pddl+{_PE}problem_unexpected_syntax.pddl": (
        "predicate 'is_teleporter_destination' takes 1 argument but 2 are given"
    ),
}
#: How many dry-run cases read cleanly (a test asserts it: a reader regression cannot hide).
READABLE_CASES = 31

_ALL_CASES = dry_run_cases()
#: The readable cases: every test that runs them must fail when one does not read.
CASES = [c for c in _ALL_CASES if c[0] not in EXPECTED_REJECTIONS]
#: The cases the reader must reject (see :data:`EXPECTED_REJECTIONS`).
REJECTED_CASES = [c for c in _ALL_CASES if c[0] in EXPECTED_REJECTIONS]


def replay_commands(pe, text: str) -> None:
    """Apply PlanSys2 terminal commands up to the first planning/execution command; a
    command the KB rejects is skipped, as the terminal prints an error and goes on."""
    from plansys.errors import PlansysError

    for raw in text.splitlines():
        line = raw.strip()
        if not line:
            continue
        if line.startswith(("get plan", "run", "quit")):
            break
        words = line.split(None, 2)
        try:
            if line.startswith("set instance"):
                pe.add_instance(words[2].split()[0], words[2].split()[1])
            elif line.startswith("set predicate"):
                pe.add_fact(words[2])
            elif line.startswith("remove predicate"):
                pe.remove_fact(words[2])
            elif line.startswith("set function"):
                m = re.match(r"\(\s*=\s*(\(.*\))\s*([-+.\d]+)\s*\)", words[2])
                if m:
                    pe.set_fluent(m.group(1), float(m.group(2)))
            elif line.startswith("set goal"):
                pe.set_goal(words[2])
        except PlansysError:
            continue


def load_case(case):
    """(DomainExpert, ProblemExpert) of one dry-run case: the problem file loaded or the
    commands script replayed. A reader error propagates: the calling test fails (cases the
    reader must reject are not in :data:`CASES`; see :data:`EXPECTED_REJECTIONS`)."""
    from plansys.domain_expert import DomainExpert
    from plansys.problem_expert import ProblemExpert

    root = corpus_dir()
    _, dfiles, pfile = case
    de = DomainExpert(*[str(root / d) for d in dfiles])
    pe = ProblemExpert(de)
    if pfile.endswith("commands"):
        replay_commands(pe, (root / pfile).read_text())
    else:
        pe.load_problem(str(root / pfile))
    return de, pe


# --- PlanSys2's executor test case: domain_simple_2, its 6-action plan, the bathroom problem ---

SIMPLE2 = "plansys2_executor__test__pddl__domain_simple_2.pddl"
# The 6-action plan PlanSys2's executor test expects for domain_simple_2 (valid: checked up front)
SIMPLE2_PLAN = """
0.000: (askcharge leia entrance chargingroom)  [5.000]
5.001: (charge leia chargingroom)  [5.000]
10.002: (move leia chargingroom kitchen)  [5.000]
15.003: (move leia kitchen dinning)  [5.000]
20.004: (move leia dinning bedroom)  [5.000]
25.005: (move leia bedroom bathroom)  [5.000]
"""


def simple2():
    """(DomainExpert, ProblemExpert) of domain_simple_2 with tests/data/executor/simple2_bathroom.pddl."""
    from plansys.domain_expert import DomainExpert
    from plansys.problem_expert import ProblemExpert

    de = DomainExpert(str(corpus_file(SIMPLE2)))
    pe = ProblemExpert(de)
    pe.load_problem(str(REPO / "tests" / "data" / "executor" / "simple2_bathroom.pddl"))
    return de, pe
