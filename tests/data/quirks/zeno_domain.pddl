; A 0-ary function used without parentheses, as IPC zenotravel does:
; legal PDDL 2.1 (<f-head> ::= <function-symbol>).
(define (domain zeno-mini)
  (:requirements :typing :fluents)
  (:types aircraft city)
  (:predicates (at ?a - aircraft ?c - city))
  (:functions (fuel ?a - aircraft) (total-fuel-used) (fuel-per-flight))
  (:action fly
    :parameters (?a - aircraft ?from ?to - city)
    :precondition (and (at ?a ?from) (>= (fuel ?a) fuel-per-flight))
    :effect (and (not (at ?a ?from)) (at ?a ?to)
                 (decrease (fuel ?a) fuel-per-flight)
                 (increase total-fuel-used fuel-per-flight))))
