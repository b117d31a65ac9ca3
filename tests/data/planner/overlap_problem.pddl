(define (problem overlap1) (:domain overlap) (:init) (:goal (two)))
