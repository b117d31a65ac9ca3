; Zenotravel with a fuel account: total-fuel-used is a 0-ary function written without
; parentheses in the effects, as PDDL 2.1 allows and IPC files do (a reader quirk).
; Aircraft fly people between cities; flying slow or fast burns fuel in proportion to the
; distance; refuelling takes longer the emptier the tank.
(define (domain zenotravel-fuel)
  (:requirements :typing :durative-actions :fluents)
  (:types aircraft person city - object)
  (:predicates (at ?x - (either person aircraft) ?c - city) (in ?p - person ?a - aircraft))
  (:functions (fuel ?a - aircraft) (capacity ?a - aircraft) (distance ?c1 - city ?c2 - city)
              (slow-speed ?a - aircraft) (fast-speed ?a - aircraft)
              (slow-burn ?a - aircraft) (fast-burn ?a - aircraft)
              (refuel-rate ?a - aircraft) (onboard ?a - aircraft) (zoom-limit ?a - aircraft)
              (boarding-time) (debarking-time) (total-fuel-used))
  (:durative-action board
    :parameters (?p - person ?a - aircraft ?c - city)
    :duration (= ?duration (boarding-time))
    :condition (and (at start (at ?p ?c)) (over all (at ?a ?c)))
    :effect (and (at start (not (at ?p ?c))) (at end (in ?p ?a)) (at end (increase (onboard ?a) 1))))
  (:durative-action debark
    :parameters (?p - person ?a - aircraft ?c - city)
    :duration (= ?duration (debarking-time))
    :condition (and (at start (in ?p ?a)) (over all (at ?a ?c)))
    :effect (and (at start (not (in ?p ?a))) (at end (at ?p ?c)) (at end (decrease (onboard ?a) 1))))
  (:durative-action fly
    :parameters (?a - aircraft ?c1 ?c2 - city)
    :duration (= ?duration (/ (distance ?c1 ?c2) (slow-speed ?a)))
    :condition (and (at start (at ?a ?c1))
                    (at start (>= (fuel ?a) (* (distance ?c1 ?c2) (slow-burn ?a)))))
    :effect (and (at start (not (at ?a ?c1))) (at end (at ?a ?c2))
                 (at end (decrease (fuel ?a) (* (distance ?c1 ?c2) (slow-burn ?a))))
                 (at end (increase total-fuel-used (* (distance ?c1 ?c2) (slow-burn ?a))))))
  (:durative-action zoom
    :parameters (?a - aircraft ?c1 ?c2 - city)
    :duration (= ?duration (/ (distance ?c1 ?c2) (fast-speed ?a)))
    :condition (and (at start (at ?a ?c1)) (at start (<= (onboard ?a) (zoom-limit ?a)))
                    (at start (>= (fuel ?a) (* (distance ?c1 ?c2) (fast-burn ?a)))))
    :effect (and (at start (not (at ?a ?c1))) (at end (at ?a ?c2))
                 (at end (decrease (fuel ?a) (* (distance ?c1 ?c2) (fast-burn ?a))))
                 (at end (increase total-fuel-used (* (distance ?c1 ?c2) (fast-burn ?a))))))
  (:durative-action refuel
    :parameters (?a - aircraft ?c - city)
    :duration (= ?duration (/ (- (capacity ?a) (fuel ?a)) (refuel-rate ?a)))
    :condition (and (at start (> (capacity ?a) (fuel ?a))) (over all (at ?a ?c)))
    :effect (at end (assign (fuel ?a) (capacity ?a))))
)
