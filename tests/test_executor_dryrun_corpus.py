"""Dry run of every solvable PlanSys2 corpus problem ends with the goal satisfied in the KB.

Pairing: a problem file is paired with every (non ``_processed``) domain of its origin folder
whose domain name it names; a ``launch/commands`` script of an example is replayed (set
instance / predicate / function / goal, up to the first ``get plan`` / ``run`` / ``quit``)
against the domain(s) of the example's ``pddl`` folder(s). Unsolvable pairs are skipped
(the planner proves them unsolvable); everything solvable must execute to its goal.
"""
from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path

import pytest

from tests.corpus import CORPUS, corpus_dir

PROBLEM = re.compile(r"\(\s*define\s*\(\s*problem", re.I)
DOMAIN = re.compile(r"\(\s*define\s*\(\s*domain\s+([^\s()]+)", re.I)
DOMAIN_OF_PROBLEM = re.compile(r"\(\s*:domain\s+([^\s()]+)", re.I)


def _cases() -> list[tuple[str, tuple[str, ...], str]]:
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
        cases.append((f"executor_domain_simple_2+{term}", ("plansys2_executor__test__pddl__domain_simple_2.pddl",), term))
    return cases


CASES = _cases()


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


def test_corpus_has_cases():
    corpus_dir()
    assert len(CASES) >= 15


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_dry_run_reaches_the_goal(case, planner):
    from plansys.domain_expert import DomainExpert
    from plansys.errors import PlansysError
    from plansys.executor import Executor, SimClock, dry_run_registry
    from plansys.problem_expert import ProblemExpert

    root = corpus_dir()
    _, dfiles, pfile = case
    try:
        de = DomainExpert(*[str(root / d) for d in dfiles])
        pe = ProblemExpert(de)
        if pfile.endswith("commands"):
            replay_commands(pe, (root / pfile).read_text())
        else:
            pe.load_problem(str(root / pfile))
    except PlansysError as exc:
        pytest.skip(f"not loadable (reader's business): {exc}")
    res = planner.solve(de.domain, pe.to_problem())
    if res.status == "unsolvable" and "concurrency" in res.message:
        res = _temporal_plan(de, pe, dfiles, pfile)
    if res.status == "unsolvable":
        pytest.skip(f"unsolvable: {res.message[:100]}")
    assert res.solved, f"planner: {res.status} {res.message}"
    ex = Executor(de, pe, res.plan, dry_run_registry(), SimClock())
    result = ex.run(timeout=10_000)
    assert result.status == "succeeded", result.message
    assert pe.is_goal_satisfied()
    assert all(a.state == "succeeded" for a in result.actions)
    assert len(result.actions) == len(res.plan)


def test_executor_corpus_simple_2_gives_the_six_action_plan_starting_with_askcharge(planner):
    from plansys.domain_expert import DomainExpert
    from plansys.executor import Executor, SimClock, dry_run_registry
    from plansys.problem_expert import ProblemExpert

    root = corpus_dir()
    de = DomainExpert(str(root / "plansys2_executor__test__pddl__domain_simple_2.pddl"))
    pe = ProblemExpert(de)
    replay_commands(pe, (root / "plansys2_terminal__test__pddl__commands").read_text())
    ex = Executor(de, pe, None, dry_run_registry(), SimClock(), planner)
    res = ex.run()
    assert res.status == "succeeded"
    assert len(res.actions) == 6
    assert res.actions[0].label == "askcharge leia entrance chargingroom"
    assert ("robot_at", "leia", "bathroom") in pe.state.facts


_TEMPORAL: dict[tuple, object] = {}


def _temporal_plan(de, pe, dfiles, pfile):
    """The in-process search plans sequentially; a problem that may need concurrency goes
    to a temporal engine (tamer), once per distinct file content (the corpus has copies)."""
    import hashlib

    from plansys.planner import Planner

    root = corpus_dir()
    key = tuple(hashlib.sha1((root / f).read_bytes()).hexdigest() for f in (*dfiles, pfile))
    if key not in _TEMPORAL:
        with Planner("tamer", timeout=20.0) as p:
            _TEMPORAL[key] = p.solve(de.domain, pe.to_problem())
    return _TEMPORAL[key]


@pytest.fixture(scope="module")
def planner():
    from plansys.planner import Planner

    p = Planner("native", timeout=10.0, native_budget_s=10.0)
    yield p
    p.close()
