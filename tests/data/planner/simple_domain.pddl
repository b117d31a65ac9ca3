; The study's running example (PlanSys2 "simple" listing): one robot moving between rooms.
(define (domain simple)
  (:requirements :strips :typing :durative-actions)

  (:types
    robot room - object
  )

  (:predicates
    (robot_at ?r - robot ?ro - room)
    (connected ?ro1 ?ro2 - room)
  )

  (:functions )

  ; Moving takes 5 time units; the rooms must stay connected while the robot moves.
  (:durative-action move
    :parameters (?r - robot ?r1 ?r2 - room)
    :duration (= ?duration 5)
    :condition (and
      (at start (robot_at ?r ?r1))
      (at start (connected ?r1 ?r2))
      (over all (connected ?r1 ?r2)))
    :effect (and
      (at start (not (robot_at ?r ?r1)))
      (at end (robot_at ?r ?r2)))
  )
)
