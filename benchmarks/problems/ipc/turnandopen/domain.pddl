; Turn and open (in the style of IPC 2011): two-handed robots carry balls between rooms; every
; door is closed and opens only while one hand holds its doorknob turned (REQUIRED
; concurrency: open-door must run inside turn-doorknob).
(define (domain turnandopen)
  (:requirements :typing :durative-actions)
  (:types robot room door obj gripper - object)
  (:predicates (at-robby ?r - robot ?x - room) (at ?o - obj ?x - room) (free ?r - robot ?g - gripper)
               (carry ?r - robot ?o - obj ?g - gripper) (connected ?x ?y - room ?d - door)
               (open ?d - door) (closed ?d - door) (doorknob-turned ?d - door ?g - gripper))
  (:durative-action turn-doorknob
    :parameters (?r - robot ?from ?to - room ?d - door ?g - gripper)
    :duration (= ?duration 3)
    :condition (and (over all (at-robby ?r ?from)) (at start (free ?r ?g))
                    (over all (connected ?from ?to ?d)) (at start (closed ?d)))
    :effect (and (at start (not (free ?r ?g))) (at start (doorknob-turned ?d ?g))
                 (at end (free ?r ?g)) (at end (not (doorknob-turned ?d ?g)))))
  (:durative-action open-door
    :parameters (?r - robot ?from ?to - room ?d - door ?g - gripper)
    :duration (= ?duration 2)
    :condition (and (over all (at-robby ?r ?from)) (over all (connected ?from ?to ?d))
                    (over all (doorknob-turned ?d ?g)) (at start (closed ?d)))
    :effect (and (at end (open ?d)) (at end (not (closed ?d)))))
  (:durative-action move
    :parameters (?r - robot ?from ?to - room ?d - door)
    :duration (= ?duration 1)
    :condition (and (at start (at-robby ?r ?from)) (over all (connected ?from ?to ?d)) (over all (open ?d)))
    :effect (and (at end (at-robby ?r ?to)) (at start (not (at-robby ?r ?from)))))
  (:durative-action pick
    :parameters (?r - robot ?o - obj ?x - room ?g - gripper)
    :duration (= ?duration 1)
    :condition (and (at start (at ?o ?x)) (over all (at-robby ?r ?x)) (at start (free ?r ?g)))
    :effect (and (at end (carry ?r ?o ?g)) (at start (not (at ?o ?x))) (at start (not (free ?r ?g)))))
  (:durative-action drop
    :parameters (?r - robot ?o - obj ?x - room ?g - gripper)
    :duration (= ?duration 1)
    :condition (and (at start (carry ?r ?o ?g)) (over all (at-robby ?r ?x)))
    :effect (and (at end (at ?o ?x)) (at end (free ?r ?g)) (at start (not (carry ?r ?o ?g)))))
)
