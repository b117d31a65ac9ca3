; Driverlog, temporal (in the style of IPC 2002 "time"): drivers walk along paths and drive
; trucks along roads; trucks carry packages. Walking and driving take their own times.
(define (domain driverlog)
  (:requirements :typing :durative-actions :fluents)
  (:types location locatable - object driver truck obj - locatable)
  (:predicates (at ?x - locatable ?l - location) (in ?o - obj ?t - truck)
               (driving ?d - driver ?t - truck) (link ?a ?b - location) (path ?a ?b - location)
               (empty ?t - truck))
  (:functions (time-to-walk ?a ?b - location) (time-to-drive ?a ?b - location))
  (:durative-action load-truck
    :parameters (?o - obj ?t - truck ?l - location)
    :duration (= ?duration 2)
    :condition (and (over all (at ?t ?l)) (at start (at ?o ?l)))
    :effect (and (at start (not (at ?o ?l))) (at end (in ?o ?t))))
  (:durative-action unload-truck
    :parameters (?o - obj ?t - truck ?l - location)
    :duration (= ?duration 2)
    :condition (and (over all (at ?t ?l)) (at start (in ?o ?t)))
    :effect (and (at start (not (in ?o ?t))) (at end (at ?o ?l))))
  (:durative-action board-truck
    :parameters (?d - driver ?t - truck ?l - location)
    :duration (= ?duration 1)
    :condition (and (over all (at ?t ?l)) (at start (at ?d ?l)) (at start (empty ?t)))
    :effect (and (at start (not (at ?d ?l))) (at start (not (empty ?t))) (at end (driving ?d ?t))))
  (:durative-action disembark-truck
    :parameters (?d - driver ?t - truck ?l - location)
    :duration (= ?duration 1)
    :condition (and (over all (at ?t ?l)) (at start (driving ?d ?t)))
    :effect (and (at start (not (driving ?d ?t))) (at end (at ?d ?l)) (at end (empty ?t))))
  (:durative-action drive-truck
    :parameters (?t - truck ?from ?to - location ?d - driver)
    :duration (= ?duration (time-to-drive ?from ?to))
    :condition (and (at start (at ?t ?from)) (over all (driving ?d ?t)) (at start (link ?from ?to)))
    :effect (and (at start (not (at ?t ?from))) (at end (at ?t ?to))))
  (:durative-action walk
    :parameters (?d - driver ?from ?to - location)
    :duration (= ?duration (time-to-walk ?from ?to))
    :condition (and (at start (at ?d ?from)) (at start (path ?from ?to)))
    :effect (and (at start (not (at ?d ?from))) (at end (at ?d ?to))))
)
