; Elevators, temporal with numeric capacity (in the style of IPC 2008): slow lifts stop at
; every floor of their block, fast lifts at every other floor; passengers board and leave
; while the lift waits, up to its capacity; travel times are given per pair of floors.
(define (domain elevators)
  (:requirements :typing :durative-actions :fluents)
  (:types elevator passenger floor - object slow-elevator fast-elevator - elevator)
  (:predicates (passenger-at ?p - passenger ?f - floor) (boarded ?p - passenger ?l - elevator)
               (lift-at ?l - elevator ?f - floor) (reachable-floor ?l - elevator ?f - floor)
               (above ?a ?b - floor))
  (:functions (travel-slow ?a ?b - floor) (travel-fast ?a ?b - floor)
              (passengers ?l - elevator) (capacity ?l - elevator))
  (:durative-action move-up-slow
    :parameters (?l - slow-elevator ?a ?b - floor)
    :duration (= ?duration (travel-slow ?a ?b))
    :condition (and (at start (lift-at ?l ?a)) (at start (above ?a ?b)) (at start (reachable-floor ?l ?b)))
    :effect (and (at start (not (lift-at ?l ?a))) (at end (lift-at ?l ?b))))
  (:durative-action move-down-slow
    :parameters (?l - slow-elevator ?a ?b - floor)
    :duration (= ?duration (travel-slow ?b ?a))
    :condition (and (at start (lift-at ?l ?a)) (at start (above ?b ?a)) (at start (reachable-floor ?l ?b)))
    :effect (and (at start (not (lift-at ?l ?a))) (at end (lift-at ?l ?b))))
  (:durative-action move-up-fast
    :parameters (?l - fast-elevator ?a ?b - floor)
    :duration (= ?duration (travel-fast ?a ?b))
    :condition (and (at start (lift-at ?l ?a)) (at start (above ?a ?b)) (at start (reachable-floor ?l ?b)))
    :effect (and (at start (not (lift-at ?l ?a))) (at end (lift-at ?l ?b))))
  (:durative-action move-down-fast
    :parameters (?l - fast-elevator ?a ?b - floor)
    :duration (= ?duration (travel-fast ?b ?a))
    :condition (and (at start (lift-at ?l ?a)) (at start (above ?b ?a)) (at start (reachable-floor ?l ?b)))
    :effect (and (at start (not (lift-at ?l ?a))) (at end (lift-at ?l ?b))))
  (:durative-action board
    :parameters (?p - passenger ?l - elevator ?f - floor)
    :duration (= ?duration 1)
    :condition (and (over all (lift-at ?l ?f)) (at start (passenger-at ?p ?f))
                    (at start (< (passengers ?l) (capacity ?l))))
    :effect (and (at start (not (passenger-at ?p ?f))) (at start (increase (passengers ?l) 1))
                 (at end (boarded ?p ?l))))
  (:durative-action leave
    :parameters (?p - passenger ?l - elevator ?f - floor)
    :duration (= ?duration 1)
    :condition (and (over all (lift-at ?l ?f)) (at start (boarded ?p ?l)))
    :effect (and (at start (not (boarded ?p ?l))) (at end (decrease (passengers ?l) 1))
                 (at end (passenger-at ?p ?f))))
)
