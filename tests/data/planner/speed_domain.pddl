; A move whose duration is computed: distance / speed (10 / 3 is not a 3-decimal number).
(define (domain speed)
  (:requirements :strips :typing :durative-actions :numeric-fluents)
  (:types robot place - object)
  (:predicates (at ?r - robot ?p - place))
  (:functions (distance ?a ?b - place) (speed ?r - robot))
  (:durative-action move
    :parameters (?r - robot ?a ?b - place)
    :duration (= ?duration (/ (distance ?a ?b) (speed ?r)))
    :condition (at start (at ?r ?a))
    :effect (and (at start (not (at ?r ?a))) (at end (at ?r ?b)))))
