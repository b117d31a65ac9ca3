(define (problem turnandopen-2)
  (:domain turnandopen)
  (:objects
    robot0 - robot
    room0 room1 room2 room3 - room
    door0 door1 door2 door3 - door
    ball0 ball1 ball2 ball3 - obj
    rgripper lgripper - gripper)
  (:init
    (connected room0 room1 door0)
    (connected room1 room0 door0)
    (closed door0)
    (connected room0 room2 door1)
    (connected room2 room0 door1)
    (closed door1)
    (connected room0 room3 door2)
    (connected room3 room0 door2)
    (closed door2)
    (connected room1 room2 door3)
    (connected room2 room1 door3)
    (closed door3)
    (at-robby robot0 room3)
    (free robot0 rgripper)
    (free robot0 lgripper)
    (at ball0 room1)
    (at ball1 room3)
    (at ball2 room0)
    (at ball3 room2))
  (:goal (and
      (at ball0 room0)
      (at ball1 room2)
      (at ball2 room3)
      (at ball3 room0)))
  (:metric minimize (total-time)))
