(define (problem relay-3)
  (:domain relay)
  (:objects
    s1 s2 s3 - station)
  (:init
)
  (:goal (and
      (relayed s1)
      (relayed s2)
      (relayed s3)))
  (:metric minimize (total-time)))
