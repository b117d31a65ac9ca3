; Crew planning, temporal (in the style of IPC 2008): astronauts live through their days
; (wake up, a meal, exercise on a shared machine, sleep) and fit the station's work in
; between: filter changes due on given days and payload experiments.
(define (domain crewplanning)
  (:requirements :typing :durative-actions)
  (:types crewmember day filter payload equipment - object)
  (:predicates (available ?c - crewmember) (next ?a ?b - day)
               (done_sleep ?c - crewmember ?d - day) (awake ?c - crewmember ?d - day)
               (done_meal ?c - crewmember ?d - day) (done_exercise ?c - crewmember ?d - day)
               (unused ?e - equipment) (filter_due ?f - filter ?d - day) (changed ?f - filter ?d - day)
               (payload_done ?p - payload))
  (:durative-action post_sleep
    :parameters (?c - crewmember ?d1 ?d2 - day)
    :duration (= ?duration 195)
    :condition (and (at start (done_sleep ?c ?d1)) (at start (next ?d1 ?d2)))
    :effect (and (at end (awake ?c ?d2)) (at end (available ?c))))
  (:durative-action have_meal
    :parameters (?c - crewmember ?d - day)
    :duration (= ?duration 60)
    :condition (and (at start (available ?c)) (over all (awake ?c ?d)))
    :effect (and (at start (not (available ?c))) (at end (available ?c)) (at end (done_meal ?c ?d))))
  (:durative-action exercise
    :parameters (?c - crewmember ?d - day ?e - equipment)
    :duration (= ?duration 60)
    :condition (and (at start (available ?c)) (over all (awake ?c ?d)) (at start (unused ?e)))
    :effect (and (at start (not (available ?c))) (at start (not (unused ?e)))
                 (at end (available ?c)) (at end (unused ?e)) (at end (done_exercise ?c ?d))))
  (:durative-action change_filter
    :parameters (?f - filter ?c - crewmember ?d - day)
    :duration (= ?duration 60)
    :condition (and (at start (available ?c)) (over all (awake ?c ?d)) (at start (filter_due ?f ?d)))
    :effect (and (at start (not (available ?c))) (at end (available ?c)) (at end (changed ?f ?d))))
  (:durative-action payload_act
    :parameters (?p - payload ?c - crewmember ?d - day)
    :duration (= ?duration 120)
    :condition (and (at start (available ?c)) (over all (awake ?c ?d)))
    :effect (and (at start (not (available ?c))) (at end (available ?c)) (at end (payload_done ?p))))
  (:durative-action sleep
    :parameters (?c - crewmember ?d - day)
    :duration (= ?duration 600)
    :condition (and (at start (available ?c)) (at start (awake ?c ?d)) (at start (done_meal ?c ?d))
                    (at start (done_exercise ?c ?d)))
    :effect (and (at start (not (available ?c))) (at start (not (awake ?c ?d))) (at end (done_sleep ?c ?d))))
)
