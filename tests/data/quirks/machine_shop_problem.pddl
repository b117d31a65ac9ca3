(define (problem machine-shop-mini-1) (:domain machine-shop-mini)
  (:objects kiln0 - kiln8 kiln0 - kiln20 p1 - piece)
  (:init (ready20 kiln0) (in p1 kiln0))
  (:goal (and (baked p1) (ready8 kiln0))))
