; Depots, temporal with numeric weights (in the style of IPC 2002 "time"): hoists stack
; crates on pallets and load them onto trucks; loading takes weight / power, driving
; distance / speed. A blocks world with logistics.
(define (domain depots)
  (:requirements :typing :durative-actions :fluents)
  (:types place locatable - object depot distributor - place
          truck hoist surface - locatable pallet crate - surface)
  (:predicates (at ?x - locatable ?p - place) (on ?c - crate ?s - surface) (in ?c - crate ?t - truck)
               (lifting ?h - hoist ?c - crate) (available ?h - hoist) (clear ?s - surface))
  (:functions (distance ?a ?b - place) (speed ?t - truck) (weight ?c - crate) (power ?h - hoist))
  (:durative-action drive
    :parameters (?t - truck ?from ?to - place)
    :duration (= ?duration (/ (distance ?from ?to) (speed ?t)))
    :condition (at start (at ?t ?from))
    :effect (and (at start (not (at ?t ?from))) (at end (at ?t ?to))))
  (:durative-action lift
    :parameters (?h - hoist ?c - crate ?s - surface ?p - place)
    :duration (= ?duration 1)
    :condition (and (over all (at ?h ?p)) (at start (available ?h)) (at start (at ?c ?p))
                    (at start (on ?c ?s)) (at start (clear ?c)))
    :effect (and (at start (not (at ?c ?p))) (at start (lifting ?h ?c)) (at start (not (clear ?c)))
                 (at start (not (available ?h))) (at start (clear ?s)) (at start (not (on ?c ?s)))))
  (:durative-action drop
    :parameters (?h - hoist ?c - crate ?s - surface ?p - place)
    :duration (= ?duration 1)
    :condition (and (over all (at ?h ?p)) (over all (at ?s ?p)) (at start (clear ?s))
                    (at start (lifting ?h ?c)))
    :effect (and (at start (not (clear ?s))) (at end (available ?h)) (at end (not (lifting ?h ?c)))
                 (at end (at ?c ?p)) (at end (clear ?c)) (at end (on ?c ?s))))
  (:durative-action load
    :parameters (?h - hoist ?c - crate ?t - truck ?p - place)
    :duration (= ?duration (/ (weight ?c) (power ?h)))
    :condition (and (over all (at ?h ?p)) (over all (at ?t ?p)) (at start (lifting ?h ?c)))
    :effect (and (at start (not (lifting ?h ?c))) (at end (in ?c ?t)) (at end (available ?h))))
  (:durative-action unload
    :parameters (?h - hoist ?c - crate ?t - truck ?p - place)
    :duration (= ?duration (/ (weight ?c) (power ?h)))
    :condition (and (over all (at ?h ?p)) (over all (at ?t ?p)) (at start (available ?h))
                    (at start (in ?c ?t)))
    :effect (and (at start (not (in ?c ?t))) (at start (not (available ?h))) (at end (lifting ?h ?c))))
)
