(define (problem tms-4)
  (:domain tms)
  (:objects
    piece0 piece1 piece2 piece3 piece4 piece5 piece6 piece7 - piece
    kiln0 kiln1 kilnx0 kilnx1 - kiln8
    kiln0 kiln1 - kiln20)
  (:init
    (ready kiln0)
    (ready kiln1)
    (ready kilnx0)
    (ready kilnx1)
    (= (bake-time piece0) 6)
    (= (bake-time piece1) 4)
    (= (bake-time piece2) 7)
    (= (bake-time piece3) 2)
    (= (bake-time piece4) 5)
    (= (bake-time piece5) 7)
    (= (bake-time piece6) 4)
    (= (bake-time piece7) 7)
    (pair piece3 piece7)
    (pair piece2 piece6)
    (pair piece1 piece4)
    (pair piece5 piece0))
  (:goal (and
      (baked-structure piece3 piece7)
      (baked-structure piece2 piece6)
      (baked-structure piece1 piece4)
      (baked-structure piece5 piece0)))
  (:metric minimize (total-time)))
