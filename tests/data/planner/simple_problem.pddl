; r2d2 starts in the bedroom and must reach the kitchen: bedroom <-> living <-> kitchen.
(define (problem simple_1)
  (:domain simple)
  (:objects
    r2d2 - robot
    bedroom living kitchen - room
  )
  (:init
    (robot_at r2d2 bedroom)
    (connected bedroom living)
    (connected living bedroom)
    (connected living kitchen)
    (connected kitchen living)
  )
  (:goal (and
    (robot_at r2d2 kitchen)))
)
