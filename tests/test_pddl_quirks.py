"""PDDL quirks real files have, read as VAL and Kairos read them, each with a warning;
``strict`` refuses them with an error at their location (tests/data/quirks/)."""

from __future__ import annotations

from pathlib import Path

import pytest

from plansys.domain_expert import DomainExpert
from plansys.errors import PDDLSemanticError, PlansysError
from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem, write_domain, write_problem
from plansys.pddl.model import FluentExpr, NumericEffect
from plansys.pddl.types import TypeHierarchy
from plansys.planner.plan import parse_plan_text
from plansys.problem_expert import ProblemExpert
from plansys.semantics.validate import validate_plan

DATA = Path(__file__).resolve().parent / "data" / "quirks"
PLANS = {
    "zeno": "0.000: (fly plane1 rome paris)  [0.000]",
    "storage": "0.000: (lift h1 c1 a1)  [0.000]",
    "machine_shop": "0.000: (bake kiln0 p1)  [20.000]\n0.000: (warm kiln0)  [8.000]",
}


def read(name: str, strict: bool = False):
    d = read_domain(DATA / f"{name}_domain.pddl", strict=strict)
    return d, read_problem(DATA / f"{name}_problem.pddl", d, strict=strict)


def test_a_bare_zero_ary_function_is_read_as_its_application_with_a_warning():
    d, p = read("zeno")
    fly = d.actions["fly"]
    assert (
        NumericEffect("increase", FluentExpr("total-fuel-used"), FluentExpr("fuel-per-flight")) in fly.effects
    )
    assert p.init_fluents[("total-fuel-used",)] == 0.0
    assert p.metric.expr == FluentExpr("total-fuel-used")
    codes = {w.code for w in (*d.warnings, *p.warnings)}
    assert codes == {"dialect.bare_function"}
    first = d.warnings[0]
    assert (first.file, first.line, first.column) == (str(DATA / "zeno_domain.pddl"), 10, 52)


def test_a_type_under_two_parents_is_a_subtype_of_both():
    d, _ = read("storage")
    area = d.types["area"]
    assert set(area.parents) == {"surface", "place"}
    th = TypeHierarchy(d)
    assert th.is_subtype("area", "surface") and th.is_subtype("area", "place")
    assert "area" in th.subtypes("place") and "area" in th.subtypes("surface")
    assert th.ancestors("area")[-1] == "object"
    assert [w.code for w in d.warnings] == ["semantic.type_with_several_parents"]


def test_an_object_declared_with_two_types_has_both():
    d, p = read("machine_shop")
    assert p.objects["kiln0"].types == ("kiln8", "kiln20")
    assert [w.code for w in p.warnings] == ["semantic.object_with_several_types"]
    pe = ProblemExpert(DomainExpert(d))
    pe.load_problem(p)
    assert pe.universe.is_instance("kiln0", ("kiln8",)) and pe.universe.is_instance("kiln0", ("kiln20",))
    assert pe.universe.objects_of_type("kiln8") == ("kiln0",) == pe.universe.objects_of_type("kiln20")
    pe.add_fact("(ready8 kiln0)")  # either type's predicates accept it
    assert pe.add_instance("kiln0", "kiln20") is False  # it already has that type
    with pytest.raises(PlansysError):
        pe.add_instance("kiln0", "piece")


@pytest.mark.parametrize("name", sorted(PLANS))
def test_each_quirk_round_trips_and_its_plan_validates_in_the_kb_and_from_the_model(name):
    d, p = read(name)
    assert parse_domain(write_domain(d)) == d
    assert parse_problem(write_problem(p, d), None, d) == p
    de = DomainExpert(d)
    pe = ProblemExpert(de)
    pe.load_problem(p)
    assert parse_problem(pe.to_pddl(), None, d) == parse_problem(write_problem(pe.to_problem(), d), None, d)
    plan = parse_plan_text(PLANS[name])
    assert validate_plan(de, pe, plan).ok
    assert validate_plan(d, p, plan).ok


@pytest.mark.parametrize(
    ("name", "file", "line", "column", "code"),
    [
        ("zeno", "zeno_domain.pddl", 10, 52, "dialect.bare_function"),
        ("storage", "storage_domain.pddl", 8, 11, "semantic.type_with_several_parents"),
        ("machine_shop", "machine_shop_problem.pddl", 2, 27, "semantic.object_with_several_types"),
    ],
)
def test_strict_refuses_each_quirk_with_its_location(name, file, line, column, code):
    with pytest.raises(PDDLSemanticError) as err:
        read(name, strict=True)
    e = err.value
    assert (e.location.file, e.location.line, e.location.column) == (str(DATA / file), line, column)
    assert e.code == code and "strict" in e.message


@pytest.mark.parametrize("name", sorted(PLANS))
def test_kairos_reads_each_quirk_file_and_accepts_the_same_plan(name):
    kairos = pytest.importorskip("kairos")
    dom = kairos.load_domain(str(DATA / f"{name}_domain.pddl"))
    prob = kairos.load_problem(str(DATA / f"{name}_problem.pddl"), dom)
    report = kairos.validate(prob, kairos.parse_plan(PLANS[name]))
    assert report.valid, report
