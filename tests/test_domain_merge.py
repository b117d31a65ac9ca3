"""Specification of merge_domains: union of fragments, identical repeats fine, conflicts name both places."""

from __future__ import annotations

import pytest

from plansys.errors import PDDLSemanticError
from plansys.pddl import TypeHierarchy, merge_domains, parse_domain, write_domain

BASE = """(define (domain robots)
  (:requirements :strips :typing)
  (:types robot room - object)
  (:constants home - room)
  (:predicates (robot_at ?r - robot ?ro - room))
  (:functions (battery ?r - robot))
  (:action go :parameters (?r - robot ?a ?b - room)
    :precondition (robot_at ?r ?a) :effect (and (robot_at ?r ?b) (not (robot_at ?r ?a)))))
"""

EXT = """(define (domain robots_ext)
  (:requirements :typing :durative-actions :derived-predicates)
  (:types robot room gadget - object drone - robot)
  (:predicates (robot_at ?x - robot ?y - room) (has ?r - robot ?g - gadget) (equipped ?r - robot))
  (:derived (equipped ?r - robot) (exists (?g - gadget) (has ?r ?g)))
  (:durative-action fly :parameters (?d - drone ?a ?b - room) :duration (= ?duration 2)
    :condition (at start (robot_at ?d ?a)) :effect (and (at start (not (robot_at ?d ?a))) (at end (robot_at ?d ?b)))))
"""


def test_union_of_everything():
    m = merge_domains([parse_domain(BASE, "base.pddl"), parse_domain(EXT, "ext.pddl")])
    assert m.name == "robots"
    assert m.requirements == (":strips", ":typing", ":durative-actions", ":derived-predicates")
    assert set(m.types) == {"robot", "room", "gadget", "drone"}
    assert set(m.constants) == {"home"} and set(m.functions) == {"battery"}
    assert set(m.predicates) == {"robot_at", "has", "equipped"}
    assert set(m.actions) == {"go"} and set(m.durative_actions) == {"fly"}
    assert len(m.derived["equipped"]) == 1
    assert TypeHierarchy(m).is_subtype("drone", "robot")
    assert parse_domain(write_domain(m)) == m


def test_identical_redefinitions_are_fine_and_parameter_names_may_differ():
    a = parse_domain(BASE)
    m = merge_domains(
        [
            a,
            parse_domain(BASE),
            parse_domain(BASE.replace("?r - robot ?ro - room))", "?x - robot ?y - room))")),
        ]
    )
    assert m == a


def test_single_domain_merges_to_an_equal_domain():
    a = parse_domain(EXT)
    assert merge_domains([a]) == a


def conflict(base_text: str, other_text: str, *words: str) -> str:
    with pytest.raises(PDDLSemanticError) as info:
        merge_domains([parse_domain(base_text, "base.pddl"), parse_domain(other_text, "other.pddl")])
    msg = info.value.message
    for w in words:
        assert w in msg, msg
    return msg


def test_same_predicate_with_another_signature_is_a_conflict():
    other = "(define (domain o) (:types robot room) (:predicates (robot_at ?r - robot)))"
    conflict(BASE, other, "predicate 'robot_at'", "base.pddl:5", "other.pddl:1")


def test_same_action_with_another_body_is_a_conflict():
    other = BASE.replace("(not (robot_at ?r ?a))", "")
    conflict(BASE, other, "action 'go'", "base.pddl:7", "other.pddl:7")


def test_action_and_durative_action_of_the_same_name_conflict():
    other = """(define (domain o) (:types robot room) (:predicates (robot_at ?r - robot ?ro - room))
      (:durative-action go :parameters (?r - robot) :duration (= ?duration 1) :condition (and) :effect (and)))"""
    conflict(BASE, other, "action 'go'", "base.pddl:7", "other.pddl:2")


def test_same_type_with_another_parent_is_a_conflict():
    other = "(define (domain o)\n (:types machine - object robot - machine))"
    conflict(BASE, other, "type 'robot'", "base.pddl:3", "other.pddl:2")


def test_same_constant_with_another_type_is_a_conflict():
    other = "(define (domain o) (:types robot room) (:constants home - robot))"
    conflict(BASE, other, "constant 'home'", "base.pddl:4", "other.pddl:1")


def test_same_function_with_another_signature_is_a_conflict():
    other = "(define (domain o) (:types robot room) (:functions (battery ?r - room)))"
    conflict(BASE, other, "function 'battery'", "base.pddl:6")


def test_merging_nothing_is_an_error():
    with pytest.raises(PDDLSemanticError):
        merge_domains([])
