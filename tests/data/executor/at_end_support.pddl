; An at-end condition supported by another action's at-end effect: serve can start while
; the meal cooks, but at its end the meal must be ready (cook's at-end effect). Dispatching
; serve after cook *started* (they overlap in the plan) is right; if cook's executor is slow,
; serve's end must wait for cook's end (the engine holds it), not fail its at-end check.
(define (domain kitchen)
  (:requirements :strips :durative-actions)
  (:predicates (meal_ready) (served) (stove_free))
  (:durative-action cook
    :parameters ()
    :duration (= ?duration 10)
    :condition (at start (stove_free))
    :effect (at end (meal_ready)))
  (:durative-action serve
    :parameters ()
    :duration (= ?duration 4)
    :condition (at end (meal_ready))
    :effect (at end (served))))
