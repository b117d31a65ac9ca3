; The goal needs two overlapping runs of the same ground action: the second pulse must start
; while the first is on. Kairos (as POPF) never overlaps an action with itself.
(define (domain overlap)
  (:requirements :strips :durative-actions :conditional-effects)
  (:predicates (on) (two))
  (:durative-action pulse
    :parameters ()
    :duration (= ?duration 4)
    :condition (and)
    :effect (and (at start (when (on) (two))) (at start (on)) (at end (not (on))))))
