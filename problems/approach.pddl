;; Scenario 1 of the study: approach the person (interaction pose in front of them,
;; facing them), then return home. The embedded world places home at (-1.0, -3.0) and
;; the person at (2.5, -3.0); the person's heading is redrawn every trial.
(define (problem approach)
  (:domain social_nav)
  (:objects
    tiago - robot
    person1 - person
    home - waypoint)
  (:init
    (robot_at tiago home))
  (:goal (and
    (approached tiago person1)
    (robot_at tiago home))))
