(define (problem parking-2)
  (:domain parking)
  (:objects
    car_0 car_1 car_2 car_3 - car
    curb_0 curb_1 curb_2 curb_3 - curb)
  (:init
    (at-curb car_1)
    (at-curb-num car_1 curb_1)
    (behind-car car_3 car_1)
    (at-curb car_2)
    (at-curb-num car_2 curb_3)
    (behind-car car_0 car_2)
    (curb-clear curb_0)
    (curb-clear curb_2)
    (car-clear car_0)
    (car-clear car_3))
  (:goal (and
      (at-curb-num car_1 curb_1)
      (behind-car car_3 car_1)
      (at-curb-num car_0 curb_3)
      (at-curb-num car_2 curb_0)))
  (:metric minimize (total-time)))
