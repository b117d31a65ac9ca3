"""Specification of the reader's errors: class, line, column and a message naming the culprit."""

from __future__ import annotations

import time

import pytest

from plansys.errors import ConfigError, PDDLSemanticError, PDDLSyntaxError
from plansys.pddl import parse_domain, parse_problem, read_domain, read_problem
from plansys.pddl.lexer import parse_sexprs

DOMAIN = """(define (domain simple)
  (:requirements :strips :typing)
  (:types robot room - object)
  (:constants base - room)
  (:predicates (robot_at ?r - robot ?ro - room) (free ?ro - room))
  (:functions (battery ?r - robot))
  (:action go :parameters (?r - robot ?a ?b - room)
    :precondition (robot_at ?r ?a)
    :effect (and (robot_at ?r ?b) (not (robot_at ?r ?a)))))
"""


def domain():
    return parse_domain(DOMAIN, "d.pddl")


def problem(objects: str, init: str, goal: str = "(and)", name: str = "simple") -> str:
    return f"(define (problem p)\n  (:domain {name})\n  (:objects {objects})\n  (:init {init})\n  (:goal {goal}))"


def raises(
    cls,
    text: str,
    *,
    line: int,
    column: int,
    words: tuple[str, ...],
    dom=None,
    problem_text=False,
    strict=False,
):
    with pytest.raises(cls) as info:
        if problem_text:
            parse_problem(text, "p.pddl", dom, strict=strict)
        else:
            parse_domain(text, "d.pddl", strict=strict)
    err = info.value
    assert type(err) is cls, f"{type(err).__name__}: {err}"
    assert (err.location.line, err.location.column) == (line, column), str(err)
    for w in words:
        assert w in err.message, err.message
    return err


# ---------------------------------------------------------------- lexical
def test_unbalanced_parentheses_names_where_the_unclosed_list_opened():
    err = raises(
        PDDLSyntaxError,
        "(define (domain d)\n  (:predicates (p)\n",
        line=1,
        column=1,
        words=("never closed", "line 1"),
    )
    assert "'(define'" in err.message
    with pytest.raises(PDDLSyntaxError) as info:
        parse_sexprs("(a\n  (b (c))")
    assert (info.value.location.line, info.value.location.column) == (1, 1)


def test_stray_closing_parenthesis():
    raises(PDDLSyntaxError, "(define (domain d))\n)", line=2, column=1, words=("closes nothing",))


def test_empty_file():
    raises(PDDLSyntaxError, "", line=1, column=1, words=("empty",))
    raises(PDDLSyntaxError, "  ; only a comment\n\n", line=1, column=1, words=("empty",))


def test_missing_define():
    raises(PDDLSyntaxError, "\n(domain d)", line=2, column=1, words=("missing '(define'",))
    raises(PDDLSyntaxError, "hello", line=1, column=1, words=("missing '(define'",))


def test_binary_junk_and_nul_bytes(tmp_path):
    raises(
        PDDLSyntaxError, "(define (domain d)\n (:predicates (p\x00)))", line=2, column=17, words=("U+0000",)
    )
    f = tmp_path / "junk.pddl"
    f.write_bytes(b"(define (domain d)\n  \xff\xfe\x00junk")
    with pytest.raises(PDDLSyntaxError) as info:
        read_domain(f)
    assert info.value.location.file == str(f)
    assert (info.value.location.line, info.value.location.column) == (2, 3)
    assert "not UTF-8" in info.value.message


def test_ten_megabyte_file_is_handled_quickly(tmp_path):
    """A 10 MB file of junk after a valid header is rejected at once, naming the spot."""
    f = tmp_path / "big.pddl"
    f.write_text("(define (domain d) (:predicates (p)))\n" + "(p)" * 3_400_000)
    assert f.stat().st_size > 10_000_000
    start = time.perf_counter()
    with pytest.raises(PDDLSyntaxError) as info:
        read_domain(f)
    assert time.perf_counter() - start < 5.0
    assert (info.value.location.line, info.value.location.column) == (2, 1)
    assert "after the end" in info.value.message


def test_ten_megabyte_problem_is_read(tmp_path):
    n = 200_000
    f = tmp_path / "big_problem.pddl"
    objs = " ".join(f"room_number_{i:07d}" for i in range(n))
    init = "\n".join(f"(free room_number_{i:07d})" for i in range(n))
    f.write_text(
        f"(define (problem big) (:domain simple)\n(:objects {objs} - room)\n(:init {init})\n(:goal (free base)))"
    )
    assert f.stat().st_size > 9_000_000
    start = time.perf_counter()
    p = read_problem(f, domain())
    assert len(p.objects) == n and len(p.init_facts) == n
    assert time.perf_counter() - start < 30.0  # about 3 s on an idle 2-core machine


def test_ten_thousand_nested_and_left_unclosed_is_a_located_syntax_error():
    n = 10_000
    text = (
        "(define (domain d) (:predicates (p))\n (:action a :parameters () :precondition "
        + "(and " * n
        + "(p)"
        + ")" * (n - 1)
        + " :effect (p)))"
    )
    # the outer 'and' swallows ':effect', which is where reading fails; a note adds the imbalance
    raises(
        PDDLSyntaxError,
        text,
        line=2,
        column=42 + 5 * n + 3 + (n - 1) + 1,
        words=("':effect'", "'(define' opened at line 1, column 1 is never closed"),
    )


def test_ten_thousand_nested_non_flattenable_formulas_give_a_clean_error():
    n = 10_000
    text = (
        "(define (domain d) (:predicates (p))\n (:action a :parameters () :precondition "
        + "(not " * n
        + "(p)"
        + ")" * n
        + " :effect (p)))"
    )
    err = raises(PDDLSyntaxError, text, line=2, column=42 + 5 * 201, words=("nesting too deep", "max 200"))
    assert err.location.file == "d.pddl"


def test_missing_file_is_a_user_error(tmp_path):
    with pytest.raises(ConfigError) as info:
        read_domain(tmp_path / "nope.pddl")
    assert "nope.pddl" in str(info.value)


# ---------------------------------------------------------------- grammar
def test_unknown_requirement():
    raises(
        PDDLSyntaxError,
        "(define (domain d)\n  (:requirements :strips :typeing))",
        line=2,
        column=26,
        words=(":typeing", "did you mean ':typing'"),
    )


def test_unknown_section_keyword():
    raises(
        PDDLSyntaxError,
        "(define (domain d)\n  (:predicate (p)))",
        line=2,
        column=4,
        words=(":predicate", "did you mean ':predicates'"),
    )
    raises(
        PDDLSyntaxError,
        problem("", "", "(p)").replace(":goal", ":goa"),
        line=5,
        column=4,
        words=(":goa", "':goal'"),
        problem_text=True,
    )


def test_unknown_keyword_in_action():
    text = "(define (domain d) (:predicates (p))\n (:action a :parameters () :precondtion (p) :effect (p)))"
    raises(PDDLSyntaxError, text, line=2, column=28, words=(":precondtion", "':precondition'"))


def test_timed_condition_in_instantaneous_action():
    text = "(define (domain d) (:predicates (p))\n (:action a :parameters () :precondition (at start (p)) :effect (p)))"
    raises(PDDLSyntaxError, text, line=2, column=42, words=("at start", "durative"))


def test_untimed_condition_in_durative_action():
    text = "(define (domain d) (:predicates (p))\n (:durative-action a :parameters () :duration (= ?duration 1)\n :condition (and (p)) :effect (at end (p))))"
    raises(PDDLSyntaxError, text, line=3, column=18, words=("at start", "over all"))


def test_duration_outside_durative_action():
    text = "(define (domain d) (:functions (f))\n (:action a :parameters () :precondition (> (f) ?duration) :effect (and)))"
    raises(PDDLSemanticError, text, line=2, column=49, words=("?duration",))


# ---------------------------------------------------------------- domain semantics
def test_unknown_type():
    raises(
        PDDLSemanticError,
        "(define (domain d) (:types robot)\n (:predicates (p ?r - robto)))",
        line=2,
        column=23,
        words=("unknown type 'robto'",),
    )
    raises(
        PDDLSemanticError,
        "(define (domain d) (:types robot)\n (:predicates (p ?r - (either robot ghost))))",
        line=2,
        column=37,
        words=("unknown type 'ghost'",),
    )


def test_undeclared_predicate_in_action():
    text = DOMAIN.replace("(robot_at ?r ?b)", "(robot_on ?r ?b)")
    raises(PDDLSemanticError, text, line=9, column=19, words=("undeclared predicate 'robot_on'",))


def test_undeclared_function_in_action():
    text = DOMAIN.replace("(robot_at ?r ?a)\n", "(> (charge ?r) 1)\n")
    raises(PDDLSemanticError, text, line=8, column=23, words=("undeclared function 'charge'",))


def test_wrong_arity_in_action():
    text = DOMAIN.replace(":precondition (robot_at ?r ?a)", ":precondition (robot_at ?r ?a ?b)")
    raises(
        PDDLSemanticError, text, line=8, column=19, words=("'robot_at'", "takes 2 arguments but 3 are given")
    )


def test_undeclared_variable_in_action_body():
    text = DOMAIN.replace("(not (robot_at ?r ?a))", "(not (robot_at ?r ?c))")
    raises(PDDLSemanticError, text, line=9, column=53, words=("undeclared variable '?c'",))


def test_constant_of_the_wrong_type_in_action():
    text = DOMAIN.replace(":precondition (robot_at ?r ?a)", ":precondition (robot_at base ?a)")
    raises(PDDLSemanticError, text, line=8, column=29, words=("'base'", "type 'room'", "expects 'robot'"))


def test_unknown_constant_in_action():
    text = DOMAIN.replace(":precondition (robot_at ?r ?a)", ":precondition (robot_at ?r kitchen)")
    raises(PDDLSemanticError, text, line=8, column=32, words=("unknown constant 'kitchen'",))


def test_duplicate_declarations_in_domain():
    raises(
        PDDLSemanticError,
        "(define (domain d)\n (:predicates (p) (q)\n  (p ?x)))",
        line=3,
        column=4,
        words=("'p'", "twice", "line 2"),
    )
    raises(
        PDDLSemanticError,
        "(define (domain d) (:predicates (p))\n (:action a :effect (p))\n (:action A :effect (p)))",
        line=3,
        column=11,
        words=("'A'", "twice", "line 2"),
    )


def test_type_cycle():
    with pytest.raises(PDDLSemanticError) as info:
        parse_domain("(define (domain d) (:types a - b b - a))")
    assert "cycle" in info.value.message


# ---------------------------------------------------------------- problem semantics
def test_wrong_arity_in_init():
    raises(
        PDDLSemanticError,
        problem("r - robot k - room", "\n   (robot_at r)"),
        line=5,
        column=4,
        words=("'robot_at'", "takes 2 arguments but 1 is given"),
        dom=domain(),
        problem_text=True,
    )


def test_object_of_the_wrong_type_in_init():
    raises(
        PDDLSemanticError,
        problem("r - robot k - room", "\n   (robot_at k k)"),
        line=5,
        column=14,
        words=("'k'", "type 'room'", "expects 'robot'"),
        dom=domain(),
        problem_text=True,
    )


def test_function_argument_of_the_wrong_type_in_init():
    raises(
        PDDLSemanticError,
        problem("r - robot k - room", "(= (battery k) 3)"),
        line=4,
        column=22,
        words=("'k'", "'battery'"),
        dom=domain(),
        problem_text=True,
    )


def test_undeclared_predicate_in_init():
    raises(
        PDDLSemanticError,
        problem("r - robot", "(robot_near r)"),
        line=4,
        column=11,
        words=("undeclared predicate 'robot_near'",),
        dom=domain(),
        problem_text=True,
    )


def test_duplicate_object():
    raises(
        PDDLSemanticError,
        problem("r - robot\n  k r - robot", ""),
        line=4,
        column=5,
        words=("'r'", "twice", "line 3"),
        dom=domain(),
        problem_text=True,
    )


def test_object_redeclared_with_another_type_is_refused_in_strict_mode():
    # read with a warning otherwise (IPC temporal-machine-shop): tests/test_pddl_quirks.py
    err = raises(
        PDDLSemanticError,
        problem("r - robot\n  r - room", ""),
        line=4,
        column=3,
        words=("'r'", "'room'", "'robot'", "strict"),
        dom=domain(),
        problem_text=True,
        strict=True,
    )
    assert err.code == "semantic.object_with_several_types"
    raises(
        PDDLSemanticError,
        problem("base - robot", ""),
        line=3,
        column=13,
        words=("'base'", "constant"),
        dom=domain(),
        problem_text=True,
    )


def test_unknown_type_of_object():
    raises(
        PDDLSemanticError,
        problem("r - droid", ""),
        line=3,
        column=17,
        words=("unknown type 'droid'",),
        dom=domain(),
        problem_text=True,
    )


def test_goal_over_an_unknown_object():
    raises(
        PDDLSemanticError,
        problem("r - robot", "", "\n  (and (robot_at r kitchen))"),
        line=6,
        column=20,
        words=("unknown object 'kitchen'",),
        dom=domain(),
        problem_text=True,
    )


def test_problem_for_another_domain():
    raises(
        PDDLSemanticError,
        problem("", "", name="other"),
        line=2,
        column=12,
        words=("'other'", "'simple'"),
        dom=domain(),
        problem_text=True,
    )


def test_empty_domain_name_in_problem():
    raises(
        PDDLSyntaxError,
        "(define (problem p)\n  (:domain ))",
        line=2,
        column=3,
        words=("(:domain NAME)",),
        problem_text=True,
    )


def test_domain_given_where_problem_expected_and_vice_versa():
    raises(
        PDDLSyntaxError,
        DOMAIN,
        line=1,
        column=9,
        words=("domain definition", "problem was expected"),
        problem_text=True,
    )
    raises(
        PDDLSyntaxError,
        problem("", ""),
        line=1,
        column=9,
        words=("problem definition", "domain was expected"),
    )


def test_error_string_is_one_line_with_file_line_and_column():
    with pytest.raises(PDDLSemanticError) as info:
        parse_problem(problem("r - robot", "(robot_at r nowhere)"), "p.pddl", domain())
    text = str(info.value)
    assert text.startswith("p.pddl:4:22: ") and "\n" not in text


# ---------------------------------------------------------------- robustness
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from plansys.errors import PlansysError  # noqa: E402

_PIECES = [
    "(",
    ")",
    " ",
    "\n",
    "define",
    "domain",
    "problem",
    ":action",
    ":durative-action",
    ":parameters",
    ":precondition",
    ":effect",
    ":duration",
    ":condition",
    "and",
    "or",
    "not",
    "at",
    "start",
    "end",
    "over",
    "all",
    "=",
    ">=",
    "-",
    "+",
    "?x",
    "?duration",
    "robot_at",
    "free",
    "base",
    "robot",
    "5",
    ":types",
    ":predicates",
    ":objects",
    ":init",
    ":goal",
    ";c\n",
    "forall",
    "when",
    "\x00",
    "é",
]


_DOMAIN = domain()


@settings(max_examples=200, deadline=None, database=None)
@given(st.lists(st.sampled_from(_PIECES), max_size=60))
def test_random_token_soup_only_ever_raises_plansys_errors(pieces):
    text = "".join(pieces)
    for fn in (lambda: parse_domain(text, "x"), lambda: parse_problem(text, "x", _DOMAIN)):
        try:
            fn()
        except PlansysError as err:
            assert err.location is not None and err.message


@settings(max_examples=200, deadline=None, database=None)
@given(
    st.integers(0, len(DOMAIN)), st.integers(1, 40), st.sampled_from(["", "(", ")", " ?z", " (p)", ":goal"])
)
def test_damaged_domain_only_ever_raises_plansys_errors(at, length, insert):
    text = DOMAIN[:at] + insert + DOMAIN[at + length :]
    try:
        parse_domain(text, "x")
    except PlansysError as err:
        assert err.location is not None and err.message


def test_valid_but_unsupported_section_says_so():
    raises(
        PDDLSyntaxError,
        "(define (problem p) (:domain d)\n (:constraints (and)))",
        line=2,
        column=3,
        words=("':constraints'", "not supported"),
        problem_text=True,
    )


def test_unclosed_section_swallowing_the_next_names_where_the_paren_is_missing():
    text = "(define (domain d)\n (:predicates (p)\n (:action a :parameters () :effect (p)))"
    raises(
        PDDLSyntaxError,
        text,
        line=2,
        column=18,
        words=("'(:predicates' opened at line 2 is not closed", "'(:action a' at line 3"),
    )
