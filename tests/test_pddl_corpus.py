"""Conformance on PlanSys2's own PDDL files (../shared/corpus/plansys2; skipped when absent)."""

from __future__ import annotations

import pytest

from plansys.errors import PDDLSemanticError, PDDLSyntaxError
from plansys.pddl import (
    merge_domains,
    parse_domain,
    parse_problem,
    read_domain,
    read_problem,
    write_domain,
    write_problem,
)
from tests.corpus import corpus_file

P = "plansys2_"
BROKEN_DOMAINS = {
    # Each copy leaves a different action unclosed; the ')' belongs right after its
    # ':effect (and ...)' (line, column), before the next action (line).
    # file -> (error line, error column, line where the action opened, its name, next action's line)
    P + "domain_expert__test__pddl__domain_2_error.pddl": (35, 6, 26, "move", 37),
    P + "popf_plan_solver__test__pddl__domain_2_error.pddl": (46, 6, 38, "talk", 49),
}
DOMAINS = [
    "examples__plansys2_bt_example__pddl__bt_example.pddl",
    "examples__plansys2_cascade_example__pddl__cascade_example.pddl",
    "examples__plansys2_multidomain_example__pddl_1__domain_1.pddl",
    "examples__plansys2_multidomain_example__pddl_2__domain_2.pddl",
    "examples__plansys2_patrol_navigation_example__pddl__patrol.pddl",
    "examples__plansys2_simple_example__pddl__simple_example.pddl",
    "examples__plansys2_simple_example_py__pddl__simple_example.pddl",
    P + "domain_expert__test__pddl__domain_1_ok.pddl",
    P + "domain_expert__test__pddl__domain_charging.pddl",
    P + "domain_expert__test__pddl__domain_simple.pddl",
    P + "domain_expert__test__pddl__domain_simple_constants.pddl",
    P + "domain_expert__test__pddl__domain_simple_constants_processed.pddl",
    P + "domain_expert__test__pddl__domain_simple_derived.pddl",
    P + "domain_expert__test__pddl__domain_simple_derived_processed.pddl",
    P + "domain_expert__test__pddl__domain_simple_ext.pddl",
    P + "domain_expert__test__pddl__domain_simple_processed.pddl",
    P + "domain_expert__test__pddl__factory.pddl",
    P + "domain_expert__test__pddl__factory_processed.pddl",
    P + "executor__test__pddl__domain_charging.pddl",
    P + "executor__test__pddl__domain_simple.pddl",
    P + "executor__test__pddl__domain_simple_2.pddl",
    P + "executor__test__pddl__simple_example.pddl",
    P + "pddl_parser__test__pddl__dom1.pddl",
    P + "planner__test__pddl__domain_simple.pddl",
    P + "planner__test__pddl__domain_simple_constants.pddl",
    P + "popf_plan_solver__test__pddl__domain_1_ok.pddl",
    P + "popf_plan_solver__test__pddl__domain_simple.pddl",
    P + "problem_expert__test__pddl__domain_charging.pddl",
    P + "problem_expert__test__pddl__domain_exists.pddl",
    P + "problem_expert__test__pddl__domain_simple.pddl",
    P + "problem_expert__test__pddl__domain_simple_constants.pddl",
    P + "problem_expert__test__pddl__domain_simple_derived.pddl",
    P + "terminal__test__pddl__simple_example.pddl",
    P + "tests__test_1__pddl__test_1.pddl",
]
# problem -> the domain of the same origin folder it is meant for
PAIRS = {
    P + "domain_expert__test__pddl__problem_0.pddl": P + "domain_expert__test__pddl__domain_simple.pddl",
    P + "domain_expert__test__pddl__problem_charging.pddl": P
    + "domain_expert__test__pddl__domain_charging.pddl",
    P + "domain_expert__test__pddl__problem_simple_1.pddl": P
    + "domain_expert__test__pddl__domain_simple.pddl",
    P + "executor__test__pddl__problem_simple_1.pddl": P + "executor__test__pddl__domain_simple.pddl",
    P + "executor__test__pddl__problem_simple_2.pddl": P + "executor__test__pddl__domain_simple.pddl",
    P + "pddl_parser__test__pddl__prob1.pddl": P + "pddl_parser__test__pddl__dom1.pddl",
    P + "planner__test__pddl__problem_simple_1.pddl": P + "planner__test__pddl__domain_simple.pddl",
    P + "planner__test__pddl__problem_simple_2.pddl": P + "planner__test__pddl__domain_simple.pddl",
    P + "planner__test__pddl__problem_simple_constants_1.pddl": P
    + "planner__test__pddl__domain_simple_constants.pddl",
    P + "planner__test__pddl__problem_simple_constants_2.pddl": P
    + "planner__test__pddl__domain_simple_constants.pddl",
    P + "popf_plan_solver__test__pddl__problem_simple_1.pddl": P
    + "popf_plan_solver__test__pddl__domain_simple.pddl",
    P + "popf_plan_solver__test__pddl__problem_simple_2.pddl": P
    + "popf_plan_solver__test__pddl__domain_simple.pddl",
    P + "problem_expert__test__pddl__problem_charging.pddl": P
    + "problem_expert__test__pddl__domain_charging.pddl",
    P + "problem_expert__test__pddl__problem_simple_1.pddl": P
    + "problem_expert__test__pddl__domain_simple.pddl",
    P + "problem_expert__test__pddl__problem_simple_constants_1.pddl": P
    + "problem_expert__test__pddl__domain_simple_constants.pddl",
    P + "problem_expert__test__pddl__problem_simple_constants_2.pddl": P
    + "problem_expert__test__pddl__domain_simple_constants.pddl",
    P + "terminal__test__pddl__problem_charging.pddl": P + "terminal__test__pddl__simple_example.pddl",
}
GOA = [
    P + "executor__test__pddl__problem_simple_3.pddl",
    P + "planner__test__pddl__problem_simple_3.pddl",
    P + "popf_plan_solver__test__pddl__problem_simple_3.pddl",
]
EMPTY_DOMAIN = [
    P + "problem_expert__test__pddl__problem_empty_domain.pddl",
    P + "terminal__test__pddl__problem_empty_domain.pddl",
]


def test_the_tables_cover_every_corpus_pddl_file():
    from tests.corpus import corpus_dir

    names = {p.name for p in corpus_dir().glob("*.pddl")}
    listed = set(DOMAINS) | set(PAIRS) | set(BROKEN_DOMAINS) | set(GOA) | set(EMPTY_DOMAIN)
    listed.add(P + "problem_expert__test__pddl__problem_unexpected_syntax.pddl")
    assert names == listed


@pytest.mark.parametrize("name", DOMAINS)
def test_every_well_formed_domain_reads_and_round_trips(name):
    d = read_domain(corpus_file(name))
    assert d.actions or d.durative_actions
    assert parse_domain(write_domain(d)) == d


@pytest.mark.parametrize("problem_name", sorted(PAIRS))
def test_every_problem_reads_against_its_domain_and_round_trips(problem_name):
    d = read_domain(corpus_file(PAIRS[problem_name]))
    p = read_problem(corpus_file(problem_name), d)
    assert p.domain_name == d.name
    assert parse_problem(write_problem(p, d), None, d) == p


@pytest.mark.parametrize("name", sorted(BROKEN_DOMAINS))
def test_domain_2_error_is_rejected_naming_the_broken_action(name):
    line, column, opened, action, next_line = BROKEN_DOMAINS[name]
    with pytest.raises(PDDLSyntaxError) as info:
        read_domain(corpus_file(name))
    err = info.value
    assert err.location.file.endswith(name)
    assert (err.location.line, err.location.column) == (line, column)
    assert f"'(:durative-action {action}' opened at line {opened} is not closed" in err.message
    assert f"at line {next_line}" in err.message and "')' is probably missing" in err.message


@pytest.mark.parametrize("name", GOA)
def test_problem_simple_3_fails_on_goa(name):
    with pytest.raises(PDDLSyntaxError) as info:
        read_problem(corpus_file(name))
    assert (info.value.location.line, info.value.location.column) == (14, 4)
    assert "':goa'" in info.value.message


@pytest.mark.parametrize("name", EMPTY_DOMAIN)
def test_problem_with_empty_domain_name_is_rejected(name):
    # '(:domain )' names no domain, so no domain can be checked against: reject it.
    with pytest.raises(PDDLSyntaxError) as info:
        read_problem(corpus_file(name))
    assert (info.value.location.line, info.value.location.column) == (2, 3)
    assert "(:domain NAME)" in info.value.message


def test_problem_unexpected_syntax_is_rejected_at_its_first_bad_fact():
    d = read_domain(corpus_file(P + "problem_expert__test__pddl__domain_simple.pddl"))
    with pytest.raises(PDDLSemanticError) as info:
        read_problem(corpus_file(P + "problem_expert__test__pddl__problem_unexpected_syntax.pddl"), d)
    assert info.value.location.line == 16  # "too many rooms specified"
    assert "'is_teleporter_destination' takes 1 argument but 2 are given" in info.value.message
    # and the second deliberate mistake (a robot where a room is expected) is caught too
    text = corpus_file(P + "problem_expert__test__pddl__problem_unexpected_syntax.pddl").read_text()
    text = text.replace("(is_teleporter_destination kitchen bedroom)", "")
    with pytest.raises(PDDLSemanticError) as info:
        parse_problem(text, "x.pddl", d)
    assert info.value.location.line == 18 and "'leia'" in info.value.message


def test_problem_0_is_a_near_empty_problem():
    d = read_domain(corpus_file(P + "domain_expert__test__pddl__domain_simple.pddl"))
    p = read_problem(corpus_file(P + "domain_expert__test__pddl__problem_0.pddl"), d)
    assert p.name == "void" and p.objects == {} and not p.init_facts


def test_domain_simple_has_one_instantaneous_and_three_durative_actions():
    d = read_domain(corpus_file(P + "domain_expert__test__pddl__domain_simple.pddl"))
    assert list(d.actions) == ["move_person"]
    assert sorted(d.durative_actions) == ["approach", "move", "talk"]


def test_merging_domain_simple_with_domain_simple_ext_gives_five_durative_actions():
    a = read_domain(corpus_file(P + "domain_expert__test__pddl__domain_simple.pddl"))
    b = read_domain(corpus_file(P + "domain_expert__test__pddl__domain_simple_ext.pddl"))
    m = merge_domains([a, b])
    assert sorted(m.durative_actions) == ["approach", "move", "pick_object", "place_object", "talk"]
    assert len(m.actions) == 1 and "pickable_object" in m.types


def test_processed_domains_equal_their_sources():
    """PlanSys2's re-emission (*_processed) reads to the same model as the original."""
    for base in ("domain_simple", "domain_simple_constants", "domain_simple_derived", "factory"):
        src = read_domain(corpus_file(f"{P}domain_expert__test__pddl__{base}.pddl"))
        processed = read_domain(corpus_file(f"{P}domain_expert__test__pddl__{base}_processed.pddl"))
        assert src.predicates == processed.predicates and src.durative_actions == processed.durative_actions
        assert src.actions == processed.actions and src.types == processed.types


def test_case_insensitive_objects_in_problem():
    d = read_domain(corpus_file(P + "planner__test__pddl__domain_simple.pddl"))
    p = read_problem(corpus_file(P + "planner__test__pddl__problem_simple_1.pddl"), d)
    assert "jack" in p.objects and p.display("jack") == "Jack"


def test_every_dry_run_case_reads_and_the_count_of_readable_cases_is_pinned():
    """The dry-run and py_trees-bridge tests run :data:`CASES`; a reader regression must
    fail here (and there), never shrink the set silently."""
    from tests.corpus import CASES, READABLE_CASES, corpus_dir, load_case

    corpus_dir()
    loaded = [load_case(case) for case in CASES]
    assert len(loaded) == READABLE_CASES


def test_the_expected_rejections_are_rejected_with_their_error():
    from plansys.errors import PlansysError
    from tests.corpus import EXPECTED_REJECTIONS, REJECTED_CASES, corpus_dir, load_case

    corpus_dir()
    assert {c[0] for c in REJECTED_CASES} == set(EXPECTED_REJECTIONS)
    for case in REJECTED_CASES:
        with pytest.raises(PlansysError) as err:
            load_case(case)
        assert EXPECTED_REJECTIONS[case[0]] in str(err.value), case[0]
