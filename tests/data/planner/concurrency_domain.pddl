; Required concurrency: the light is on only while switch_on runs, and cross needs it at
; its end. No sequential plan exists; a temporal planner must overlap the two actions.
(define (domain needs_concurrency)
  (:requirements :strips :typing :durative-actions)
  (:types light robot)
  (:predicates (lit ?l - light) (crossed ?r - robot) (waiting ?r - robot))
  (:durative-action switch_on
    :parameters (?l - light)
    :duration (= ?duration 10)
    :condition (and)
    :effect (and (at start (lit ?l)) (at end (not (lit ?l)))))
  (:durative-action cross
    :parameters (?r - robot ?l - light)
    :duration (= ?duration 2)
    :condition (and (at start (waiting ?r)) (at end (lit ?l)))
    :effect (and (at start (not (waiting ?r))) (at end (crossed ?r))))
)
