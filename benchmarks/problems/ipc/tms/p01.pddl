(define (problem tms-2)
  (:domain tms)
  (:objects
    piece0 piece1 piece2 piece3 - piece
    kiln0 kilnx0 - kiln8
    kiln0 - kiln20)
  (:init
    (ready kiln0)
    (ready kilnx0)
    (= (bake-time piece0) 6)
    (= (bake-time piece1) 3)
    (= (bake-time piece2) 7)
    (= (bake-time piece3) 6)
    (pair piece3 piece2)
    (pair piece0 piece1))
  (:goal (and
      (baked-structure piece3 piece2)
      (baked-structure piece0 piece1)))
  (:metric minimize (total-time)))
