; Two actions that must not overlap although neither one's at-start effects touch the
; other: dim's AT-END effect deletes (light_on), which read_book needs over all.
; PlanSys2's graph builder only looks at at-start effects for interference and would run
; them together; plansys orders read_book before dim.
(define (domain lamp)
  (:requirements :strips :typing :durative-actions)
  (:types person)
  (:predicates (light_on) (dark) (book_read ?p - person))
  (:durative-action read_book
    :parameters (?p - person)
    :duration (= ?duration 10)
    :condition (over all (light_on))
    :effect (at end (book_read ?p)))
  (:durative-action dim
    :parameters ()
    :duration (= ?duration 5)
    :condition (at start (light_on))
    :effect (and (at end (not (light_on))) (at end (dark)))))
