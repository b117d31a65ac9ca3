; Required concurrency: pass_door can only happen while hold_door runs (the door is open
; from hold_door's start to its end). Dispatching pass_door only after hold_door
; *finished* (PlanSys2's rule) makes it fail; plansys starts it once hold_door started.
(define (domain door)
  (:requirements :strips :typing :durative-actions)
  (:types robot)
  (:predicates (door_open) (passed ?r - robot) (holding ?r - robot))
  (:durative-action hold_door
    :parameters (?r - robot)
    :duration (= ?duration 10)
    :condition (at start (holding ?r))
    :effect (and (at start (door_open)) (at end (not (door_open)))))
  (:durative-action pass_door
    :parameters (?r - robot)
    :duration (= ?duration 4)
    :condition (over all (door_open))
    :effect (at end (passed ?r))))
