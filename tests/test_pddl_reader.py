"""Specification of the PDDL reader: what each construct of PDDL 2.1 becomes in the model."""

from __future__ import annotations

from pathlib import Path

import pytest

from plansys.pddl import TypeHierarchy, parse_domain, parse_problem, read_domain, read_problem
from plansys.pddl.lexer import SAtom, SList, parse_sexprs, tokenize
from plansys.pddl.model import (
    TRUE,
    AddEffect,
    And,
    Atom,
    BinaryOp,
    Compare,
    ConditionalEffect,
    DeleteEffect,
    DurationConstraint,
    DurationRef,
    Equals,
    Exists,
    FluentExpr,
    Forall,
    ForallEffect,
    GroundAtom,
    Imply,
    Negate,
    Not,
    Number,
    NumericEffect,
    ObjectRef,
    Or,
    Parameter,
    TimedLiteral,
    Variable,
)

REPO = Path(__file__).resolve().parent.parent
V = Variable
O = ObjectRef


def dom(body: str, reqs: str = ":strips :typing :durative-actions :fluents :adl") -> str:
    return f"(define (domain t) (:requirements {reqs}) {body})"


ROBOTS = """
(:types robot room - object fast_robot - robot)
(:predicates (robot_at ?r - robot ?ro - room) (connected ?a ?b - room) (free ?ro - room))
(:functions (battery ?r - robot) (distance ?a ?b - room) - number (speed ?r - robot))
"""


# ---------------------------------------------------------------- lexer
def test_lexer_keeps_line_and_column_of_atoms_and_lists():
    tree = parse_sexprs("; comment (\n(define\n  (Domain X))", "f.pddl")
    root = tree[0]
    assert isinstance(root, SList) and (root.line, root.column) == (2, 1)
    assert isinstance(root[0], SAtom) and root[0].text == "define"
    inner = root[1]
    assert (inner.line, inner.column) == (3, 3)
    assert (inner[0].text, inner[0].raw, inner[0].line, inner[0].column) == ("domain", "Domain", 3, 4)
    assert inner[1].loc.file == "f.pddl"


def test_tokenize_drops_comments_and_splits_glued_parens():
    toks = tokenize("(at start(and a)) ; (not a token\n)")
    assert [t.text for t in toks] == ["(", "at", "start", "(", "and", "a", ")", ")", ")"]
    assert (toks[-1].line, toks[-1].column) == (2, 1)


# ---------------------------------------------------------------- the study's content
def test_simple_content_domain_and_problem():
    d = read_domain(REPO / "domains" / "simple.pddl")
    move = d.durative_actions["move"]
    assert move.params == (
        Parameter("?r", ("robot",)),
        Parameter("?r1", ("room",)),
        Parameter("?r2", ("room",)),
    )
    assert move.duration == (DurationConstraint("=", Number(5.0)),)
    assert move.condition_start == And(
        (Atom("robot_at", (V("?r"), V("?r1"))), Atom("connected", (V("?r1"), V("?r2"))))
    )
    assert move.condition_overall == Atom("connected", (V("?r1"), V("?r2")))
    assert move.effects_start == (DeleteEffect(Atom("robot_at", (V("?r"), V("?r1")))),)
    assert move.effects_end == (AddEffect(Atom("robot_at", (V("?r"), V("?r2")))),)
    p = read_problem(REPO / "problems" / "simple.pddl", d)
    assert set(p.objects) == {"r2d2", "bedroom", "living", "kitchen"}
    assert GroundAtom("robot_at", ("r2d2", "bedroom")) in p.init_facts
    assert {f.args for f in p.init_facts if f.predicate == "connected"} == {
        ("bedroom", "living"),
        ("living", "bedroom"),
        ("living", "kitchen"),
        ("kitchen", "living"),
    }
    assert p.goal == And((Atom("robot_at", (O("r2d2"), O("kitchen"))),))


def test_simple_content_plans_two_moves_with_a_real_planner():
    pytest.importorskip("up_tamer")
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    from plansys.pddl import write_domain, write_problem

    d = read_domain(REPO / "domains" / "simple.pddl")
    p = read_problem(REPO / "problems" / "simple.pddl", d)
    get_environment().credits_stream = None
    up = PDDLReader().parse_problem_string(write_domain(d), write_problem(p, d))
    with OneshotPlanner(name="tamer") as planner:
        result = planner.solve(up)
    steps = [(a.action.name, *(str(x) for x in a.actual_parameters)) for _, a, _ in result.plan.timed_actions]
    assert steps == [("move", "r2d2", "bedroom", "living"), ("move", "r2d2", "living", "kitchen")]


# ---------------------------------------------------------------- names and case
def test_names_are_lower_case_and_spelling_is_kept():
    d = parse_domain("(DEFINE (DOMAIN Simple) (:Types Robot) (:PREDICATES (Robot_At ?R - Robot)))")
    assert d.name == "simple" and "robot" in d.types and "robot_at" in d.predicates
    assert d.predicates["robot_at"].params == (Parameter("?r", ("robot",)),)
    assert d.display("robot_at") == "Robot_At" and d.display("simple") == "Simple"
    p = parse_problem(
        "(define (problem P) (:domain simple) (:objects R2D2 - robot) (:init (ROBOT_AT r2d2)))", None, d
    )
    assert GroundAtom("robot_at", ("r2d2",)) in p.init_facts and p.display("r2d2") == "R2D2"


def test_untyped_names_get_type_object():
    d = parse_domain("(define (domain u) (:constants a b) (:predicates (p ?x ?y)))")
    assert d.constants["a"].type == "object"
    assert d.predicates["p"].params == (Parameter("?x"), Parameter("?y"))
    assert d.types == {}


# ---------------------------------------------------------------- types
def test_multi_level_types_and_either():
    d = parse_domain(
        dom("""
      (:types vehicle - object car truck - vehicle sports_car - car place)
      (:predicates (at_place ?v - (either car truck) ?p - place))""")
    )
    assert {n: t.parent for n, t in d.types.items()} == {
        "vehicle": "object",
        "car": "vehicle",
        "truck": "vehicle",
        "sports_car": "car",
        "place": "object",
    }
    assert d.predicates["at_place"].params[0].types == ("car", "truck")


def test_parent_named_only_after_dash_is_a_top_level_type():
    d = parse_domain("(define (domain x) (:types a b - c))")
    assert d.types["c"].parent == "object" and d.types["a"].parent == "c"


def test_type_hierarchy_queries():
    d = parse_domain(dom("(:types vehicle - object car truck - vehicle sports_car - car place)"))
    th = TypeHierarchy(d)
    assert th.ancestors("sports_car") == ("car", "vehicle", "object")
    assert th.ancestors("object") == ()
    assert th.subtypes("vehicle") == ("car", "truck", "sports_car")  # excludes itself
    assert th.subtypes("vehicle", include_self=True)[0] == "vehicle"
    assert th.subtypes("place") == ()
    assert (
        th.is_subtype("sports_car", "vehicle")
        and th.is_subtype("car", "car")
        and th.is_subtype("place", "object")
    )
    assert not th.is_subtype("vehicle", "car") and not th.is_subtype("nope", "object")
    assert th.matches("sports_car", ("truck", "car")) and not th.matches("place", ("truck", "car"))
    assert th.matches("truck", "vehicle")


# ---------------------------------------------------------------- sections
def test_sections_in_any_order_empty_sections_and_comments_anywhere():
    d = parse_domain("""
    ; leading comment
    (define (domain x) ; after header
      (:action go :parameters (?a - thing) :precondition (p ?a) :effect (not (p ?a)))
      (:functions )   ; empty, as PlanSys2 writes it
      (:predicates (p ?x - thing) ; inline
      )
      (:constants )
      (:types thing)
      (:requirements :strips :typing))
    """)
    assert list(d.actions) == ["go"] and d.functions == {} and d.constants == {}
    assert d.actions["go"].effects == (DeleteEffect(Atom("p", (V("?a"),))),)


def test_functions_with_optional_number_type_and_groups():
    d = parse_domain(dom("(:types r) (:functions (f ?x - r) (g) - number (h ?x - r))"))
    assert {n: (f.type, f.arity) for n, f in d.functions.items()} == {
        "f": ("number", 1),
        "g": ("number", 0),
        "h": ("number", 1),
    }


# ---------------------------------------------------------------- actions and formulas
def test_instantaneous_action_with_all_connectives():
    d = parse_domain(
        dom(
            ROBOTS
            + """
      (:constants base - room)
      (:action a :parameters (?r - robot ?x ?y - room)
        :precondition (and (or (robot_at ?r ?x) (not (free ?x)))
                           (imply (connected ?x ?y) (free ?y))
                           (exists (?z - room) (connected ?y ?z))
                           (forall (?z) (not (= ?z base)))
                           (not (= ?x ?y)))
        :effect (and (robot_at ?r ?y) (not (robot_at ?r ?x))
                     (when (free ?y) (and (not (free ?y))))
                     (forall (?z - room) (when (connected ?y ?z) (free ?z)))
                     (decrease (battery ?r) (distance ?x ?y))))"""
        )
    )
    a = d.actions["a"]
    r, x, y, z = V("?r"), V("?x"), V("?y"), V("?z")
    assert a.precondition == And(
        (
            Or((Atom("robot_at", (r, x)), Not(Atom("free", (x,))))),
            Imply(Atom("connected", (x, y)), Atom("free", (y,))),
            Exists((Parameter("?z", ("room",)),), Atom("connected", (y, z))),
            Forall((Parameter("?z"),), Not(Equals(z, O("base")))),
            Not(Equals(x, y)),
        )
    )
    assert a.effects == (
        AddEffect(Atom("robot_at", (r, y))),
        DeleteEffect(Atom("robot_at", (r, x))),
        ConditionalEffect(Atom("free", (y,)), (DeleteEffect(Atom("free", (y,))),)),
        ForallEffect(
            (Parameter("?z", ("room",)),),
            (ConditionalEffect(Atom("connected", (y, z)), (AddEffect(Atom("free", (z,))),)),),
        ),
        NumericEffect("decrease", FluentExpr("battery", (r,)), FluentExpr("distance", (x, y))),
    )


def test_equality_versus_numeric_comparison_is_decided_by_argument_kind():
    d = parse_domain(
        dom(
            ROBOTS
            + """
      (:action a :parameters (?r - robot ?x ?y - room)
        :precondition (and (= ?x ?y) (= (battery ?r) 10) (= 10 (battery ?r)) (>= (battery ?r) (distance ?x ?y)) (< 1 2.5))
        :effect (and))"""
        )
    )
    args = d.actions["a"].precondition.args
    assert args[0] == Equals(V("?x"), V("?y"))
    assert args[1] == Compare("=", FluentExpr("battery", (V("?r"),)), Number(10.0))
    assert args[2] == Compare("=", Number(10.0), FluentExpr("battery", (V("?r"),)))
    assert args[3].op == ">=" and args[4] == Compare("<", Number(1.0), Number(2.5))


def test_arithmetic_is_folded_left_and_unary_minus_is_negate():
    d = parse_domain(
        dom(
            ROBOTS
            + """
      (:action a :parameters (?r - robot)
        :precondition (> (+ 1 2 3) (- (battery ?r)))
        :effect (assign (battery ?r) (* (- 4 1 1) (/ 1 2))))"""
        )
    )
    pre = d.actions["a"].precondition
    assert pre.left == BinaryOp("+", BinaryOp("+", Number(1.0), Number(2.0)), Number(3.0))
    assert pre.right == Negate(FluentExpr("battery", (V("?r"),)))
    eff = d.actions["a"].effects[0]
    assert eff.value == BinaryOp(
        "*",
        BinaryOp("-", BinaryOp("-", Number(4.0), Number(1.0)), Number(1.0)),
        BinaryOp("/", Number(1.0), Number(2.0)),
    )


def test_all_numeric_effect_operators():
    ops = ["assign", "increase", "decrease", "scale-up", "scale-down"]
    body = " ".join(f"({op} (battery ?r) 2)" for op in ops)
    d = parse_domain(dom(ROBOTS + f"(:action a :parameters (?r - robot) :effect (and {body}))"))
    assert [e.op for e in d.actions["a"].effects] == ops


def test_nested_and_is_flattened():
    d = parse_domain(
        dom(
            ROBOTS
            + "(:action a :parameters (?x - room) :precondition (and (free ?x) (and (and (free ?x)) (connected ?x ?x))) :effect (and (and (free ?x))))"
        )
    )
    a = d.actions["a"]
    assert a.precondition == And(
        (Atom("free", (V("?x"),)), Atom("free", (V("?x"),)), Atom("connected", (V("?x"), V("?x"))))
    )
    assert a.effects == (AddEffect(Atom("free", (V("?x"),))),)


def test_empty_precondition_and_missing_parameters():
    d = parse_domain(dom("(:predicates (p)) (:action a :precondition () :effect (p))"))
    assert d.actions["a"].params == () and d.actions["a"].precondition == TRUE


def test_predicate_named_at_is_not_mistaken_for_a_time_specifier():
    d = parse_domain(
        "(define (domain l) (:predicates (at ?x ?y)) (:action a :parameters (?x ?y) :precondition (at ?x ?y) :effect (not (at ?x ?y))))"
    )
    assert d.actions["a"].precondition == Atom("at", (V("?x"), V("?y")))


# ---------------------------------------------------------------- durative actions
def test_durative_action_conditions_and_effects_split_by_time():
    d = parse_domain(
        dom(
            ROBOTS
            + """
      (:durative-action move
        :parameters (?r - robot ?a ?b - room)
        :duration (and (>= ?duration 1) (<= ?duration (distance ?a ?b)))
        :condition (and (at start(and (robot_at ?r ?a) (connected ?a ?b)))
                        (over all (connected ?a ?b))
                        (at end (free ?b)))
        :effect (and (at start (not (robot_at ?r ?a)))
                     (at end (robot_at ?r ?b))
                     (at end (decrease (battery ?r) (* ?duration 2)))))"""
        )
    )
    m = d.durative_actions["move"]
    r, a, b = V("?r"), V("?a"), V("?b")
    assert m.duration == (
        DurationConstraint(">=", Number(1.0)),
        DurationConstraint("<=", FluentExpr("distance", (a, b))),
    )
    assert m.condition_start == And((Atom("robot_at", (r, a)), Atom("connected", (a, b))))
    assert m.condition_overall == Atom("connected", (a, b))
    assert m.condition_end == Atom("free", (b,))
    assert m.effects_start == (DeleteEffect(Atom("robot_at", (r, a))),)
    assert m.effects_end[1] == NumericEffect(
        "decrease", FluentExpr("battery", (r,)), BinaryOp("*", DurationRef(), Number(2.0))
    )


def test_duration_expression_over_fluents_and_timed_duration_constraint():
    d = parse_domain(
        dom(
            ROBOTS
            + """
      (:durative-action m :parameters (?r - robot ?a ?b - room)
        :duration (= ?duration (/ (distance ?a ?b) (speed ?r)))
        :condition (at start (free ?a)) :effect (at end (free ?b)))
      (:durative-action n :parameters () :duration (at start (<= ?duration 3)) :condition (and) :effect (and))"""
        )
    )
    m = d.durative_actions["m"]
    assert m.duration == (
        DurationConstraint(
            "=", BinaryOp("/", FluentExpr("distance", (V("?a"), V("?b"))), FluentExpr("speed", (V("?r"),)))
        ),
    )
    assert m.condition_start == Atom("free", (V("?a"),)) and m.condition_overall == TRUE
    assert d.durative_actions["n"].duration == (DurationConstraint("<=", Number(3.0), "start"),)


def test_durative_conditional_and_quantified_effects():
    d = parse_domain(
        dom(
            ROBOTS
            + """
      (:durative-action m :parameters (?a - room) :duration (= ?duration 1)
        :condition (and)
        :effect (and (when (at start (free ?a)) (at end (not (free ?a))))
                     (forall (?b - room) (at end (connected ?a ?b)))
                     (at start (when (free ?a) (connected ?a ?a)))))"""
        )
    )
    m = d.durative_actions["m"]
    a = V("?a")
    assert m.effects_end == (
        ConditionalEffect(Atom("free", (a,)), (DeleteEffect(Atom("free", (a,))),), "start"),
        ForallEffect((Parameter("?b", ("room",)),), (AddEffect(Atom("connected", (a, V("?b")))),)),
    )
    assert m.effects_start == (
        ConditionalEffect(Atom("free", (a,)), (AddEffect(Atom("connected", (a, a))),)),
    )


# ---------------------------------------------------------------- derived predicates
def test_derived_predicates():
    d = parse_domain(
        dom(
            """
      (:types room)
      (:predicates (connected ?a ?b - room) (reachable ?a ?b - room))
      (:derived (reachable ?a ?b - room) (connected ?a ?b))
      (:derived (reachable ?a ?b - room) (exists (?c - room) (and (connected ?a ?c) (reachable ?c ?b))))""",
            ":strips :typing :derived-predicates",
        )
    )
    rules = d.derived["reachable"]
    assert len(rules) == 2 and rules[0].body == Atom("connected", (V("?a"), V("?b")))
    assert rules[0].predicate.params == (Parameter("?a", ("room",)), Parameter("?b", ("room",)))


# ---------------------------------------------------------------- problems
def test_problem_with_numeric_init_timed_literals_and_metric():
    d = parse_domain(dom(ROBOTS))
    p = parse_problem(
        """
      (define (problem p1) (:domain t)
        (:objects r1 - fast_robot k b - room)
        (:init (robot_at r1 k) (= (battery r1) 3) (= (distance k b) 2.5)
               (at 10 (free b)) (at 12.5 (not (free b))) (at 20 (= (battery r1) 100)))
        (:goal (and (robot_at r1 b) (> (battery r1) 1)))
        (:metric minimize (+ (total-time) (battery r1))))""",
        None,
        d,
    )
    assert p.init_facts == frozenset({GroundAtom("robot_at", ("r1", "k"))})
    assert p.init_fluents == {("battery", "r1"): 3.0, ("distance", "k", "b"): 2.5}
    assert p.timed_literals == (
        TimedLiteral(10.0, AddEffect(Atom("free", (O("b"),)))),
        TimedLiteral(12.5, DeleteEffect(Atom("free", (O("b"),)))),
        TimedLiteral(20.0, NumericEffect("assign", FluentExpr("battery", (O("r1"),)), Number(100.0))),
    )
    assert p.goal.args[1] == Compare(">", FluentExpr("battery", (O("r1"),)), Number(1.0))
    assert p.metric.direction == "minimize" and p.metric.uses_total_time
    assert p.goal_loc.line == 6


def test_metric_total_time_alone():
    p = parse_problem("(define (problem p) (:domain t) (:goal (and)) (:metric minimize (total-time)))")
    assert p.metric.expr is None and p.metric.uses_total_time


def test_domain_constants_are_valid_problem_arguments_and_not_objects():
    d = parse_domain(dom(ROBOTS + "(:constants home - room)"))
    p = parse_problem(
        "(define (problem p) (:domain t) (:objects r - robot home - room) (:init (robot_at r home)) (:goal (free home)))",
        None,
        d,
    )
    assert set(p.objects) == {"r"}  # 'home' is the domain's constant, not a new object
    assert GroundAtom("robot_at", ("r", "home")) in p.init_facts


def test_problem_without_domain_is_read_without_name_checks():
    p = parse_problem(
        "(define (problem p) (:domain anything) (:objects a - x) (:init (q a b)) (:goal (q b)))"
    )
    assert p.domain_name == "anything" and p.objects["a"].type == "x"
    assert GroundAtom("q", ("a", "b")) in p.init_facts


def test_near_empty_problem_has_true_goal():
    p = parse_problem("(define (problem void) (:domain d))")
    assert p.goal == TRUE and p.objects == {} and p.init_facts == frozenset()


def test_ten_thousand_nested_and_are_read_and_flattened():
    n = 10_000
    text = dom(
        "(:predicates (p)) (:action a :parameters () :precondition "
        + "(and " * n
        + "(p)"
        + ")" * n
        + " :effect (p))"
    )
    d = parse_domain(text)
    assert d.actions["a"].precondition == And((Atom("p"),))


def test_read_domain_accepts_bytes_with_bom(tmp_path):
    f = tmp_path / "d.pddl"
    f.write_bytes("\ufeff(define (domain d) (:predicates (p)))".encode("utf-8"))
    assert read_domain(f).predicates["p"].arity == 0
