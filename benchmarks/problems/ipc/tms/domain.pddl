; Temporal machine shop (in the style of IPC 2011): kilns fire for a fixed time (8 or 20
; units); ceramic pieces bake, and pairs of treated pieces are baked into structures, only
; while a kiln is firing (REQUIRED concurrency: the baking must fit inside a firing). A kiln
; that can fire both ways is declared with both types in the problem (kiln0 - kiln8,
; kiln0 - kiln20): an object with two types, a reader quirk of the original files.
(define (domain tms)
  (:requirements :typing :durative-actions :fluents)
  (:types kiln piece - object kiln8 kiln20 - kiln)
  (:predicates (ready ?k - kiln) (energy ?k - kiln) (baked ?p - piece) (treated ?p - piece)
               (structured ?p - piece) (baked-structure ?a ?b - piece) (pair ?a ?b - piece))
  (:functions (bake-time ?p - piece))
  (:durative-action fire-kiln8
    :parameters (?k - kiln8)
    :duration (= ?duration 8)
    :condition (at start (ready ?k))
    :effect (and (at start (not (ready ?k))) (at start (energy ?k))
                 (at end (not (energy ?k))) (at end (ready ?k))))
  (:durative-action fire-kiln20
    :parameters (?k - kiln20)
    :duration (= ?duration 20)
    :condition (at start (ready ?k))
    :effect (and (at start (not (ready ?k))) (at start (energy ?k))
                 (at end (not (energy ?k))) (at end (ready ?k))))
  (:durative-action bake-ceramic
    :parameters (?p - piece ?k - kiln)
    :duration (= ?duration (bake-time ?p))
    :condition (over all (energy ?k))
    :effect (at end (baked ?p)))
  (:durative-action treat-ceramic
    :parameters (?p - piece)
    :duration (= ?duration 3)
    :condition (at start (baked ?p))
    :effect (at end (treated ?p)))
  (:durative-action bake-structure
    :parameters (?a ?b - piece ?k - kiln)
    :duration (= ?duration 12)
    :condition (and (over all (energy ?k)) (at start (treated ?a)) (at start (treated ?b))
                    (at start (pair ?a ?b)))
    :effect (at end (baked-structure ?a ?b)))
)
