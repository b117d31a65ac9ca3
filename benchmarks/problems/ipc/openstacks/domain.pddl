; Openstacks, temporal (in the style of IPC 2006 "time"): orders are started on stacks,
; products are made one at a time (each takes its own time), an order ships once all its
; products are made; only so many stacks can be open at once, and opening one takes time.
(define (domain openstacks)
  (:requirements :typing :adl :durative-actions :fluents)
  (:types order product count - object)
  (:predicates (includes ?o - order ?p - product) (waiting ?o - order) (started ?o - order)
               (shipped ?o - order) (made ?p - product) (not-made ?p - product)
               (stacks-avail ?n - count) (next-count ?a ?b - count) (machine-free))
  (:functions (make-time ?p - product))
  (:durative-action open-new-stack
    :parameters (?open ?new - count)
    :duration (= ?duration 1)
    :condition (and (at start (stacks-avail ?open)) (at start (next-count ?open ?new)))
    :effect (and (at start (not (stacks-avail ?open))) (at end (stacks-avail ?new))))
  (:durative-action start-order
    :parameters (?o - order ?avail ?new - count)
    :duration (= ?duration 1)
    :condition (and (at start (waiting ?o)) (at start (stacks-avail ?avail)) (at start (next-count ?new ?avail)))
    :effect (and (at start (not (waiting ?o))) (at end (started ?o))
                 (at start (not (stacks-avail ?avail))) (at end (stacks-avail ?new))))
  (:durative-action make-product
    :parameters (?p - product)
    :duration (= ?duration (make-time ?p))
    :condition (and (at start (not-made ?p)) (at start (machine-free))
                    (at start (forall (?o - order) (imply (includes ?o ?p) (started ?o)))))
    :effect (and (at start (not (machine-free))) (at start (not (not-made ?p)))
                 (at end (made ?p)) (at end (machine-free))))
  (:durative-action ship-order
    :parameters (?o - order ?avail ?new - count)
    :duration (= ?duration 1)
    :condition (and (at start (started ?o)) (at start (forall (?p - product) (imply (includes ?o ?p) (made ?p))))
                    (at start (stacks-avail ?avail)) (at start (next-count ?avail ?new)))
    :effect (and (at start (not (started ?o))) (at end (shipped ?o))
                 (at start (not (stacks-avail ?avail))) (at end (stacks-avail ?new))))
)
