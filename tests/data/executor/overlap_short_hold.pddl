; Like overlap.pddl, but hold_door only lasts 3 while pass_door lasts 4: pass_door needs the
; door open over all, the door is open only while hold_door runs, so pass_door would have to
; run inside hold_door, which is shorter. overlap.plan (hold_door listed with [10]) passes the
; happening sweep with its stated durations; its STN, built from the domain's durations, is
; inconsistent and the executor rejects it up front.
(define (domain door)
  (:requirements :strips :typing :durative-actions)
  (:types robot)
  (:predicates (door_open) (passed ?r - robot) (holding ?r - robot))
  (:durative-action hold_door
    :parameters (?r - robot)
    :duration (= ?duration 3)
    :condition (at start (holding ?r))
    :effect (and (at start (door_open)) (at end (not (door_open)))))
  (:durative-action pass_door
    :parameters (?r - robot)
    :duration (= ?duration 4)
    :condition (over all (door_open))
    :effect (at end (passed ?r))))
