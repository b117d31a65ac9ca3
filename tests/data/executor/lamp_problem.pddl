(define (problem evening) (:domain lamp)
  (:init (powered) (switch_ok))
  (:goal (and (read))))
