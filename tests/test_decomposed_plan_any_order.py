"""A PlanSys2 factory big enough for ``auto`` to decompose it (10 robots, 75 cars: 314
objects) plans the same from a knowledge base filled in any order as from its file: the
analysis, the split and every subproblem's text follow the canonical order, not the order
the instances, facts and goal's conjuncts were added in."""

from __future__ import annotations

import sys
from pathlib import Path

from plansys.pddl import parse_problem, read_domain
from plansys.planner import Planner
from tests.corpus import corpus_file
from tests.test_plansys2_executor_problems_any_order import FACTORY, _filled

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from factory_problems import plansys2_factory_problem_text  # noqa: E402


def test_a_decomposed_factory_plans_the_same_for_every_insertion_order():
    d = read_domain(corpus_file(FACTORY))
    p = parse_problem(plansys2_factory_problem_text(75, 10), domain=d)
    with Planner(timeout=60.0) as planner:
        from_file = planner.solve(d, p)
        assert from_file.solved and from_file.engine == "decompose", from_file.message
        for seed in range(3):  # added one by one (0, 2) and loaded from a permuted text (1)
            res = planner.solve(d, _filled(d, p, seed))
            assert res.engine == "decompose" and res.plan.to_text() == from_file.plan.to_text()
