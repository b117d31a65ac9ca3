;; Scenario 2 of the study: approach the person to talk. During the interaction the person
;; asks twice to "move away" and then three times to "get close". Each request enters the
;; knowledge base as (pending_move_away person1 reqN) / (pending_get_close person1 reqN)
;; with the goal (answered reqN), so the planner inserts move_away / get_close.
;; req1..req5 are declared here; the dialog bridge adds more instances when needed.
(define (problem dialog)
  (:domain social_nav)
  (:objects
    tiago - robot
    person1 - person
    home - waypoint
    req1 req2 req3 req4 req5 - request)
  (:init
    (robot_at tiago home))
  (:goal (and
    (approached tiago person1))))
