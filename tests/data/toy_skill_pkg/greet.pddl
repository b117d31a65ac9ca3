;; Tutorial example: the action the speaker skill performs, added to the social_nav domain.
;; Re-declares the types and the predicate it reads exactly as social_nav does, so the two
;; files merge.
(define (domain social_nav)
  (:requirements :strips :typing :durative-actions)
  (:types robot person waypoint request - object)
  (:predicates
    (attending ?r - robot ?p - person)
    (greeted ?p - person))
  (:durative-action greet
    :parameters (?r - robot ?p - person)
    :duration (= ?duration 3)
    :condition (and (over all (attending ?r ?p)))
    :effect (and (at end (greeted ?p)))))
