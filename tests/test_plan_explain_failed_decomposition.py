"""When ``auto`` tries the decomposition and it gives up, ``--explain`` says so and why, before
the technique that then produced the plan: a user sees that the decomposition was tried,
not only that Kairos planned the whole task."""

from __future__ import annotations

from plansys.pddl import read_domain, read_problem
from plansys.planner import Planner, portfolio
from plansys.planner.outcome import Outcome
from plansys.planner.strategies import decompose
from tests.corpus import corpus_file
from tests.test_decompose_goals_true_at_start import PATROL_AND_RETURN


def test_explain_says_the_decomposition_gave_up_and_why_before_the_plan_kairos_found(monkeypatch, tmp_path):
    # the patrol case with every robot back home, analysed as if it were large (decomposed
    # first), and a decomposition that gives up as it did before it planned such goals again
    monkeypatch.setattr(portfolio, "DECOMPOSE_MIN_OBJECTS", 0)
    monkeypatch.setattr(portfolio, "GROUNDING_LIMIT", 0)
    why = "the merged plan failed validation: the goal does not hold at the end of the plan"
    monkeypatch.setattr(
        decompose.DecomposeStrategy,
        "_solve",
        lambda self, task: Outcome("error", "decompose", message=why, searched=False),
    )
    f = tmp_path / "problem.pddl"
    f.write_text(PATROL_AND_RETURN)
    d = read_domain(corpus_file("examples__plansys2_patrol_navigation_example__pddl__patrol.pddl"))
    with Planner(timeout=20.0) as planner:
        res = planner.solve(d, read_problem(f, d))
    assert res.solved and res.engine == "kairos", res.message
    lines = res.explain
    assert any("decomposed first" in line for line in lines)
    gave_up = [k for k, line in enumerate(lines) if line == f"decompose: gave up (error): {why}"]
    assert gave_up, lines
    assert gave_up[0] < next(k for k, line in enumerate(lines) if line.startswith("kairos: the whole task"))
