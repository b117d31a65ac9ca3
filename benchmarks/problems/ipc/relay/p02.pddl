(define (problem relay-6)
  (:domain relay)
  (:objects
    s1 s2 s3 s4 s5 s6 - station)
  (:init
    (relayed s5))
  (:goal (and
      (relayed s1)
      (relayed s2)
      (relayed s3)
      (relayed s4)
      (relayed s5)
      (relayed s6)))
  (:metric minimize (total-time)))
