; Problem for PlanSys2's factory domain (plansys2_domain_expert/test/pddl/factory.pddl):
; three robots, each piece kind waiting in its own zone; two cars to assemble.
(define (problem factory_3robots)
  (:domain factory)
  (:objects robot1 robot2 robot3 - robot
            wheels_zone steering_wheels_zone body_car_zone assembly_zone - zone
            wheel_1 body_car_1 steering_wheel_1 wheel_2 body_car_2 steering_wheel_2 - piece
            car_1 car_2 - car)
  (:init
    (robot_available robot1) (robot_available robot2) (robot_available robot3)
    (robot_at robot1 wheels_zone) (robot_at robot2 body_car_zone) (robot_at robot3 steering_wheels_zone)
    (is_assembly_zone assembly_zone)
    (piece_at wheel_1 wheels_zone) (piece_at wheel_2 wheels_zone)
    (piece_at body_car_1 body_car_zone) (piece_at body_car_2 body_car_zone)
    (piece_at steering_wheel_1 steering_wheels_zone) (piece_at steering_wheel_2 steering_wheels_zone)
    (piece_is_wheel wheel_1) (piece_is_wheel wheel_2)
    (piece_is_body_car body_car_1) (piece_is_body_car body_car_2)
    (piece_is_steering_wheel steering_wheel_1) (piece_is_steering_wheel steering_wheel_2)
    (piece_not_used wheel_1) (piece_not_used wheel_2)
    (piece_not_used body_car_1) (piece_not_used body_car_2)
    (piece_not_used steering_wheel_1) (piece_not_used steering_wheel_2))
  (:goal (and (car_assembled car_1) (car_assembled car_2))))
