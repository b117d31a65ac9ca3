; Objects declared with two types are in machine_shop_problem.pddl (IPC temporal-machine-shop:
; kiln0 - kiln8, kiln0 - kiln20): the object has both types.
(define (domain machine-shop-mini)
  (:requirements :typing :durative-actions)
  (:types kiln8 kiln20 piece)
  (:predicates (ready8 ?k - kiln8) (ready20 ?k - kiln20) (baked ?p - piece) (in ?p - piece ?k - kiln20))
  (:durative-action bake
    :parameters (?k - kiln20 ?p - piece)
    :duration (= ?duration 20)
    :condition (and (at start (ready20 ?k)) (over all (in ?p ?k)))
    :effect (and (at end (baked ?p))))
  (:durative-action warm
    :parameters (?k - kiln8)
    :duration (= ?duration 8)
    :condition (and)
    :effect (and (at end (ready8 ?k)))))
