; domain_simple_2 (PlanSys2 executor test) with the instances and facts of the
; plansys2_terminal commands file and the goal (robot_at leia bathroom).
(define (problem simple2_bathroom)
  (:domain simple)
  (:objects leia - robot
            entrance kitchen bedroom dinning bathroom chargingroom - room)
  (:init
    (connected entrance dinning) (connected dinning entrance)
    (connected dinning kitchen) (connected kitchen dinning)
    (connected dinning bedroom) (connected bedroom dinning)
    (connected bathroom bedroom) (connected bedroom bathroom)
    (connected chargingroom kitchen) (connected kitchen chargingroom)
    (charging_point_at chargingroom)
    (battery_low leia)
    (robot_at leia entrance))
  (:goal (and (robot_at leia bathroom))))
